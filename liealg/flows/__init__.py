"""Flows of held inputs of a driftless system, and the prediction model built on them.

A *move* holds the inputs ``u = (u_1..u_m)`` constant for a time; these modules give the states
that moves reach, exactly, enclosed in balls or numerically.

- :mod:`.held` -- exact (polynomial triangular), Lie-series, closed-form and numerical flows;
- :mod:`.field_model` -- the prediction model of a user's system for NMPC: the states of ``N``
  moves and their Jacobian (exact flows, or CasADi's DOP853 in fixed steps);
- :mod:`.compiled_move` -- one CasADi move as C code, compiled once and cached;
- :mod:`.independent_replay` -- moves replayed by ``solve_ivp``, independently of the integrator
  that chose them.

``liealg.flows`` was the module now at :mod:`.held`: its names are imported here.

May use: :mod:`liealg.lie`.
"""

from .compiled_move import JIT_AFTER, CompiledMove, cache_dir, compiler, library_for, start_compile
from .field_model import FieldModel, ModelAccuracyError, ModelDomainError, domain_guards, to_casadi
from .held import (
    ClosedFormFlow,
    LieSeriesFlow,
    NotEnclosable,
    NumericalFlow,
    PolynomialFlow,
    ball_evaluator,
    held_flow,
    is_polynomial_system,
    triangular_order,
)
from .independent_replay import replay

__all__ = [
    # held
    "triangular_order",
    "is_polynomial_system",
    "PolynomialFlow",
    "LieSeriesFlow",
    "ClosedFormFlow",
    "NumericalFlow",
    "held_flow",
    "NotEnclosable",
    "ball_evaluator",
    # field_model
    "FieldModel",
    "ModelDomainError",
    "ModelAccuracyError",
    "domain_guards",
    "to_casadi",
    # compiled_move
    "JIT_AFTER",
    "cache_dir",
    "compiler",
    "CompiledMove",
    "library_for",
    "start_compile",
    # independent_replay
    "replay",
]
