"""NMPC of a (2,n) chained system on its exact discrete model (Sections IV-V, Fig. 1, eqs. (1)-(2), (11)-(14)).

The model.  A control ``(v, w)`` held for a time ``t`` moves the chained system (6) from ``x`` to
``x . e^{t(X1 v + X2 w)}(0)`` (left invariance for the group law (A.16)), that is, with 0-based
indices (``x[0]`` is the paper's ``x_1``)::

    x_0(t) = x_0 + v t,   x_k(t) = sum_{m=0}^{k-1} (v t)^m / m! x_{k-m} + v^{k-1} w t^k / k!  (k >= 1)

a polynomial of degree ``k`` in ``t``.  The prediction (11)-(12) is therefore exact: no ODE
solver is in the loop, and the Jacobian of the predicted states with respect to the moves is
analytic (forward sensitivities through the lower-triangular flow matrices ``exp(A v t)``).
:mod:`liealg.chained.group` is the exact reference; the tests compare this vectorised float version with
it in exact Fractions.

Index convention (the printed (1)-(2) is off by one, see the transcription).  At time ``k`` the
plan has ``Nc`` free moves ``u(k), ..., u(k+Nc-1)``; the moves ``u(k+Nc), ..., u(k+Np-1)`` are
held equal to the last free move ``u(k+Nc-1)`` (the paper's "constant and equal to the last
move"; ``tail="zero"`` sets them to zero instead, for the study of Section "why it stalls").  The
cost (1), (13), (14) is

    J = sum_{j=1}^{Np} e_j^T Q(j) e_j,   e_j = y_d(k+j|k) - y_m(k+j|k),   Q(j) = alpha^{j-1} Q(1),

with no terminal term ``F``.  Internal Model Control (Fig. 1): ``y_d = y_ref - eps``,
``eps(k) = y_p(k) - y_m(k)``.

The solver.  ``J`` is a sum of squares, so the moves are found by a Levenberg-Marquardt method with
the analytic Jacobian and the box bounds on ``(v, w)``: each step minimises the damped Gauss-Newton
model (2Nc x 2Nc normal equations, Cholesky by LAPACK ``dposv``), exactly on the box when there
are bounds (a small active-set method, :func:`_box_qp`; clipping a free step instead stalls for
hundreds of iterations when bounds bind).  The samples with their Jacobian are two matrix products
per evaluation, and ``J^T J``, ``J^T r``, ``r^T r`` one Gram product (:class:`.samples.SampleLayout`,
:meth:`.solver.Problem.gram`), no loop over the horizon (the layout keeps work buffers: one evaluation at
a time per process, not thread-safe).  When bounds on the states are
given and the Levenberg-Marquardt plan violates them on the prediction (checked at the samples and
at ``substeps`` points inside every interval), the plan is re-solved by SLSQP with analytic
gradients of the cost and of the state constraints (imposed at the same points).  A feasible local
minimiser of the relaxed problem is a local minimiser of the constrained one, so the first stage
loses nothing.  Every solve returns a :class:`SolveReport`; a failed solve is reported, never hidden.

The rooms: :mod:`.settings` (the settings and the simulations' data), :mod:`.reference` (the float
reference evaluator, one move at a time, and the exact extrema between samples),
:mod:`.prediction` (states at any times with the Jacobian, and the cost), :mod:`.samples` (the
solver's fast evaluation of the samples), :mod:`.model_problem` (the same problem on a user's
model, :class:`liealg.flows.field_model.FieldModel`: ``simulate(..., model=...)``), :mod:`.solver`
(one optimisation), :mod:`.first_step`
(the first step's search over many starts), :mod:`.closed_loop` (Fig. 1), :mod:`.engine` (which
inner loop runs: ``NMPCSettings.engine``) and :mod:`.compiled` (the same Levenberg-Marquardt loop,
box QP and evaluations compiled by numba, the optional extra ``fast``; the numpy loop of
:mod:`.solver` is the reference the tests hold it to); and around the loop, :mod:`.model_steering`
(exact steering of a user's 2-input model through its chained form, the ``finish`` of a closed
loop on a model) and :mod:`.sweep` (many independent closed loops: the jobs, their seeds, one pure
job function).  Every public name is re-exported here: ``from liealg.nmpc import simulate`` is the
way to import.

May use: :mod:`liealg.arguments`, :mod:`liealg.lie`, :mod:`liealg.flows`, :mod:`liealg.chained`.
"""

from __future__ import annotations

from .closed_loop import ClosedLoop, simulate
from .first_step import STEERING_STEPS, FirstSearch, first_search, search_starts, steering_starts
from .model_problem import ModelProblem, move_matrix
from .model_steering import ChainedChart, ModelSteering, SingularPath, chained_moves, first_within, steer_model
from .prediction import cost, expand_moves, predict, predict_with_jacobian, stationary_zero_plan, zero_plan_gradient
from .reference import flow_float, homogeneous_norm, interval_max_abs
from .settings import MULTISTART, MULTISTART_STEERED, PAPER_X0, NMPCSettings, model_settings, paper_settings
from .solver import SolveReport, solve
from .sweep import ROW_KEYS, grid_states, job_seed, make_jobs, random_states, run_job, steps_to_reach

__all__ = [
    "NMPCSettings",
    "MULTISTART",
    "MULTISTART_STEERED",
    "SolveReport",
    "ClosedLoop",
    "paper_settings",
    "model_settings",
    "ModelProblem",
    "move_matrix",
    "PAPER_X0",
    "flow_float",
    "predict",
    "predict_with_jacobian",
    "expand_moves",
    "cost",
    "solve",
    "FirstSearch",
    "first_search",
    "search_starts",
    "steering_starts",
    "STEERING_STEPS",
    "simulate",
    "interval_max_abs",
    "stationary_zero_plan",
    "zero_plan_gradient",
    "homogeneous_norm",
    # model_steering
    "SingularPath",
    "ChainedChart",
    "ModelSteering",
    "chained_moves",
    "steer_model",
    "first_within",
    # sweep
    "job_seed",
    "random_states",
    "grid_states",
    "make_jobs",
    "run_job",
    "steps_to_reach",
    "ROW_KEYS",
]
