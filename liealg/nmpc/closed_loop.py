"""The closed loop of Fig. 1: the NMPC with Internal Model Control, warm starts, a terminal mode."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .first_step import FirstSearch, first_search
from .model_problem import accurate_flow, with_period
from .reference import flow_float, homogeneous_norm, interval_max_abs
from .settings import NMPCSettings
from .solver import SolveReport, solve

__all__ = ["ClosedLoop", "simulate"]


@dataclass
class ClosedLoop:
    """A closed-loop run of the NMPC (process, model, plans, solve reports)."""

    settings: NMPCSettings
    """The settings used."""
    x: np.ndarray
    """Process states ``x_p(0..steps)``, shape ``(steps+1, n)``."""
    y: np.ndarray
    """Process outputs ``y_p(0..steps)`` (state plus output disturbance)."""
    u: np.ndarray
    """Applied moves, shape ``(steps, m)`` (``(v, w)`` for the chained system)."""
    reports: list = field(default_factory=list)
    """One :class:`SolveReport` per step."""
    y_ref: np.ndarray | None = None
    """The reference (constant)."""
    first_search: FirstSearch | None = None
    """What the first-step search tried (:func:`first_search`); ``None`` when the first plan was given."""
    model: object = None
    """The user's model (a :class:`~liealg.flows.field_model.FieldModel`), or ``None``: the chained system."""

    #: Points per sampling period where :meth:`between_samples_max_abs` samples a user's model.
    CHECK_POINTS = 32

    def costs(self) -> list:
        """The optimal cost of each solve, in order (``nan`` for a step of the steering terminal mode)."""
        return [float(r.cost) for r in self.reports]

    def residual(self, k: int) -> float:
        """``||y_p(k) - y_ref||_2`` after ``k`` steps (``k <= steps``)."""
        return float(np.linalg.norm(self.y[k] - self.y_ref))

    def failures(self) -> list:
        """Steps whose solve did not succeed, with status and message."""
        return [
            {"step": i, "status": r.status, "cost": r.cost, "violation": r.violation}
            for i, r in enumerate(self.reports)
            if not r.success
        ]

    def between_samples_max_abs(self) -> np.ndarray:
        """``max |x_k(t)|`` of the process over the whole run, per component: exact (root-based) on the
        chained system; on a user's model, at :attr:`CHECK_POINTS` points per sampling period (the
        model's flow of the applied moves)."""
        m = np.abs(self.x[0]).copy()
        if self.model is not None:
            fine = with_period(self.model, self.model.Te / self.CHECK_POINTS)
            for i, u in enumerate(self.u):
                X = fine.predict(self.x[i], np.repeat(u[None, :], self.CHECK_POINTS, axis=0))
                m = np.maximum(m, np.abs(X).max(axis=0))
            return m
        for i, (v, w) in enumerate(self.u):
            m = np.maximum(m, interval_max_abs(self.x[i], v, w, self.settings.Te))
        return m

    def max_violation(self) -> float:
        """Largest violation of the bounds on ``(v, w)`` and on the states (between samples too)."""
        s = self.settings
        viol = 0.0
        if s.u_max is not None:
            viol = max(viol, float(np.max(np.abs(self.u) - np.asarray(s.u_max))))
        if s.x_max is not None:
            viol = max(viol, float(np.max(self.between_samples_max_abs() - s.x_max_vector())))
        return max(viol, 0.0)


