"""The Lie engine: vector fields and their bracket, the filtration of Definition 1, charts and flags.

- :mod:`.fields` -- vector fields, driftless systems (3) and the bracket ``[X, Y] = DY X - DX Y``;
- :mod:`.filtration` -- the filtration ``g_1 ⊂ g_2 ⊂ ...``, the growth vector and the degree of
  nonholonomy, generically and at a point;
- :mod:`.charts` -- half-angle charts in which trigonometric fields are rational;
- :mod:`.function_field` -- the field of functions ``QQ(z, t)``: exact brackets, ranks, readable
  forms;
- :mod:`.flags` -- the derived flag and the Lie flag of a two-input distribution, and the
  Murray-Sastry distributions.

May use: :mod:`liealg.exact`, :mod:`liealg.arguments`.
"""

from .charts import NotRational, RationalChart, angle_coordinates, rational_chart
from .fields import DriftlessSystem, bracket, is_zero_field, jacobian, lie_derivative
from .filtration import (
    Filtration,
    check_defined,
    degree_of_nonholonomy,
    filtration_at,
    generic_filtration,
    growth_everywhere,
    growth_vector,
    is_regular,
    lie_algebra_span,
    rank_condition,
)
from .flags import Flag, derived_flag, derived_flag_at, flag_generators, lie_flag, murray_sastry, system_field
from .function_field import FunctionField, NotInField, angle_symbols

__all__ = [
    # fields
    "DriftlessSystem",
    "jacobian",
    "bracket",
    "lie_derivative",
    "is_zero_field",
    # filtration
    "Filtration",
    "generic_filtration",
    "filtration_at",
    "growth_vector",
    "degree_of_nonholonomy",
    "rank_condition",
    "is_regular",
    "lie_algebra_span",
    "growth_everywhere",
    "check_defined",
    # charts
    "NotRational",
    "RationalChart",
    "rational_chart",
    "angle_coordinates",
    # function_field
    "FunctionField",
    "NotInField",
    "angle_symbols",
    # flags
    "Flag",
    "system_field",
    "derived_flag",
    "lie_flag",
    "derived_flag_at",
    "murray_sastry",
    "flag_generators",
]
