"""Feedback equivalence to the (2,n) chained form (6): the test, the transformation, the singular set.

- :mod:`.equivalence` -- whether a two-input system is feedback-equivalent to the chained form
  (Murray 1994), generically and at a point (:func:`chained_form`);
- :mod:`.transform` -- a change of coordinates and inputs to the chained form: checked exactly,
  or constructed (Murray and Sastry);
- :mod:`.singularities` -- where the Lie flag loses dimension: the system's own singular set;
- :mod:`.feedback` -- the residual of a claimed change of coordinates and feedback (claim E1
  checks (8) with it).

``liealg.chained_form`` was the module now at :mod:`.equivalence`: its names (the flags of
:mod:`liealg.lie.flags` among them) are imported here.

May use: :mod:`liealg.lie`, :mod:`liealg.exact`.
"""

from ..lie.flags import Flag, derived_flag, derived_flag_at, lie_flag, murray_sastry
from .equivalence import ChainedReport, Condition, chained_form
from .feedback import half_angle_rational, singular_factors, transformation_residual
from .singularities import Component, Residual, SingularSet, singular_set
from .transform import DISPLAY_TERMS, Candidate, Transform, construct_transform, input_symbols, verify_transform

__all__ = [
    # equivalence
    "Condition",
    "ChainedReport",
    "chained_form",
    # transform
    "Transform",
    "verify_transform",
    "construct_transform",
    "input_symbols",
    "Candidate",
    "DISPLAY_TERMS",
    # singularities
    "Component",
    "Residual",
    "SingularSet",
    "singular_set",
    # feedback
    "half_angle_rational",
    "transformation_residual",
    "singular_factors",
    # the flags of liealg.lie.flags, as the module liealg.chained_form offered them
    "Flag",
    "derived_flag",
    "lie_flag",
    "derived_flag_at",
    "murray_sastry",
]
