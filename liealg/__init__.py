"""liealg: Lie brackets, filtrations, the chained group and its endpoint map, for driftless systems.

The engine of chained-nmpc: pure functions over plain data (sympy column vectors over coordinate
symbols, tuples of exact numbers).  It never prints and never parses command lines.

The names below are the ones a user calls; the rest lives in the rooms, one idea each (each
room's docstring says what it holds and which other rooms it may use; imports go one way, from
the bottom of this list up):

- :mod:`liealg.exact` -- exact arithmetic over QQ (linear algebra, rational functions, the ring of
  controls);
- :mod:`liealg.lie` -- vector fields, brackets, the filtration of Definition 1, charts and flags;
- :mod:`liealg.models` -- the systems of the paper (the car (7) is ``liealg.models.car()``) and
  classic relatives;
- :mod:`liealg.flows` -- flows of held inputs, the prediction model of a user's system, replays;
- :mod:`liealg.chained_form` -- feedback equivalence to the chained form (6), its transformation
  and singular set;
- :mod:`liealg.chained` -- the (2,n) chained system: group (A.16), endpoint map, steering,
  certificates, the horizon table of Proposition 1, the Appendix's objects;
- :mod:`liealg.profile` -- the horizon profile of a user's system;
- :mod:`liealg.car` -- the car (7) of Remark 3: held moves, symmetries, validated flows;
- :mod:`liealg.nmpc` -- the NMPC of Sections IV-V, on the chained system or on a user's model;
- :mod:`liealg.arguments` -- the checks of arguments at the doors of the public API.

The flat module paths of before the rooms (``liealg.qq``, ``liealg.horizon_profile``, ...) still
import: each is the module that now holds its code (:mod:`liealg._compat`).

Examples
--------
>>> import sympy as sp
>>> import liealg
>>> x, y, th = sp.symbols("x y theta")
>>> unicycle = liealg.DriftlessSystem((x, y, th), (sp.Matrix([sp.cos(th), sp.sin(th), 0]), sp.Matrix([0, 0, 1])))
>>> liealg.generic_filtration(unicycle).growth
(2, 3)
"""

import importlib as _importlib

from . import _compat, models  # importing _compat installs the finder of the old flat paths
from .chained.group import endpoint, flow, group_inverse, group_product, trajectory
from .chained.reachability import horizon_row, horizon_table
from .chained.steering import steer, steer_float
from .flows.field_model import FieldModel
from .lie.fields import DriftlessSystem, bracket, jacobian
from .lie.filtration import (
    Filtration,
    degree_of_nonholonomy,
    filtration_at,
    generic_filtration,
    growth_vector,
    is_regular,
    rank_condition,
)
from .models import chained, trailers, unicycle
from .nmpc import NMPCSettings, model_settings, paper_settings, simulate

__version__ = "0.1.0"

#: The rooms (subpackages) and flat modules, imported on first use as attributes (``liealg.profile``).
_LAZY = ("exact", "lie", "flows", "chained_form", "chained", "profile", "car", "nmpc", "models", "arguments")


def __getattr__(name: str):
    # a room, or an old flat module path (liealg._compat.MOVED), imported on first access
    if name in _LAZY or name in _compat.MOVED:
        return _importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "__version__",
    # systems and brackets
    "DriftlessSystem",
    "bracket",
    "jacobian",
    "models",
    "chained",
    "unicycle",
    "trailers",
    # the filtration of Definition 1
    "Filtration",
    "generic_filtration",
    "filtration_at",
    "growth_vector",
    "degree_of_nonholonomy",
    "rank_condition",
    "is_regular",
    # the chained group (A.16) and the endpoint map (10)
    "group_product",
    "group_inverse",
    "flow",
    "trajectory",
    "endpoint",
    # steering and the control horizon (Proposition 1)
    "steer",
    "steer_float",
    "horizon_row",
    "horizon_table",
    # the NMPC of Sections IV-V, on the chained system or on a user's model
    "NMPCSettings",
    "paper_settings",
    "simulate",
    "FieldModel",
    "model_settings",
]
