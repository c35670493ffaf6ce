"""The (2,n) chained system (6): its group, its endpoint map, and the control horizon of Proposition 1.

- :mod:`.group` -- the group law (A.16), exact flows and the endpoint map (10);
- :mod:`.endpoint_jacobian` -- the endpoint map as exact polynomials and the rank of its Jacobian;
- :mod:`.surjectivity` -- the matrix ``A(v)`` of (A.19) and exact surjectivity witnesses;
- :mod:`.steering` -- exact steering with ``n`` held moves (Proposition 1, sufficiency);
- :mod:`.certificate` -- the node-polynomial certificate ``s_n = sum_k c_k s_k`` (Proposition 1,
  necessity);
- :mod:`.unreachability` -- Groebner and Nullstellensatz certificates that ``e_n`` is unreachable
  with ``Nc <= n - 1`` moves;
- :mod:`.reachability` -- the table of Proposition 1: for each ``Nc``, the rank, whether ``e_n`` is
  reached, whether ``s`` is onto;
- :mod:`.appendix` -- the objects of the proof, (A.19)-(A.33), derived and as printed.

The Appendix's objects are read from their module (``from liealg.chained import appendix``), not
imported here by name; nor are the two names that two modules define (``estimate_seconds`` of
:mod:`.certificate` and of :mod:`.reachability`, ``endpoint_polys`` of :mod:`.endpoint_jacobian` and
of :mod:`.appendix`).

May use: :mod:`liealg.exact`, :mod:`liealg.arguments`.
"""

from .certificate import (
    BOUND,
    EXACT_TERM_LIMIT,
    FORMULA,
    POINTS,
    SECONDS_PER_TERM,
    check_certificate,
    check_exact,
    check_points,
    endpoint_flint,
    expansion_terms,
    node_cofactors,
    node_polynomial,
    partial_sum_ring,
)
from .endpoint_jacobian import (
    JACOBIAN_PRIME,
    controls_ring,
    generic_jacobian_rank,
    jacobian_at,
    jacobian_rank_at,
    jacobian_rank_mod_p,
)
from .group import (
    endpoint,
    exp_point,
    exp_shift,
    flow,
    flow_by_integration,
    group_inverse,
    group_product,
    identity,
    trajectory,
)
from .reachability import GROEBNER_MAX_N, SYMPY_TERM_LIMIT, HorizonRow, horizon_row, horizon_table, row_estimate_seconds
from .steering import default_v, relative_target, steer, steer_float
from .surjectivity import full_rank_v, hardest_target, hermite_multiplicity, surjectivity_witness, w_matrix
from .unreachability import (
    check_nullstellensatz,
    generating_function_holds,
    groebner_certificate,
    moment_identity_holds,
    nullstellensatz_certificate,
    sympy_route_terms,
)

__all__ = [
    # group
    "identity",
    "group_product",
    "group_inverse",
    "exp_shift",
    "exp_point",
    "flow",
    "endpoint",
    "trajectory",
    "flow_by_integration",
    # endpoint_jacobian
    "controls_ring",
    "jacobian_at",
    "jacobian_rank_at",
    "jacobian_rank_mod_p",
    "generic_jacobian_rank",
    "JACOBIAN_PRIME",
    # surjectivity
    "w_matrix",
    "hermite_multiplicity",
    "hardest_target",
    "full_rank_v",
    "surjectivity_witness",
    # steering
    "relative_target",
    "default_v",
    "steer",
    "steer_float",
    # certificate
    "node_polynomial",
    "node_cofactors",
    "partial_sum_ring",
    "endpoint_flint",
    "expansion_terms",
    "EXACT_TERM_LIMIT",
    "SECONDS_PER_TERM",
    "POINTS",
    "BOUND",
    "check_exact",
    "check_points",
    "check_certificate",
    "FORMULA",
    # unreachability
    "groebner_certificate",
    "nullstellensatz_certificate",
    "check_nullstellensatz",
    "sympy_route_terms",
    "moment_identity_holds",
    "generating_function_holds",
    # reachability
    "HorizonRow",
    "horizon_row",
    "horizon_table",
    "row_estimate_seconds",
    "GROEBNER_MAX_N",
    "SYMPY_TERM_LIMIT",
]
