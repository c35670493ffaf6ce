"""Exact arithmetic over QQ: linear algebra, rational functions, the polynomial ring of controls.

The bottom of the engine: the exact ranks, determinants, solves and zero tests of the other rooms are
computed here, on python-flint (``fmpq_mat``, ``fmpq_mpoly``) or sympy's ``PolyRing``.

- :mod:`.qq` -- linear algebra over QQ on ``fmpq_mat``: rank, determinant, solve, null space, minors;
- :mod:`.fracs` -- rational functions over a fixed basis of denominator factors (no gcds);
- :mod:`.polyring` -- the ring of controls of the Appendix, matrices over it, determinants by two
  routes;
- :mod:`.ratfun` -- the field ``QQ(y_1, ..., y_k)`` of reduced fractions of python-flint polynomials.

May use: nothing else of liealg.
"""

from .fracs import DenominatorBasis, Frac, poly_diff
from .polyring import (
    ControlPoint,
    Controls,
    bareiss,
    berkowitz_det,
    berkowitz_det_flint,
    control_ring,
    det_fraction,
    det_ring,
    evaluate,
    rank_fraction,
    row_echelon_fraction,
    solve_fraction,
    to_flint,
)
from .qq import (
    det,
    exact_rank,
    from_fmpq,
    nonzero_maximal_minor,
    nullspace,
    rank,
    rref,
    solve,
    solve_exact,
    solve_min_norm,
    to_fmpq_mat,
    to_fraction,
)
from .ratfun import RF, RationalFunctionField

__all__ = [
    # qq
    "to_fraction",
    "to_fmpq_mat",
    "rank",
    "exact_rank",
    "det",
    "solve",
    "rref",
    "nullspace",
    "from_fmpq",
    "nonzero_maximal_minor",
    "solve_min_norm",
    "solve_exact",
    # fracs
    "DenominatorBasis",
    "Frac",
    "poly_diff",
    # polyring
    "Controls",
    "ControlPoint",
    "control_ring",
    "bareiss",
    "det_ring",
    "berkowitz_det",
    "berkowitz_det_flint",
    "to_flint",
    "det_fraction",
    "solve_fraction",
    "row_echelon_fraction",
    "evaluate",
    "rank_fraction",
    # ratfun
    "RationalFunctionField",
    "RF",
]
