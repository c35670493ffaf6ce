"""liealg: Lie brackets, filtrations, the chained group and its endpoint map, for driftless systems.

The engine of chained-nmpc: pure functions over plain data (sympy column vectors over coordinate
symbols, tuples of exact numbers).  It never prints and never parses command lines.

The names below are the ones a user calls; everything else lives in the submodules
(``liealg.models`` for the paper's systems -- the car (7) is ``liealg.models.car()``, since
``liealg.car`` is the module of the car's flows --, ``liealg.appendix`` for the objects of the
paper's proof, ``liealg.qq`` for exact linear algebra, ...).

Examples
--------
>>> import sympy as sp
>>> import liealg
>>> x, y, th = sp.symbols("x y theta")
>>> unicycle = liealg.DriftlessSystem((x, y, th), (sp.Matrix([sp.cos(th), sp.sin(th), 0]), sp.Matrix([0, 0, 1])))
>>> liealg.generic_filtration(unicycle).growth
(2, 3)
"""
from .fields import DriftlessSystem, bracket, jacobian
from .filtration import (Filtration, degree_of_nonholonomy, filtration_at, generic_filtration, growth_vector,
                         is_regular, rank_condition)
from .group import endpoint, flow, group_inverse, group_product, trajectory
from . import models
from .models import chained, trailers, unicycle
from .field_model import FieldModel
from .nmpc import NMPCSettings, model_settings, paper_settings, simulate
from .reachability import horizon_row, horizon_table
from .steering import steer, steer_float

__version__ = "0.1.0"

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
