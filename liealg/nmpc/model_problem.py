"""The least-squares problem of one NMPC step on a user's model (a :class:`~liealg.flows.field_model.FieldModel`).

The same cost (1), (13), (14) and bounds as on the chained system, with the model's ``m`` inputs:
the ``Nc`` free moves ``z = (u_1, ..., u_Nc)`` (``m`` numbers each) give the ``Np`` moves of the
prediction by a constant matrix ``E`` (the moves after ``Nc`` held at the last free one, or zero),
and the model gives the states at the move ends and their Jacobian with respect to the moves, so
the residuals' Jacobian is ``J_model E`` scaled.  State bounds are imposed at ``substeps`` points
per move, by a second model of period ``Te / substeps``.  Where the model leaves its domain
(:class:`~liealg.flows.field_model.ModelDomainError`) the cost is ``+inf``: the Levenberg-Marquardt step
is rejected and damped, an explored start is ranked last.

It offers what :func:`liealg.nmpc.solver.levenberg_marquardt`, ``_slsqp`` and :func:`~liealg.nmpc.solver.refine_plan`
read of a problem (``gram``, ``residual_jac``, ``cost_of``, ``state_constraints``, ``violation``, ``bounds``, ...).
"""

from __future__ import annotations

import math

import numpy as np

from ..flows.field_model import FieldModel, ModelAccuracyError, ModelDomainError
from .prediction import move_index, residual_scale
from .settings import NMPCSettings

__all__ = ["ModelProblem", "move_matrix", "with_period", "accurate_flow"]


def _variant(model: FieldModel, Te: float, substeps: int | None) -> FieldModel:
    """The model's route with another move length or number of fixed steps, cached on ``model``."""
    cache = model.__dict__.setdefault("_variants", {})
    key = (float(Te), substeps)
    if key not in cache:
        method = {"exact": "exact", "casadi-dop853": "casadi", "scipy-dop853": "scipy"}.get(model.kind, "auto")
        cache[key] = FieldModel(
            model.system,
            key[0],
            method=method,
            substeps=substeps,
            jit=False if getattr(model, "_jit_option", None) is False else None,
        )
    return cache[key]


def with_period(model: FieldModel, Te: float) -> FieldModel:
    """The same model with moves of length ``Te`` (same route), cached on ``model``.

    A shorter move needs proportionally fewer fixed steps for the same accuracy (at least 2).  The
    state constraints between samples and the closed loop's check of ``max |x|`` use it.
    """
    steps = getattr(model, "substeps", None)
    steps = None if steps is None else max(2, math.ceil(steps * float(Te) / model.Te))
    return _variant(model, Te, steps)


def accurate_flow(model: FieldModel, x, u, tol: float = 1e-12, max_substeps: int = 1280) -> np.ndarray:
    """The state after one held move, to about ``tol`` (relative to ``1 + |x|``): the process of a closed loop.

    Exact and ``solve_ivp`` routes are accurate as they are.  The fixed-step route (order 8) is
    accurate to about 1e-10 for moves of moderate size (benchmarks/bench_model_flow.py) but not for
    every move a controller may choose (a car driven at a speed of 20); here the number of steps is
    doubled until two successive results agree to ``tol`` (the error of order 8 falls 256-fold per
    doubling, so the difference bounds the error of the coarser one), and the finer is returned.

    Parameters
    ----------
    model : FieldModel
    x : array_like, shape (n,)
    u : array_like, shape (m,)
    tol : float
        Agreement required between successive step counts.
    max_substeps : int
        Most fixed steps tried; beyond, :class:`~liealg.flows.field_model.ModelAccuracyError`.

    Returns
    -------
    numpy.ndarray, shape (n,)
    """
    if model.kind != "casadi-dop853":
        return model.flow(x, u)
    k = model.substeps
    prev = None
    while k <= max_substeps:
        try:
            cur = _variant(model, model.Te, k).flow(x, u)
        except ModelAccuracyError:  # too coarse for this move: refine
            cur = None
        if cur is not None and prev is not None and np.max(np.abs(cur - prev)) <= tol * (1 + np.max(np.abs(cur))):
            return cur
        prev, k = cur, 2 * k
    raise ModelAccuracyError(
        f"the held move u = {tuple(np.asarray(u, dtype=float))} does not settle to {tol:g} "
        f"with {max_substeps} fixed steps"
    )


def move_matrix(Np: int, Nc: int, m: int, tail: str = "hold", repeat: int = 1) -> np.ndarray:
    """The constant matrix ``E`` with ``moves.ravel() = E z``: ``Np repeat`` moves from ``Nc`` free ones.

    Parameters
    ----------
    Np, Nc, m : int
        Prediction and control horizons, inputs per move.
    tail : {"hold", "zero"}
        The moves after ``Nc``: the last free one, or zero.
    repeat : int
        Each move repeated ``repeat`` times (the substeps of the state constraints).

    Returns
    -------
    numpy.ndarray, shape (Np repeat m, Nc m)

    Examples
    --------
    >>> move_matrix(3, 2, 1).tolist()
    [[1.0, 0.0], [0.0, 1.0], [0.0, 1.0]]
    """
    E = np.zeros((Np * repeat * m, Nc * m))
    eye = np.eye(m)
    for j in range(Np):
        c = move_index(j, Nc, tail)
        if c is None:
            continue
        for r in range(repeat):
            row = (j * repeat + r) * m
            E[row : row + m, c * m : (c + 1) * m] = eye
    return E