def simulate(
    s: NMPCSettings,
    x0: Sequence[float] | np.ndarray,
    steps: int,
    *,
    y_ref=None,
    process: Callable | None = None,
    output_disturbance=None,
    imc: str = "parallel",
    warm: str = "shift",
    guess=None,
    multistart: int | None = None,
    finish: float | None = None,
    model=None,
) -> ClosedLoop:
    """Closed loop of Fig. 1 for ``steps`` sampling periods.

    Parameters
    ----------
    s : NMPCSettings
        The controller's settings.
    x0 : sequence of float
        Initial process state (the model starts there too).
    steps : int
        Number of sampling periods.
    y_ref : sequence of float, optional
        Constant reference (default: the origin, as in Section V).
    process : callable ``(x, v, w, Te) -> x_next``, optional
        The process; default the exact model (then ``eps = 0`` up to the disturbance).  With a
        user's ``model``: ``(x, u) -> x_next``, default the model's flow.
    output_disturbance : array (n,) or callable ``k -> array``, optional
        Added to the process state to make the measured output ``y_p``.
    imc : {"parallel", "reset", "off"}
        ``"parallel"`` (Fig. 1: the model runs in parallel from ``x0``, ``eps = y_p - y_m``),
        ``"reset"`` (the model is re-initialised with ``y_p`` each step, ``eps`` is the one-step
        prediction error) or ``"off"`` (parallel model, ``eps`` ignored: no IMC correction).
    warm : {"shift", "zero"}
        ``"shift"`` (the last plan shifted by one, last move repeated) or ``"zero"``.
    guess : array (Nc, 2), optional
        Initial plan of the first step; default: the first-step search of :func:`first_search`
        (the zero plan, exact-steering plans, ``multistart`` seeded random plans), whose record is
        :attr:`ClosedLoop.first_search`.
    multistart : int, optional
        Random plans of the first-step search (default ``s.random_starts()``).
    finish : float, optional
        The fix of the residual floor (a terminal ingredient, dual mode): once the error
        ``||y_p - y_ref||`` is below ``finish`` (and ``Nc >= n``), the exact n-move steering of
        :func:`liealg.chained.steering.steer_float` from the model state to ``y_d`` is applied open loop
        (moves of size ``homogeneous_norm(error)``), then the NMPC resumes.  ``None``: the paper's
        NMPC alone.
    model : FieldModel, optional
        A user's model (:class:`liealg.flows.field_model.FieldModel`; ``s.n``, ``s.m``, ``s.Te`` its
        dimensions and move length, e.g. from :func:`liealg.nmpc.model_settings`): the same
        controller predicts with it; the process and the parallel model are its flow made accurate
        to about 1e-12 (:func:`liealg.nmpc.model_problem.accurate_flow`).
        Default: the exact chained model.

    Returns
    -------
    ClosedLoop
        States, moves, the report of every solve and the first-step search.
    """
    from ..arguments import integer

    if not isinstance(s, NMPCSettings):
        raise TypeError(f"s must be an NMPCSettings, got {type(s).__name__}")
    steps = integer(steps, "steps", low=1)
    n = s.n
    x0 = np.asarray(x0, dtype=float)
    if x0.ndim != 1 or len(x0) != n:
        raise ValueError(f"x0 has {x0.size} components, the system has n = {n}")
    if not np.all(np.isfinite(x0)):
        raise ValueError(f"x0 must be finite, got {x0.tolist()}")
    y_ref = np.zeros(n) if y_ref is None else np.asarray(y_ref, dtype=float)
    if y_ref.shape != (n,) or not np.all(np.isfinite(y_ref)):
        raise ValueError(f"y_ref must be {n} finite numbers, got {y_ref.tolist()}")
    if model is not None:
        if finish is not None:
            raise ValueError("the terminal mode (finish) steers the chained system; it has no user-model version")

        def step(x, u):  # the parallel model: the model's flow, made accurate
            return accurate_flow(model, x, u)

        if process is None:
            process = step
    else:
        if process is None:
            process = flow_float
        step = None
    if imc not in ("parallel", "reset", "off"):
        raise ValueError(f"imc must be 'parallel', 'reset' or 'off', got {imc!r}")

    def dist(k):
        if output_disturbance is None:
            return np.zeros(n)
        return np.asarray(output_disturbance(k) if callable(output_disturbance) else output_disturbance, dtype=float)

    xs = [x0]
    ys = [x0 + dist(0)]
    xm = x0.copy()
    us = []
    reports = []
    plan = guess
    # a user's model has no steering starts: first_search then takes the full count
    ms = multistart if multistart is not None else (s.random_starts() if model is None else None)
    searched = None
    prev_pred = None
    queue: list = []
    for k in range(steps):
        y_p = ys[-1]
        if imc == "reset":
            eps = y_p - prev_pred if prev_pred is not None else np.zeros(n)
            start = y_p
        else:
            eps = y_p - xm if imc == "parallel" else np.zeros(n)
            start = xm
        y_d = y_ref - eps
        if queue:
            rep = queue.pop(0)
        elif finish is not None and s.Nc >= n and 0 < np.linalg.norm(y_p - y_ref) < finish:
            queue = _steering_reports(start, y_d, s)
            rep = queue.pop(0)
        elif k == 0 and plan is None:
            rep, searched = first_search(start, y_d, s, starts=ms, model=model)
        else:
            rep = solve(start, y_d, s, guess=plan, model=model)
        reports.append(rep)
        u = np.array(rep.u[0], dtype=float)
        us.append(u)
        base = start if imc == "reset" else xm
        if step is None:
            xs.append(np.asarray(process(xs[-1], u[0], u[1], s.Te), dtype=float))
            xm = flow_float(base, u[0], u[1], s.Te)
        else:
            xs.append(np.asarray(process(xs[-1], u), dtype=float))
            xm = np.asarray(step(base, u), dtype=float)
        ys.append(xs[-1] + dist(k + 1))
        prev_pred = xm
        if warm == "shift":
            plan = np.vstack([rep.u[1:], rep.u[-1:]]) if s.Nc > 1 else rep.u.copy()
        else:
            plan = None
    return ClosedLoop(
        settings=s,
        x=np.array(xs),
        y=np.array(ys),
        u=np.array(us).reshape(len(us), s.m),
        reports=reports,
        y_ref=y_ref,
        first_search=searched,
        model=model,
    )


def _steering_reports(start, y_d, s: NMPCSettings) -> list:
    """The n exact steering moves from ``start`` to ``y_d`` as n one-move reports (dual mode)."""
    from ..chained.group import group_inverse, group_product
    from ..chained.steering import steer_float

    t0 = time.perf_counter()
    e = np.array(group_product(group_inverse([float(c) for c in y_d]), [float(c) for c in start]))
    # steer the dilated error Delta_{1/a}(e) (unit size) to the identity, then scale the moves by a
    # (homogeneity; left invariance makes steering e to 0 the same as start to y_d)
    a = homogeneous_norm(e)
    r = np.maximum(np.arange(s.n), 1).astype(float)
    v, w = steer_float(e / a**r, np.zeros(s.n), nc=s.n)
    v, w = v * a / s.Te, w * a / s.Te
    seconds = (time.perf_counter() - t0) / s.n
    out = []
    for i in range(s.n):
        plan = np.zeros((s.Nc, 2))
        plan[: s.n - i] = np.column_stack([v[i:], w[i:]])
        out.append(
            SolveReport(
                u=plan,
                cost=float("nan"),
                status="converged",
                success=True,
                iterations=0,
                nfev=0,
                njev=0,
                seconds=seconds,
                method="steering (terminal mode)",
            )
        )
    return out
