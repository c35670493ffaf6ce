"""Numerical held-input flows of a horizon profile: CasADi's fixed-step DOP853, replayed by ``solve_ivp``.

A witness search evaluates the endpoint map ``s`` of ``Nc`` held moves (:mod:`liealg.flows.held`)
thousands of times.  Where the flows have no closed form (the trailers), :class:`CasadiFlow`
evaluates it with the CasADi route of :class:`liealg.flows.field_model.FieldModel`: DOP853 in fixed
steps, one compiled function of the ``Nc`` moves with its Jacobian by automatic differentiation
(about a millisecond per call).  The number of steps per move follows the size of the moves
(``h max|u| <= 0.5``, doubled while DOP853's own error estimate exceeds ``1e-6``, at most 160):
accurate to about ``1e-10`` on the trailers for moves up to 32 (the error estimate exceeds the
true error 10 to 1000 times), enough for a search whose results are polished on ``solve_ivp``.

Nothing is reported on the fixed-step flow alone: a witness found on it is polished by a few
Gauss-Newton steps on ``solve_ivp`` (DOP853 with the variational equations,
:class:`liealg.flows.held.NumericalFlow`) and replayed by ``solve_ivp`` (DOP853, ``rtol = atol = 1e-13``,
the right-hand side from sympy, not from CasADi, :meth:`liealg.flows.field_model.FieldModel.reference`);
the residual stated is the replay's.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from ..flows.held import NumericalFlow, held_flow
from ..lie.fields import DriftlessSystem

__all__ = [
    "CasadiFlow",
    "search_flow",
    "replay_endpoint",
    "polish_on_solve_ivp",
    "polish",
    "REPLAY_TOLERANCE",
    "REPLAY_METHOD",
]

#: ``rtol = atol`` of the ``solve_ivp`` replay of a numerical witness.
REPLAY_TOLERANCE = 1e-13
#: The replay, as the reports state it.
REPLAY_METHOD = f"solve_ivp (DOP853, rtol = atol = {REPLAY_TOLERANCE:g}; right-hand side from sympy)"


def _reference_model(system: DriftlessSystem):
    from ..flows.field_model import FieldModel

    return FieldModel(system, method="scipy")


def replay_endpoint(system: DriftlessSystem, point: Sequence, U, tol: float = REPLAY_TOLERANCE, model=None):
    """The endpoint of the held moves ``U`` from ``point`` by ``solve_ivp`` (DOP853, ``rtol = atol = tol``).

    Parameters
    ----------
    system : DriftlessSystem
    point : sequence of numbers
        The start ``z0``.
    U : array_like, shape (Nc, m)
        The moves (``Te = 1``).
    tol : float
        ``rtol = atol`` of ``solve_ivp``.
    model : FieldModel, optional
        A model of ``system`` to reuse (its :meth:`~liealg.flows.field_model.FieldModel.reference`).

    Returns
    -------
    numpy.ndarray or None
        The endpoint; ``None`` where the trajectory leaves the domain of the fields.

    Examples
    --------
    >>> from liealg.models import unicycle
    >>> [round(float(c), 12) for c in replay_endpoint(unicycle(), (0, 0, 0), [[1, 0]])]
    [1.0, 0.0, 0.0]
    """
    from ..flows.field_model import ModelDomainError

    model = model if model is not None else _reference_model(system)
    try:
        return model.reference(np.array([float(sp.N(c)) for c in point]), np.asarray(U, float), tol=tol)[-1]
    except (ModelDomainError, ValueError, ArithmeticError):
        return None


def polish_on_solve_ivp(
    system: DriftlessSystem,
    point: Sequence,
    target,
    U,
    iterations: int = 4,
    numerical: NumericalFlow | None = None,
    model=None,
    deadline: float | None = None,
):
    """Gauss-Newton steps on ``solve_ivp`` flows, then the replay: ``(U, replay residual)``.

    Each step is the min-norm solution of ``J du = target - s(U)`` with ``s(U)`` the replay
    (:func:`replay_endpoint`, ``1e-13``) and ``J`` from the variational equations
    (:class:`~liealg.flows.held.NumericalFlow`, ``1e-12``); steps are kept while the replayed residual
    ``max |s(U) - target|`` decreases.  ``deadline`` (``time.perf_counter()``) stops between integrations.
    """
    import time

    target = np.asarray(target, float)
    U = np.asarray(U, float)
    model = model if model is not None else _reference_model(system)
    end = replay_endpoint(system, point, U, model=model)
    if end is None:
        return U, np.inf
    res = float(np.max(np.abs(end - target)))
    numerical = numerical if numerical is not None else NumericalFlow(system, point)
    for _ in range(iterations):
        if res < 1e-14 or (deadline is not None and time.perf_counter() > deadline):
            break
        got = numerical.evaluate(U)
        if got is None:
            break
        step = np.linalg.lstsq(got[1], target - end, rcond=None)[0]  # the replay's residual, the Jacobian at 1e-12
        Un = U + step.reshape(U.shape)
        end_n = replay_endpoint(system, point, Un, model=model)
        if end_n is None:
            break
        rn = float(np.max(np.abs(end_n - target)))
        if not rn < res:
            break
        U, res, end = Un, rn, end_n
    return U, res


class CasadiFlow:
    """Held-input flows by CasADi's fixed-step DOP853 (``kind = "numerical"``), steps following the moves.

    Parameters
    ----------
    system : DriftlessSystem
        Fields CasADi can translate (:func:`liealg.flows.field_model.to_casadi`); else ``ValueError``.
    point : sequence
        The start ``z0``.
    step_rate : float
        Largest ``h max|u|`` of a fixed step (``h = 1 / substeps``).
    max_error_estimate : float
        DOP853's error estimate (summed over a prediction) above which the steps are doubled.
    max_substeps : int
        Most steps per move; beyond, the moves are not evaluated (``None``).

    Attributes
    ----------
    evaluations : int
        Calls of :meth:`evaluate` so far (a search states them).

    Examples
    --------
    >>> from liealg.models import trailers
    >>> flow = CasadiFlow(trailers(1), (0, 0, 0, 0))
    >>> z, J = flow.evaluate([[1.0, 0.0]])
    >>> [round(float(c), 9) for c in z], J.shape
    ([1.0, 0.0, 0.0, 0.0], (4, 2))
    """

    kind = "numerical"
    method = "CasADi DOP853 in fixed steps (h max|u| <= 0.5, doubled while the error estimate exceeds 1e-6)"

    def __init__(
        self,
        system: DriftlessSystem,
        point: Sequence,
        step_rate: float = 0.5,
        max_error_estimate: float = 1e-6,
        max_substeps: int = 160,
    ):
        from ..flows.field_model import FieldModel

        self.system = system
        self.n, self.m = system.dimension, system.inputs
        self.point = tuple(float(sp.N(c)) for c in point)
        self._z0 = np.array(self.point, float)
        self.step_rate = float(step_rate)
        self.max_error_estimate = float(max_error_estimate)
        self.max_substeps = int(max_substeps)
        self._models: dict = {}
        self._model(10)  # translate the fields now: ValueError / ImportError here, not in a search
        self._reference = FieldModel(system, method="scipy")
        self._numerical: NumericalFlow | None = None
        self.evaluations = 0

    def _model(self, substeps: int):
        from ..flows.field_model import FieldModel

        if substeps not in self._models:
            self._models[substeps] = FieldModel(
                self.system, method="casadi", substeps=substeps, max_error_estimate=self.max_error_estimate
            )
        return self._models[substeps]

    def substeps_for(self, U) -> int:
        """The first number of steps per move tried for the moves ``U``: ``10 * 2^j``, ``h max|u| <= step_rate``."""
        big = float(np.max(np.abs(np.asarray(U, float)))) if np.size(U) else 0.0
        k = 10
        while k * self.step_rate < big and k < self.max_substeps:
            k *= 2
        return k

    def evaluate(self, U):
        """``(z, J)``: the endpoint and ``ds/du`` (columns move-major), or ``None`` where undefined."""
        from ..flows.field_model import ModelAccuracyError, ModelDomainError

        U = np.asarray(U, float)
        self.evaluations += 1
        if not np.all(np.isfinite(U)):
            return None
        k = self.substeps_for(U)
        while k <= self.max_substeps:
            try:
                X, J = self._model(k).predict_jacobian(self._z0, U)
            except ModelAccuracyError:
                k *= 2
                continue
            except (ModelDomainError, ValueError):
                return None
            return X[-1], J[-self.n :, :]
        return None

    def replay(self, U):
        """The endpoint by ``solve_ivp`` (:func:`replay_endpoint`), or ``None``."""
        return replay_endpoint(self.system, self.point, U, model=self._reference)

    def polish(self, target, U, deadline: float | None = None):
        """:func:`polish_on_solve_ivp` from ``U``: ``(U, replay residual)``."""
        if self._numerical is None:
            self._numerical = NumericalFlow(self.system, self.point)
        return polish_on_solve_ivp(
            self.system, self.point, target, U, numerical=self._numerical, model=self._reference, deadline=deadline
        )


def search_flow(system: DriftlessSystem, point: Sequence):
    """The flows a horizon profile searches on: :func:`liealg.flows.held.held_flow`, numerical ones by CasADi.

    Exact and enclosed flows are returned as they are; in place of :class:`~liealg.flows.held.NumericalFlow`
    a :class:`CasadiFlow` when CasADi is installed and translates the fields.  Returns
    ``(flow, reason)``.

    Examples
    --------
    >>> from liealg.models import trailers
    >>> flow, reason = search_flow(trailers(1), (0, 0, 0, 0))
    >>> type(flow).__name__, flow.kind
    ('CasadiFlow', 'numerical')
    """
    flow, reason = held_flow(system, point)
    if flow.kind != "numerical":
        return flow, reason
    head = reason.rpartition("; ")[0]
    try:
        fast = CasadiFlow(system, point)
    except (ImportError, ValueError) as exc:
        why = (
            "CasADi is not installed" if isinstance(exc, ImportError) else f"CasADi cannot translate the fields ({exc})"
        )
        return flow, (
            head + "; " if head else ""
        ) + f"numerical flows (solve_ivp DOP853 with variational equations; {why})"
    return fast, (head + "; " if head else "") + (
        "numerical flows (" + CasadiFlow.method + "; every witness "
        "polished and replayed by solve_ivp DOP853, rtol = atol = 1e-13)"
    )


def polish(flow, target, U, deadline: float | None = None):
    """:func:`polish_on_solve_ivp` for any double-precision flow (:mod:`liealg.flows.held`, or :class:`CasadiFlow`)."""
    if isinstance(flow, CasadiFlow):
        return flow.polish(target, U, deadline=deadline)
    numerical = flow if isinstance(flow, NumericalFlow) else None
    return polish_on_solve_ivp(flow.system, flow.point, target, U, numerical=numerical, deadline=deadline)