class ModelProblem:
    """The least-squares problem of one NMPC step on ``model``, counting its evaluations.

    Parameters
    ----------
    model : FieldModel
        The prediction model (its ``Te`` is the sampling period; ``s.n``, ``s.m`` its dimensions).
    x0, y_d : sequences of n floats
        Model state and desired output.
    s : NMPCSettings
        The controller's settings.

    Examples
    --------
    >>> from liealg.flows.field_model import FieldModel
    >>> from liealg.models import unicycle
    >>> model = FieldModel(unicycle())
    >>> s = NMPCSettings(n=3, m=2, Np=2, Nc=1)
    >>> prob = ModelProblem(model, [0, 0, 0], [1, 0, 0], s)
    >>> round(prob.cost_of(np.array([0.5, 0.0])), 12)   # 1/2 short after one move, there after two
    0.25
    """

    def __init__(self, model: FieldModel, x0, y_d, s: NMPCSettings):
        if (s.n, s.m) != (model.n, model.m):
            raise ValueError(f"the settings are for n = {s.n}, m = {s.m}; the model has n = {model.n}, m = {model.m}")
        if abs(float(s.Te) - model.Te) > 1e-12 * max(1.0, model.Te):
            raise ValueError(f"the settings' Te = {s.Te} is not the model's move length {model.Te}")
        self.model, self.s = model, s
        self.x0 = np.array(x0, dtype=float)
        self.y_d = np.asarray(y_d, dtype=float)
        self.nvar = s.m * s.Nc
        self.scale = residual_scale(s)
        self._scale_flat = self.scale.ravel()
        self.unscale = float(s.weights()[-1])
        self.bounds = s.bounds()
        self.boxed = s.u_max is not None
        self.eye = np.eye(self.nvar)
        self.E = move_matrix(s.Np, s.Nc, s.m, s.tail)
        self.nfev = self.njev = self.flops = 0
        self._last = None

    def _moves(self, E: np.ndarray, z) -> np.ndarray:
        return (E @ np.asarray(z, dtype=float)).reshape(-1, self.s.m)

    def residual_jac(self, z):
        """Scaled residuals ``r`` (Np n, ordered (j, k)) and their Jacobian (Np n, Nc m); ``None`` off the domain."""
        self.nfev += 1
        self.njev += 1
        try:
            X, J = self.model.predict_jacobian(self.x0, self._moves(self.E, z))
        except ModelDomainError:
            return None
        r = ((X - self.y_d) * self.scale).ravel()
        return r, (J @ self.E) * self._scale_flat[:, None]

    def gram(self, z):
        """``[r J]^T [r J]`` at ``z`` (``r^T r = +inf`` off the domain: the step is rejected)."""
        got = self.residual_jac(z)
        if got is None:
            G = np.zeros((1 + self.nvar, 1 + self.nvar))
            G[0, 0] = np.inf
            return G
        B = np.column_stack(got)
        return B.T @ B

    def cost_of(self, z) -> float:
        last = self._last
        if last is not None and (last[0] is z or np.array_equal(last[0], z)):
            return last[1] * self.unscale
        self.nfev += 1
        try:
            X = self.model.predict(self.x0, self._moves(self.E, z))
        except ModelDomainError:
            return float("inf")
        return float(np.sum(((X - self.y_d) * self.scale) ** 2)) * self.unscale

    def _fine(self):
        s = self.s
        fine = getattr(self, "_fine_model", None)
        if fine is None:
            fine = self._fine_model = (
                with_period(self.model, self.model.Te / s.substeps),
                move_matrix(s.Np, s.Nc, s.m, s.tail, repeat=s.substeps),
            )
        return fine

    def state_constraints(self, z):
        """Values ``x_max - |x|`` as two-sided rows (>= 0 feasible) at the constraint points, and Jacobian."""
        self.nfev += 1
        self.njev += 1
        model, E = self._fine()
        xm = self.s.x_max_vector()
        try:
            X, J = model.predict_jacobian(self.x0, self._moves(E, z))
        except ModelDomainError:
            bad = np.full(2 * E.shape[0] // self.s.m * self.s.n, -1.0)
            return bad, np.zeros((bad.size, self.nvar))
        S = J @ E
        return np.concatenate([(xm - X).ravel(), (xm + X).ravel()]), np.vstack([-S, S])

    def violation(self, z) -> float:
        """Largest violation of the state bounds at the constraint points (``inf`` off the domain)."""
        if self.s.x_max is None:
            return 0.0
        self.nfev += 1
        model, E = self._fine()
        try:
            X = model.predict(self.x0, self._moves(E, z))
        except ModelDomainError:
            return float("inf")
        return float(max(0.0, np.max(np.abs(X) - self.s.x_max_vector())))
