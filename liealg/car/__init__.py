"""The car-like vehicle (7) of Remark 3: held moves, searches, symmetries and validated flows.

- :mod:`.moves` -- held-control flows in natural coordinates (mpmath and double precision) and
  three-move solves;
- :mod:`.search` -- the double-precision search for 3-move motions with steering close to ±π/2;
- :mod:`.symmetry` -- exact facts: two symmetries, and the feedback (8) along held moves;
- :mod:`.validated` -- flows in ball arithmetic and a Krawczyk existence test of three moves;
- :mod:`.rotation` -- pure rotations with three held moves, for every angle: a parametric
  Krawczyk cover.

The system itself is :func:`liealg.models.car`.  ``liealg.car`` was the module now at
:mod:`.moves`: its names are imported here.

May use: :mod:`liealg.models`.
"""

from .moves import (
    heading_integral_float,
    heading_integral_mp,
    is_retracing,
    move_mp,
    moves_float,
    moves_mp,
    solve_three_moves_float,
    solve_three_moves_mp,
    theta_max_abs,
)
from .rotation import (
    FAMILIES,
    SPLIT,
    CoverResult,
    Family,
    branch,
    cover,
    every_rotation,
    krawczyk_rotation,
    recorded_boxes,
    replay,
    rescaled_float,
    steering_inside,
)
from .search import moves_quad, search_symmetric, solve_speeds
from .symmetry import (
    feedback_rates_along_held_move,
    pushforward_identity,
    reflection_symmetry,
    speed_rate_along_held_chained_move,
    wheelbase_scaling,
)
from .validated import (
    PREC,
    KrawczykResult,
    ball_record,
    heading_integral_arb,
    krawczyk_three_moves,
    move_integrals_arb,
    moves_arb,
    refine_three_moves,
    theta_max_abs_arb,
    three_move_system,
    to_arb,
    upper_decimal,
)

__all__ = [
    # moves
    "move_mp",
    "moves_mp",
    "heading_integral_mp",
    "theta_max_abs",
    "is_retracing",
    "moves_float",
    "heading_integral_float",
    "solve_three_moves_mp",
    "solve_three_moves_float",
    # search
    "moves_quad",
    "solve_speeds",
    "search_symmetric",
    # symmetry
    "pushforward_identity",
    "reflection_symmetry",
    "wheelbase_scaling",
    "feedback_rates_along_held_move",
    "speed_rate_along_held_chained_move",
    # validated
    "PREC",
    "to_arb",
    "ball_record",
    "heading_integral_arb",
    "move_integrals_arb",
    "moves_arb",
    "theta_max_abs_arb",
    "three_move_system",
    "upper_decimal",
    "refine_three_moves",
    "KrawczykResult",
    "krawczyk_three_moves",
    # rotation
    "Family",
    "FAMILIES",
    "SPLIT",
    "rescaled_float",
    "branch",
    "krawczyk_rotation",
    "cover",
    "CoverResult",
    "every_rotation",
    "replay",
    "recorded_boxes",
    "steering_inside",
]
