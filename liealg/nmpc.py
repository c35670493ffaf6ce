"""NMPC of a (2,n) chained system on its exact discrete model (Sections IV-V, Fig. 1, eqs. (1)-(2), (11)-(14)).

The model.  A control ``(v, w)`` held for a time ``t`` moves the chained system (6) from ``x`` to
``x . e^{t(X1 v + X2 w)}(0)`` (left invariance for the group law (A.16)), that is, with 0-based
indices (``x[0]`` is the paper's ``x_1``)::

    x_0(t) = x_0 + v t,   x_k(t) = sum_{m=0}^{k-1} (v t)^m / m! x_{k-m} + v^{k-1} w t^k / k!  (k >= 1)

a polynomial of degree ``k`` in ``t``.  The prediction (11)-(12) is therefore exact: no ODE
solver is in the loop, and the Jacobian of the predicted states with respect to the moves is
analytic (forward sensitivities through the lower-triangular flow matrices ``exp(A v t)``).
:mod:`liealg.group` is the exact reference; the tests compare this vectorised float version with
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
per evaluation, and ``J^T J``, ``J^T r``, ``r^T r`` one Gram product (:class:`_SampleLayout`,
:meth:`_Problem.gram`), no loop over the horizon (the layout keeps work buffers: one evaluation at
a time per process, not thread-safe).  When bounds on the states are
given and the Levenberg-Marquardt plan violates them on the prediction (checked at the samples and
at ``substeps`` points inside every interval), the plan is re-solved by SLSQP with analytic
gradients of the cost and of the state constraints (imposed at the same points).  A feasible local
minimiser of the relaxed problem is a local minimiser of the constrained one, so the first stage
loses nothing.  Every solve returns a :class:`SolveReport`; a failed solve is reported, never hidden.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

__all__ = [
    "NMPCSettings",
    "MULTISTART",
    "MULTISTART_STEERED",
    "SolveReport",
    "ClosedLoop",
    "paper_settings",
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
    "simulate",
    "interval_max_abs",
    "stationary_zero_plan",
    "zero_plan_gradient",
    "homogeneous_norm",
]


# --------------------------------------------------------------------------------------------
# Settings
# --------------------------------------------------------------------------------------------
#: Random plans of the first-step search while ``Nc < n + 3``: the fewest of the ladder 4, 8, 12,
#: 16, 24 that find the best first plan of every simulation of Section V and Nc in 1..6 on seeds
#: 0..4 (16 misses it once, simulation 4 with Nc = 6; benchmarks/bench_first_search.py).
MULTISTART = 24
#: Random plans of the first-step search when ``Nc >= n + 3``: the exact-steering starts of every
#: length n..n+3 find the best plan alone there (Nc = 8, 10), 4 random plans on every seed; 8 keep
#: a margin and hold the first step under a second (benchmarks/bench_first_search.py).
MULTISTART_STEERED = 8


@dataclass(frozen=True)
class NMPCSettings:
    """Settings of the NMPC of Section IV (defaults: the (2,5) simulations of Section V).

    Parameters
    ----------
    n : int
        Dimension of the (2,n) chained system (the paper simulates n = 5).
    Te : float
        Sampling period ``T_e`` in seconds; each move is held for ``T_e`` (12).
    Np : int
        Prediction horizon ``N_p`` (number of predicted samples in the cost).
    Nc : int
        Control horizon ``N_c``: number of free moves, ``1 <= Nc <= Np``.
    alpha : float
        Growth of the weights (14): ``Q(j) = alpha Q(j-1)``, ``alpha >= 1``.
    q1 : tuple, optional
        Diagonal of ``Q(1)`` (length n); ``None`` is the identity, as in Section V.
    u_max : tuple, optional
        Bounds ``(v_max, w_max)``: ``|v| <= v_max``, ``|w| <= w_max``; ``None``: no bound.
    x_max : float | tuple, optional
        Bound on the states over the prediction, ``|x_i(t)| <= x_max[i]`` (a number for all i);
        ``None``: no state bound. Imposed at the samples and at ``substeps`` points inside each
        interval; the closed-loop trajectory is then checked exactly between samples
        (:func:`interval_max_abs`).
    substeps : int
        Points per interval (the sample included) where state bounds are imposed in the solver.
    tail : str
        Moves after the ``Nc`` free ones: ``"hold"`` (the paper: equal to the last free move) or
        ``"zero"``.
    max_iter : int
        Iteration limit of each solve (Levenberg-Marquardt or SLSQP).
    tol : float
        Relative tolerance on the cost decrease / projected gradient / step of a solve.
    multistart : int or None
        Seeded random plans of the first-step search of a closed loop (:func:`first_search`), besides
        the zero plan and the exact-steering plans; ``None`` (default): :meth:`random_starts`'s
        schedule, 24 or 8 by the control horizon.
    seed : int
        Seed of the random plans of the first-step search.
    first_explore : int
        Most Levenberg-Marquardt iterations that explore each start of the first-step search.
    first_tol : float
        Relative tolerance that stops the exploration of a start (near the bottom of its basin).
    first_refine : int
        Lowest explored plans of the first-step search that are solved to convergence (from the random
        starts, and as many from the structured ones: zero, continuation, steering).
    first_continuation : bool
        First-step search with continuation in Nc (the best plan for ``Nc - 1``, padded, as a start).
    first_steering : bool
        First-step search with the exact-steering starts of :func:`steering_starts` (when Nc >= n).

    Examples
    --------
    >>> s = NMPCSettings(u_max=(2.0, 2.0), x_max=4.0)
    >>> s.Np, s.Nc, s.alpha, s.weights()[:3].tolist()
    (10, 5, 5.0, [1.0, 5.0, 25.0])
    """

    n: int = 5
    """Dimension of the (2,n) chained system (the paper simulates n = 5)."""
    Te: float = 1.0
    """Sampling period ``T_e`` in seconds; each move is held for ``T_e`` (12)."""
    Np: int = 10
    """Prediction horizon ``N_p`` (number of predicted samples in the cost)."""
    Nc: int = 5
    """Control horizon ``N_c``: number of free moves, ``1 <= Nc <= Np``."""
    alpha: float = 5.0
    """Growth of the weights (14): ``Q(j) = alpha Q(j-1)``, ``alpha >= 1``."""
    q1: tuple | None = None
    """Diagonal of ``Q(1)`` (length n); ``None`` is the identity, as in Section V."""
    u_max: tuple | None = None
    """Bounds ``(v_max, w_max)``: ``|v| <= v_max``, ``|w| <= w_max``; ``None``: no bound."""
    x_max: float | tuple | None = None
    """Bound on the states over the prediction, ``|x_i(t)| <= x_max[i]`` (a number for all i);
    ``None``: no state bound.  Imposed at the samples and at ``substeps`` points inside each
    interval; the closed-loop trajectory is then checked exactly between samples
    (:func:`interval_max_abs`)."""
    substeps: int = 4
    """Points per interval (the sample included) where state bounds are imposed in the solver."""
    tail: str = "hold"
    """Moves after the ``Nc`` free ones: ``"hold"`` (the paper: equal to the last free move) or
    ``"zero"``."""
    max_iter: int = 300
    """Iteration limit of each solve (Levenberg-Marquardt or SLSQP)."""
    tol: float = 1e-10
    """Relative tolerance on the cost decrease / projected gradient / step of a solve."""
    multistart: int | None = None
    """Seeded random plans of the first-step search of a closed loop (:func:`first_search`), besides
    the zero plan and the exact-steering plans; ``None``: the schedule of :meth:`random_starts`."""
    seed: int = 0
    """Seed of the random plans of the first-step search."""
    first_explore: int = 40
    """Most Levenberg-Marquardt iterations that explore each start of the first-step search."""
    first_tol: float = 1e-4
    """Relative tolerance that stops the exploration of a start (near the bottom of its basin)."""
    first_refine: int = 4
    """Lowest explored plans of the first-step search that are solved to convergence (from the random
    starts, and as many from the structured ones: zero, continuation, steering)."""
    first_continuation: bool = False
    """First-step search with continuation in Nc (the best plan for ``Nc - 1``, padded, as a start)."""
    first_steering: bool = True
    """First-step search with the exact-steering starts of :func:`steering_starts` (when Nc >= n)."""

    def __post_init__(self) -> None:
        # lists and arrays are accepted and stored as tuples of floats (the settings are hashable)
        for name in ("q1", "u_max"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, tuple):
                object.__setattr__(self, name, tuple(float(v) for v in np.ravel(np.asarray(value, dtype=float))))
        if self.x_max is not None and not isinstance(self.x_max, (int, float, tuple)):
            xm = np.asarray(self.x_max, dtype=float)
            object.__setattr__(self, "x_max", float(xm) if xm.ndim == 0 else tuple(float(v) for v in xm.ravel()))
        for name in ("q1", "u_max", "x_max"):
            value = getattr(self, name)
            if value is not None and not np.all(np.isfinite(np.asarray(value, dtype=float))):
                raise ValueError(f"{name} must be finite, got {value}")
        if self.n < 2:
            raise ValueError(f"a (2,n) chained system needs n >= 2, got n = {self.n}")
        if not self.Te > 0:
            raise ValueError(f"the sampling period Te must be positive, got {self.Te}")
        if self.Nc < 1:
            raise ValueError(f"the control horizon Nc must be >= 1, got {self.Nc}")
        if self.Nc > self.Np:
            raise ValueError(f"the control horizon Nc = {self.Nc} exceeds the prediction horizon Np = {self.Np}")
        if not self.alpha >= 1:
            raise ValueError(f"alpha must be >= 1 (eq. (14)), got {self.alpha}")
        if self.q1 is not None and (len(self.q1) != self.n or min(self.q1) <= 0):
            raise ValueError(f"q1 must be {self.n} positive numbers, got {self.q1}")
        if self.u_max is not None and (len(self.u_max) != 2 or min(self.u_max) <= 0):
            raise ValueError(f"u_max must be two positive bounds (v_max, w_max), got {self.u_max}")
        if self.x_max is not None:
            xm = self.x_max_vector()
            if len(xm) != self.n or xm.min() <= 0:
                raise ValueError(f"x_max must be positive (one number or {self.n}), got {self.x_max}")
        if self.tail not in ("hold", "zero"):
            raise ValueError(f"tail must be 'hold' or 'zero', got {self.tail!r}")
        if self.substeps < 1:
            raise ValueError(f"substeps must be >= 1, got {self.substeps}")
        if (self.multistart is not None and self.multistart < 0) or self.first_explore < 0 or self.first_refine < 1:
            raise ValueError(f"the first-step search needs multistart >= 0, first_explore >= 0 and first_refine >= 1, "
                             f"got {self.multistart}, {self.first_explore}, {self.first_refine}")

    def random_starts(self) -> int:
        """Seeded random plans of the first-step search: ``multistart``, or by default
        :data:`MULTISTART` (24) when ``Nc < n + 3`` and :data:`MULTISTART_STEERED` (8) when the
        exact-steering starts of every length ``n..n+3`` are there (``Nc >= n + 3``).

        Examples
        --------
        >>> NMPCSettings(Nc=5).random_starts(), NMPCSettings(Nc=10).random_starts()
        (24, 8)
        >>> NMPCSettings(Nc=10, multistart=24).random_starts()
        24
        """
        if self.multistart is not None:
            return int(self.multistart)
        if self.first_steering and self.Nc >= self.n + 3:
            return MULTISTART_STEERED
        return MULTISTART

    def weights(self) -> np.ndarray:
        """``alpha^{j-1}``, ``j = 1..Np`` (eq. (14))."""
        return float(self.alpha) ** np.arange(self.Np)

    def q1_vector(self) -> np.ndarray:
        """Diagonal of ``Q(1)``."""
        return np.ones(self.n) if self.q1 is None else np.asarray(self.q1, dtype=float)

    def x_max_vector(self) -> np.ndarray | None:
        """State bounds as a vector of length n (or ``None``)."""
        if self.x_max is None:
            return None
        xm = np.asarray(self.x_max, dtype=float)
        return np.full(self.n, float(xm)) if xm.ndim == 0 else xm

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the decision vector ``(v_1, w_1, ..., v_Nc, w_Nc)``."""
        if self.u_max is None:
            ub = np.full(2 * self.Nc, np.inf)
        else:
            ub = np.tile(np.asarray(self.u_max, dtype=float), self.Nc)
        return -ub, ub


#: Initial states of Section V: simulations 1-3 and simulation 4.
PAPER_X0 = {1: (0.0, 0.0, 0.0, 0.0, 1.0), 2: (0.0, 0.0, 0.0, 0.0, 1.0), 3: (0.0, 0.0, 0.0, 0.0, 1.0),
            4: (0.2, -0.6, 0.25, -0.3, 0.5)}


def paper_settings(sim: int, **changes) -> NMPCSettings:
    """Settings of simulation ``sim`` (1..4) of Section V, with optional changes.

    1: no constraints; 2: ``|v|, |w| <= 2``; 3 and 4: also ``|x_i| <= 4``.  ``Te = 1``,
    ``Np = 10``, ``Nc = 5``, ``alpha = 5``, ``Q(1) = I``, n = 5.

    Parameters
    ----------
    sim : int
        The simulation, 1..4.
    **changes
        Fields of :class:`NMPCSettings` to change (e.g. ``Nc=3``).

    Returns
    -------
    NMPCSettings
        The settings of that simulation, with the changes applied.

    Examples
    --------
    >>> paper_settings(3).x_max, paper_settings(2).u_max
    (4.0, (2.0, 2.0))
    """
    if sim not in (1, 2, 3, 4):
        raise ValueError(f"the paper has simulations 1..4, got {sim}")
    base = dict(n=5, Te=1.0, Np=10, Nc=5, alpha=5.0)
    if sim >= 2:
        base["u_max"] = (2.0, 2.0)
    if sim >= 3:
        base["x_max"] = 4.0
    base.update(changes)
    return NMPCSettings(**base)


# --------------------------------------------------------------------------------------------
# The exact discrete model, vectorised, with forward sensitivities
# --------------------------------------------------------------------------------------------
class _Model:
    """Precomputed constants of the flow on R^n for one sampling period (and its sub-steps)."""

    _cache: dict = {}

    def __new__(cls, n: int):
        if n in cls._cache:
            return cls._cache[n]
        self = super().__new__(cls)
        self.n = n
        k = np.arange(n)
        self.k = k
        # A^m as a stack: (A^m)_{i, i-m} = 1 for i - m >= 1 (0-based), i.e. rows >= m+1.
        apow = np.zeros((n, n, n))
        for m in range(n):
            for i in range(n):
                if i - m >= 1 or (m == 0):
                    apow[m, i, i - m] = 1.0
        self.apow = apow
        self.inv_fact = np.array([1.0 / math.factorial(m) for m in range(n)])
        # exponents for b_k = v^{k-1} w t^k / k!  (k >= 2); entries 0, 1 handled apart
        self.e_v = np.maximum(k - 1, 0).astype(float)
        self.e_dv = np.maximum(k - 2, 0).astype(float)
        cls._cache[n] = self
        return self

    def flow_matrix(self, tau: float) -> np.ndarray:
        """``exp(A tau)``: lower triangular, ``(i, i-m)`` entry ``tau^m/m!`` for ``i-m >= 1``."""
        c = (tau ** np.arange(self.n)) * self.inv_fact
        return np.tensordot(c, self.apow, axes=1)

    def step(self, x: np.ndarray, v: float, w: float, t: float):
        """State after holding (v, w) for t, and its derivatives: (x+, Phi, dx+/dv, dx+/dw)."""
        n = self.n
        tau = v * t
        phi = self.flow_matrix(tau)
        px = phi @ x
        tk = (t ** self.k) * self.inv_fact  # t^k/k!
        vk = v ** self.e_v
        b = w * vk * tk
        b[0] = tau
        b[1] = w * t
        # db/dv = (k-1) v^{k-2} w t^k/k! for k >= 2
        dbv = (self.k - 1) * (v ** self.e_dv) * w * tk
        dbv[0] = t
        dbv[1] = 0.0
        dbw = vk * tk
        dbw[0] = 0.0
        dbw[1] = t
        # d(phi x)/dv = t A phi x ; (A y)_i = y_{i-1} for i >= 2
        dv = dbv
        if n > 2:
            dv[2:] += t * px[1:-1]
        return px + b, phi, dv, dbw


def flow_float(x: Sequence[float], v: float, w: float, Te: float = 1.0) -> np.ndarray:
    """State after holding ``(v, w)`` for ``Te`` from ``x`` (float version of :func:`liealg.group.flow`).

    Examples
    --------
    >>> flow_float([0, 0, 0, 0, 1], 1.0, 2.0).tolist()
    [1.0, 2.0, 1.0, 0.3333333333333333, 1.0833333333333333]
    """
    x = np.asarray(x, dtype=float)
    return _Model(len(x)).step(x, float(v), float(w), float(Te))[0]


def expand_moves(u: np.ndarray, Np: int, tail: str = "hold") -> np.ndarray:
    """The ``Np`` moves of the prediction from the ``Nc`` free ones (shape ``(Nc, 2)`` -> ``(Np, 2)``)."""
    u = np.asarray(u, dtype=float).reshape(-1, 2)
    if len(u) >= Np:
        return u[:Np]
    fill = u[-1] if tail == "hold" else np.zeros(2)
    return np.vstack([u, np.tile(fill, (Np - len(u), 1))])


def _move_index(j: int, Nc: int, tail: str) -> int | None:
    if j < Nc:
        return j
    return Nc - 1 if tail == "hold" else None


class _Layout:
    """Index arrays of one prediction shape (n, Np, Nc, tail, offsets), cached.

    A target is a time ``i Te + t`` inside interval ``i`` (offset ``0 < t <= Te``); the state there
    is ``x0 . g_0 ... g_{i-1} . g_i(t)`` with ``g_r = e^{Te Y_r}(0)``.  Since ``x . y = exp(A y_1) x + y``,

        x(i, t) = sum_{i' <= i} exp(A tau_{i'}) src_{i'} + b_i(t),   tau_{i'} = E_i + v_i t - E_{i'},

    with ``src_0 = x0``, ``src_{r+1} = b_r = g_r``, ``E`` the first coordinate at the samples.  The
    derivative with respect to the move of interval ``r < i`` is ``exp(A tau_{r+1}) d_r`` (``d_r`` the
    derivative of ``x_r . g_r`` alone), and with respect to the move of interval ``i`` it is
    ``d_i(t)``.  Everything is one contraction over the powers ``tau^m/m!``.
    """

    _cache: dict = {}

    def __new__(cls, n: int, Np: int, Nc: int, tail: str, offsets: tuple):
        key = (n, Np, Nc, tail, offsets)
        hit = cls._cache.get(key)
        if hit is not None:
            return hit
        self = super().__new__(cls)
        M = len(offsets)
        self.n, self.Np, self.Nc, self.M = n, Np, Nc, M
        self.t = np.asarray(offsets, dtype=float)
        idx = np.array([(_move_index(j, Nc, tail) if _move_index(j, Nc, tail) is not None else -1)
                        for j in range(Np)])
        self.idx = idx
        self.live = (idx >= 0).astype(float)
        self.idx0 = np.maximum(idx, 0)
        sel = np.zeros((Np + 1, Nc))          # source i' = r + 1 -> column of move r
        for r, col in enumerate(idx):
            if col >= 0:
                sel[r + 1, col] = 1.0
        self.sel = sel
        self.sel_own = sel[1:]                # interval i -> its column
        npow = max(n - 1, 1)
        self.mpow = np.arange(npow, dtype=float)[:, None, None]
        self.minv = np.array([1.0 / math.factorial(m) for m in range(npow)])[:, None, None]
        # gather index: D[k, m] = src[k - m] if k - m >= 1, or k = m = 0; else the zero row n
        gi = np.full((n, npow), n)
        for k in range(n):
            for m in range(npow):
                if (k == 0 and m == 0) or (k >= 1 and k - m >= 1):
                    gi[k, m] = k - m
        self.gather = gi
        q_interval = np.repeat(np.arange(Np), M)
        self.q_interval = q_interval
        self.q_t = np.tile(self.t, Np)
        self.mask = (np.arange(Np + 1)[None, :] <= q_interval[:, None]).astype(float)  # (Q, Np+1)
        self.kpow = np.arange(n, dtype=float)
        self.kinv = np.array([1.0 / math.factorial(k) for k in range(n)])
        self.kdiv = np.maximum(np.arange(n, dtype=float), 1.0)
        self.kdiv_inv = 1.0 / self.kdiv
        self.npow = npow
        self.inv_k = 1.0 / np.maximum(np.arange(max(n, npow) + 1, dtype=float), 1.0)
        self.gather_t = np.ascontiguousarray(gi.T)            # (m, n)
        self.mask3 = self.mask[:, :, None]                    # (Q, Np+1, 1)
        self.sel_q = self.sel_own[q_interval]                 # (Q, Nc)
        self.maskT3 = np.ascontiguousarray(self.mask.T)[:, :, None]   # (Np+1, Q, 1)
        self.selT = np.ascontiguousarray(sel.T)               # (Nc, Np+1)
        self.live3 = self.live[:, None, None]
        self.col_q = np.maximum(idx, 0)[q_interval]           # column of each target's own move
        self.arange_q = np.arange(len(q_interval))
        self.live_q3 = self.live[q_interval][:, None, None]
        cls._cache[key] = self
        return self


def _powers_last(z: np.ndarray, count: int, inv: np.ndarray) -> np.ndarray:
    """``z^m / m!`` for ``m = 0..count-1`` along a new last axis."""
    out = np.empty(z.shape + (count,))
    out[..., 0] = 1.0
    if count > 1:
        out[..., 1] = z
        for m in range(2, count):
            np.multiply(out[..., m - 1], z * inv[m], out=out[..., m])
    return out


def _evaluate(x0, u, s: NMPCSettings, offsets: tuple, jac: bool):
    """States at the targets (interval i, offset t), shape (Np*M, n), and the Jacobian (Np*M, n, 2Nc)."""
    n, T, Np = s.n, s.Te, s.Np
    u = np.asarray(u, dtype=float).reshape(-1, 2)
    nc = len(u)
    L = _Layout(n, Np, nc, s.tail, offsets)
    x0 = np.asarray(x0, dtype=float)
    V = u[L.idx0, 0] * L.live
    W = u[L.idx0, 1] * L.live
    VT = V * T
    E = np.empty(Np + 1)
    E[0] = 0.0
    np.cumsum(VT, out=E[1:])
    inv = L.inv_k
    kdi = L.kdiv_inv
    Q = len(L.q_interval)
    # full increments b_r = g_r: (vT, wT, v w T^2/2, ..., v^{k-1} w T^k / k!); src rows = sources
    C = _powers_last(VT, n, inv)                                        # (Np, n): (vT)^k/k!
    src = np.zeros((Np + 1, n + 1))
    src[0, :n] = x0
    src[1:, 0] = VT
    src[1:, 1:n] = (W * T)[:, None] * (C[:, :-1] * kdi[1:])
    # targets q = (interval i, offset t)
    qi = L.q_interval
    Vq = V[qi]
    Wq = W[qi]
    tq = L.q_t
    Vt = Vq * tq
    tauT = (E[qi] + Vt)[None, :] - E[:, None]                           # (Np+1, Q)
    P = _powers_last(tauT, L.npow, inv)                                 # (Np+1, Q, m)
    P *= L.maskT3
    Ct = _powers_last(Vt, n, inv)                                       # (Q, n)
    bt = np.empty((Q, n))
    bt[:, 0] = Vt
    bt[:, 1:] = (Wq * tq)[:, None] * (Ct[:, :-1] * kdi[1:])
    D = src[:, L.gather_t]                                              # (Np+1, m, n)
    X = np.matmul(P, D).sum(axis=0) + bt
    if not jac:
        return X, None
    if L.t[-1] == T:
        Xs = X.reshape(Np, L.M, n)[:, -1, :]
    else:
        Xs = _evaluate(x0, u, s, (T,), False)[0]
    # local derivatives over a full period (sources r+1 = move r)
    # d/dv: k=0: T; k>=2: T (x_{r+1,k-1} - b_{r,k-1}) + w T^2 C[k-2]/k ; d/dw: k=1: T; k>=2: T C[k-1]/k
    dsrc = np.zeros((Np + 1, n + 1, 2))
    dsrc[1:, 0, 0] = T
    dsrc[1:, 1, 1] = T
    if n > 2:
        kk = kdi[2:]
        dsrc[1:, 2:n, 0] = T * (Xs[:, 1:n - 1] - src[1:, 1:n - 1]) + (W * T * T)[:, None] * (C[:, :n - 2] * kk)
        dsrc[1:, 2:n, 1] = T * (C[:, 1:n - 1] * kk)
    dsrc[1:] *= L.live3
    Dd = dsrc[:, L.gather_t, :].reshape(Np + 1, L.npow, 2 * n)          # (Np+1, m, n*2)
    Y = np.matmul(P, Dd)                                                # (Np+1, Q, n*2)
    S = (L.selT @ Y.reshape(Np + 1, -1)).reshape(nc, Q, n, 2)           # sum over the intervals of a column
    # own move of the target's interval, at offset t: x_i . g_i(t)
    own = np.zeros((Q, n, 2))
    own[:, 0, 0] = tq
    own[:, 1, 1] = tq
    if n > 2:
        kk = kdi[2:]
        own[:, 2:, 0] = tq[:, None] * (X[:, 1:n - 1] - bt[:, 1:n - 1]) + (Wq * tq * tq)[:, None] * (Ct[:, :n - 2] * kk)
        own[:, 2:, 1] = tq[:, None] * (Ct[:, 1:n - 1] * kk)
    own *= L.live_q3
    S[L.col_q, L.arange_q] += own
    return X, S.transpose(1, 2, 0, 3).reshape(Q, n, 2 * nc)


class _SampleLayout:
    """Constants and work buffers of the sample-only prediction (targets ``x(k+1..k+Np|k)``), per shape.

    With ``a_r = v_r Te`` and ``E_s = a_0 + ... + a_{s-1}`` the first coordinate gained after ``s``
    moves, and the sources ``src_0 = x0``, ``src_{r+1} = b_r = g_r`` (the increment of move ``r``),
    the samples are ``x_j = sum_{s <= j} exp(A (E_j - E_s)) src_s`` (``j = 1..Np``): one matrix
    product ``X^T = D P`` of the shifted sources ``D[k, (m, s)] = src_s[k - m]`` with the powers
    ``P[(m, s), j] = (E_j - E_s)^m / m!`` (zero for ``s > j``).  The Jacobian is a second product
    ``S^T = Z P``, ``Z[(c, k), (m, s)] = d_{s-1}[k - m]`` when interval ``s - 1`` uses move ``c``
    (``d_r`` the derivative of ``x_r . g_r`` in its own move; the flow matrices of the later
    moves carry it to the samples).

    Every number the evaluation computes lives in one flat buffer ``vals``: first ``P``, then the
    ``a_r`` and ``w_r``, the start state, the increments ``b_{r,k} = w_r Te a_r^{k-1}/k!``, the
    local derivatives, a constant ``Te`` and a zero.  ``(E_j - E_s)/m`` for ``m >= 1`` and the
    ``a_r``, ``w_r`` are adjacent, so they are one product of a constant matrix with the decision
    vector.  The powers ``a_r^e/e!`` ride along in ``P`` as an extra pseudo-source row
    (``s = Np + 1``, never gathered), so the one recursion ``P[m] *= P[m-1]`` makes them too.
    ``D`` is one ``take`` with a constant index map; ``Z`` is a constant sparsity pattern (about
    7% nonzero) filled by one indexed assignment.  One evaluation is about fifteen array
    operations; the result is the buffer ``B`` whose first ``n`` rows are ``X^T`` (n, Np) and whose
    other rows are ``S^T`` (2Nc, n, Np).
    """

    _cache: dict = {}

    def __new__(cls, n: int, Np: int, Nc: int, tail: str, Te: float):
        key = (n, Np, Nc, tail, Te)
        hit = cls._cache.get(key)
        if hit is not None:
            return hit
        self = super().__new__(cls)
        self.n, self.Np, self.Nc, self.T = n, Np, Nc, float(Te)
        T = self.T
        idx = [(-1 if _move_index(j, Nc, tail) is None else _move_index(j, Nc, tail)) for j in range(Np)]
        npow = max(n - 1, 1)                  # powers m = 0..n-2 of exp(A tau)
        NS = Np + 2                           # sources s = 0..Np, and the pseudo-source of a^e/e!
        self.npow = npow
        # (a_r, w_r) of interval r, as one matrix on z
        msel = np.zeros((2 * Np, 2 * Nc))
        for r, col in enumerate(idx):
            if col >= 0:
                msel[r, 2 * col] = T
                msel[Np + r, 2 * col + 1] = 1.0
        # (E_j - E_s)/m (s < j) and a_r/m, m = 1..npow-1, as a matrix on z
        mt = np.zeros((npow - 1, NS, Np, Np))
        for j in range(1, Np + 1):
            for s_ in range(j):
                mt[:, s_, j - 1, s_:j] = 1.0
        for r in range(Np):
            mt[:, Np + 1, r, r] = 1.0
        mt *= (1.0 / np.arange(1, npow))[:, None, None, None]
        self.mlin = np.vstack([mt.reshape(-1, Np) @ msel[:Np], msel])
        # the flat buffer
        o_P1 = NS * Np                        # P[1:] starts here
        o_a = npow * NS * Np
        o_w = o_a + Np
        o_x0 = o_w + Np
        o_b = o_x0 + n                        # b_{r,k}, k = 1..n-1
        o_dv = o_b + (n - 1) * Np             # d/dv of x_{r+1,k} from move r, k = 2..n-1
        o_dw = o_dv + max(n - 2, 0) * Np      # d/dw, k = 1..n-1
        o_T = o_dw + (n - 1) * Np
        o_0 = o_T + 1
        v = self.vals = np.zeros(o_0 + 1)
        v[o_T] = T
        self.P = v[:o_a].reshape(npow, NS, Np)
        self.P[0, :Np + 1] = (np.arange(Np + 1)[:, None] <= np.arange(1, Np + 1)[None, :])
        self.P[0, Np + 1] = 1.0
        self.Pflat = v[:o_a].reshape(npow * NS, Np)
        self.lin = v[o_P1:o_x0]               # P[1:], a, w: written by one product
        self.pw = self.P[:, Np + 1, :]        # a^e/e!, e = 0..n-2 (a view)
        self.x0v = v[o_x0:o_b]
        self.w = v[o_w:o_x0]
        self.bk = v[o_b:o_dv].reshape(n - 1, Np)
        self.dv = v[o_dv:o_dw].reshape(max(n - 2, 0), Np)
        self.dw = v[o_dw:o_T].reshape(n - 1, Np)
        self.x0_of = None                     # the start state now in x0v (by identity)

        def src(k, s_):
            if s_ == 0:
                return o_x0 + k
            if s_ > Np:
                return o_0
            return o_a + s_ - 1 if k == 0 else o_b + (k - 1) * Np + s_ - 1

        def dd(d, k, s_):
            if d == 0:
                return o_T if k == 0 else (o_0 if k == 1 else o_dv + (k - 2) * Np + s_ - 1)
            return o_0 if k == 0 else o_dw + (k - 1) * Np + s_ - 1

        def ok(k, m):
            return (k == 0 and m == 0) or (k >= 1 and k - m >= 1)

        gather = np.full((n, npow, NS), o_0, dtype=np.intp)
        zmap = np.full((2 * Nc, n, npow, NS), o_0, dtype=np.intp)
        for k in range(n):
            for m in range(npow):
                if not ok(k, m):
                    continue
                for s_ in range(NS):
                    gather[k, m, s_] = src(k - m, s_)
                    if 1 <= s_ <= Np and idx[s_ - 1] >= 0:
                        for d in range(2):
                            zmap[2 * idx[s_ - 1] + d, k, m, s_] = dd(d, k - m, s_)
        self.gather = gather.reshape(n, npow * NS)
        zflat = zmap.ravel()
        self.zpos = np.flatnonzero(zflat != o_0)
        self.zsrc = zflat[self.zpos]
        self.Dbuf = np.empty(self.gather.shape)
        self.Zbuf = np.zeros((2 * Nc * n, npow * NS))
        self.Zflat = self.Zbuf.reshape(-1)
        self.B = np.empty(((1 + 2 * Nc) * n, Np))
        self.XT = self.B[:n]
        self.STflat = self.B[n:]
        # column constants: Te/k (k = 1..n-1) for d/dw, 1/k (k = 2..n-1) for d/dv
        self.tk = (T / np.arange(1, n, dtype=float))[:, None]
        self.ik = (1.0 / np.arange(2, max(n, 2), dtype=float))[:, None]
        cls._cache[key] = self
        return self


def _fill(L: _SampleLayout, x0: np.ndarray, z: np.ndarray, jac: bool = True) -> np.ndarray:
    """Evaluate the plan ``z`` into ``L.B``: rows ``0..n-1`` the samples ``X^T``, then ``S^T`` (if ``jac``).

    Returns the buffer itself (overwritten by the next evaluation of this shape).
    """
    n = L.n
    if L.x0_of is not x0:
        L.x0v[:] = x0
        L.x0_of = x0
    np.dot(L.mlin, z, out=L.lin)                         # (E_j - E_s)/m, a_r/m (m >= 1); a_r = v_r Te, w_r
    P = L.P
    for m in range(2, L.npow):
        P[m] *= P[m - 1]                                 # (E_j - E_s)^m/m!, a_r^m/m!
    np.multiply(L.pw, L.tk, out=L.dw)                    # d b_{r,k}/dw = Te a^{k-1}/k!
    np.multiply(L.dw, L.w, out=L.bk)                     # b_{r,k} = w Te a^{k-1}/k!
    L.vals.take(L.gather, out=L.Dbuf)
    np.matmul(L.Dbuf, L.Pflat, out=L.XT)
    if jac:
        if n > 2:
            # d/dv x_{r+1,k} = Te (x_{r+1,k-1} - b_{r,k-1}) + d b_{r,k}/dv = Te (x_{r+1,k-1} - b_{r,k-1}/k)
            dv = L.dv
            np.multiply(L.bk[:n - 2], L.ik, out=dv)
            np.subtract(L.XT[1:n - 1], dv, out=dv)
            if L.T != 1.0:
                dv *= L.T
        L.Zflat[L.zpos] = L.vals[L.zsrc]
        np.matmul(L.Zbuf, L.Pflat, out=L.STflat)
    return L.B


def _samples_t(x0: np.ndarray, z: np.ndarray, L: _SampleLayout, jac: bool = True):
    """Transposed samples ``X^T`` (n, Np) and Jacobian ``S^T`` (2Nc, n, Np) of the plan ``z`` (fresh arrays)."""
    B = _fill(L, x0, z, jac)
    XT = B[:L.n].copy()
    if not jac:
        return XT, None
    return XT, B[L.n:].reshape(2 * L.Nc, L.n, L.Np).copy()


def _samples(x0: np.ndarray, z: np.ndarray, s: NMPCSettings, jac: bool = True, L=None):
    """Samples ``X`` (Np, n) of the plan ``z`` and, if ``jac``, the Jacobian (Np, n, 2Nc): two matrix products.

    Same values as :func:`predict_with_jacobian` with ``substeps = 1`` (tested against it and
    against the exact group law), with about 20 array operations and no loop over the horizon;
    this is what the solver evaluates (in the transposed layout of :func:`_samples_t`).
    """
    if L is None:
        L = _SampleLayout(s.n, s.Np, len(z) // 2, s.tail, s.Te)
    XT, ST = _samples_t(np.array(x0, dtype=float), np.asarray(z, dtype=float).ravel(), L, jac)
    return XT.T, (None if ST is None else ST.transpose(2, 1, 0))


def predict(x0: Sequence[float], u, s: NMPCSettings) -> np.ndarray:
    """Predicted states ``x(k+1..k+Np | k)`` (shape ``(Np, n)``) of the plan ``u`` (``Nc`` moves).

    Examples
    --------
    >>> predict([0, 0, 0, 0, 1], [[1.0, 2.0]], NMPCSettings(Np=1, Nc=1)).tolist()
    [[1.0, 2.0, 1.0, 0.3333333333333333, 1.0833333333333333]]
    """
    return _evaluate(x0, u, s, (float(s.Te),), False)[0]


def predict_with_jacobian(x0: Sequence[float], u, s: NMPCSettings, substeps: int = 1):
    """Predicted states and their analytic Jacobian with respect to the decision vector.

    Returns ``X`` of shape ``(Np*substeps, n)`` (states at ``t = (j + m/substeps) Te``,
    ``j = 0..Np-1``, ``m = 1..substeps``, in time order) and ``S`` of shape
    ``(Np*substeps, n, 2 Nc)``; the decision vector is ``(v_1, w_1, ..., v_Nc, w_Nc)``.  With
    ``substeps = 1`` these are the samples ``x(k+1..k+Np | k)`` of (11).
    """
    offsets = tuple(float(s.Te) * m / substeps for m in range(1, substeps + 1))
    return _evaluate(x0, u, s, offsets, True)


def cost(x0, u, y_d, s: NMPCSettings) -> float:
    """The cost (1), (13), (14): ``sum_j alpha^{j-1} (y_d - x_j)^T Q(1) (y_d - x_j)``.

    Examples
    --------
    The zero plan from ``e_5`` towards the origin costs ``sum_{j<10} 5^j``:

    >>> cost([0, 0, 0, 0, 1], [[0, 0]] * 5, [0] * 5, NMPCSettings()) == sum(5**j for j in range(10))
    True
    """
    X = predict(x0, u, s)
    e = X - np.asarray(y_d, dtype=float)
    return float(np.sum(s.weights()[:, None] * s.q1_vector()[None, :] * e * e))


# --------------------------------------------------------------------------------------------
# Why zero plans stall: the gradient of J at u = 0
# --------------------------------------------------------------------------------------------
def zero_plan_gradient(x: Sequence[float], y_d: Sequence[float], s: NMPCSettings) -> np.ndarray:
    """Gradient of ``J`` at the zero plan (analytic Jacobian; exact up to rounding)."""
    u0 = np.zeros((s.Nc, 2))
    X, S = predict_with_jacobian(x, u0, s)
    r = (X - np.asarray(y_d, dtype=float)) * (s.weights()[:, None] * s.q1_vector()[None, :])
    return 2.0 * np.einsum("jk,jkl->l", r, S)


def stationary_zero_plan(x: Sequence[float], y_d: Sequence[float] | None = None) -> bool:
    """Is the zero plan a stationary point of ``J`` (``Q(1) = I``)?

    At ``u = 0`` every predicted state is ``x``, ``dx_j/dv_i = X1(x)`` and ``dx_j/dw_i = e_2``, so
    the gradient vanishes iff ``X1(x).(x - y_d) = 0`` and ``x_2 = y_{d,2}``.  For the target
    ``y_d = 0``: ``x_2 = 0`` and ``x_1 + x_2 x_3 + ... + x_{n-1} x_n = 0`` -- every error along
    ``e_3, ..., e_n`` alone, for instance, whatever ``alpha``, ``Np`` and ``Nc``.

    Examples
    --------
    >>> stationary_zero_plan([0, 0, 0, 0, 1]), stationary_zero_plan([0, 0, 0, 1, 1])
    (True, False)
    """
    x = np.asarray(x, dtype=float)
    e = x - (np.zeros_like(x) if y_d is None else np.asarray(y_d, dtype=float))
    x1 = np.concatenate([[1.0, 0.0], x[1:-1]])
    return bool(abs(x1 @ e) < 1e-14 and abs(e[1]) < 1e-14)


# --------------------------------------------------------------------------------------------
# The solver
# --------------------------------------------------------------------------------------------
@dataclass
class SolveReport:
    """What one NMPC optimisation returned."""

    u: np.ndarray
    """The plan: ``Nc`` moves, shape ``(Nc, 2)``."""
    cost: float
    """Its cost ``J`` (1) with the weights (14) (not normalised)."""
    status: str
    """``"converged"``, ``"max_iter"``, ``"infeasible"`` or the SLSQP message."""
    success: bool
    """False when the solver did not meet its tolerance or a constraint is violated."""
    iterations: int
    """Iterations (summed over the stages and the starts)."""
    nfev: int
    """Evaluations of the prediction (with or without Jacobian)."""
    njev: int
    """Evaluations of the analytic Jacobian."""
    seconds: float
    """Wall time of the solve."""
    method: str
    """``"lm"`` or ``"lm+slsqp"`` (and ``"multistart(K)"`` at a first step)."""
    flops: int = 0
    """Model of the floating-point work (Jacobians, normal equations, solves): machine-independent."""
    violation: float = 0.0
    """Largest state-bound violation of the plan at the constraint points."""


def _residual_scale(s: NMPCSettings) -> np.ndarray:
    """sqrt of the weights, normalised so that the last weight is 1 (shape (Np, n))."""
    w = s.weights() / s.weights()[-1]
    return np.sqrt(w[:, None] * s.q1_vector()[None, :])


_SCALES: dict = {}


class _Problem:
    """The least-squares problem of one NMPC step, counting its evaluations."""

    def __init__(self, x0, y_d, s: NMPCSettings):
        self.x0 = np.array(x0, dtype=float)     # own copy: the layout caches the start state by identity
        self.y_d = np.asarray(y_d, dtype=float)
        self.s = s
        last = _SCALES.get(id(s))
        hit = last[1] if last is not None and last[0] is s else _SCALES.get(s)   # hashing s costs microseconds
        if hit is None:
            sc = _residual_scale(s)
            npow = max(s.n - 1, 1)
            nv = 2 * s.Nc
            # flops of one evaluation: the two products D P and Z P, and the scaling
            ev = 2 * s.Np * npow * (s.Np + 1) * s.n * (1 + nv) + 2 * s.Np * s.n * nv
            ev += 2 * s.Np * s.n * (nv + 1) ** 2 + s.Np * s.n * (nv + 1)      # the Gram product and scaling
            hit = _SCALES[s] = (sc, float(s.weights()[-1]), _SampleLayout(s.n, s.Np, s.Nc, s.tail, s.Te),
                                np.ascontiguousarray(sc.T), ev, s.bounds(),
                                s.u_max is not None, np.eye(2 * s.Nc))
        _SCALES[id(s)] = (s, hit)
        (self.scale, self.unscale, self._layout, self._scaleT, self._eval_flops, self.bounds, self.boxed,
         self.eye) = hit
        self.nfev = 0
        self.njev = 0
        self.flops = 0
        self.nvar = 2 * s.Nc
        self._last = None
        self._ydT = self.y_d[:, None]
        self._ydsc = self._ydT * self._scaleT if self.y_d.any() else None

    def gram(self, z):
        """``G = [r J]^T [r J]`` at ``z`` (shape (2Nc+1, 2Nc+1)): all the Gauss-Newton method reads.

        ``G[0, 0] = r^T r``, ``G[0, 1:] = J^T r`` and ``G[1:, 1:] = J^T J`` for the scaled
        residuals and Jacobian of :meth:`residual_jac`: one evaluation (:func:`_fill`), one scaling
        and one product, so an iteration never forms ``J`` as an array of its own.
        """
        self.nfev += 1
        self.njev += 1
        L = self._layout
        B = _fill(L, self.x0, z)
        B3 = B.reshape(1 + self.nvar, L.n, L.Np)
        np.multiply(B3, self._scaleT, out=B3)
        if self._ydsc is not None:
            B[:L.n] -= self._ydsc
        B2 = B.reshape(1 + self.nvar, -1)
        self.flops += self._eval_flops
        return B2 @ B2.T

    def residual_jac(self, z):
        """Scaled residuals ``r`` (n*Np, ordered (k, j)) and their Jacobian ``J`` (n*Np, 2Nc).

        ``r^T r = J_cost / alpha^{Np-1}``; ``J`` is returned as the transpose of a C-ordered
        (2Nc, n*Np) array (``J.T @ r`` and ``J.T @ J`` are the products the solver needs).
        """
        self.nfev += 1
        self.njev += 1
        XT, ST = _samples_t(self.x0, z, self._layout)
        XT -= self._ydT
        XT *= self._scaleT
        ST *= self._scaleT
        self.flops += self._eval_flops
        return XT.ravel(), ST.reshape(self.nvar, -1).T

    def cost_of(self, z) -> float:
        last = self._last
        if last is not None and (last[0] is z or np.array_equal(last[0], z)):
            return last[1] * self.unscale
        XT, _ = _samples_t(self.x0, np.asarray(z, dtype=float), self._layout, False)
        return float(np.sum(((XT - self._ydT) * self._scaleT) ** 2)) * self.unscale

    def state_constraints(self, z):
        """Values ``x_max - |x|`` as two-sided rows (>= 0 feasible) at the constraint points, and Jacobian."""
        s = self.s
        self.nfev += 1
        self.njev += 1
        X, S = predict_with_jacobian(self.x0, z, s, substeps=s.substeps)
        xm = s.x_max_vector()
        c = np.concatenate([(xm - X).ravel(), (xm + X).ravel()])
        Sf = S.reshape(-1, self.nvar)
        dc = np.vstack([-Sf, Sf])
        self.flops += s.Np * s.substeps * (2 * s.n * s.n * self.nvar + 4 * s.n * s.n)
        return c, dc

    def violation(self, z) -> float:
        """Largest violation of the state bounds at the constraint points (0 without state bounds)."""
        s = self.s
        if s.x_max is None:
            return 0.0
        self.nfev += 1
        offsets = tuple(float(s.Te) * m / s.substeps for m in range(1, s.substeps + 1))
        X, _ = _evaluate(self.x0, z, s, offsets, False)
        return float(max(0.0, np.max(np.abs(X) - s.x_max_vector())))


_DPOSV = None


def _dposv():
    """LAPACK ``dposv`` (imported on first use: importing scipy.linalg takes a tenth of a second)."""
    global _DPOSV
    if _DPOSV is None:
        from scipy.linalg.lapack import dposv as _DPOSV
    return _DPOSV


def _box_qp(A: np.ndarray, g: np.ndarray, lo: np.ndarray, hi: np.ndarray, at_lo: np.ndarray, at_hi: np.ndarray,
            dposv) -> tuple[np.ndarray, int]:
    """``min g.p + p.A.p/2`` on the box ``lo <= p <= hi`` (A positive definite, ``lo <= 0 <= hi``).

    Primal active-set method (Nocedal & Wright, Algorithm 16.3, for bounds): from ``p = 0`` with
    the working set ``at_lo``/``at_hi`` (variables held at a bound), solve for the minimiser on the
    face, step towards it until a bound blocks (then hold that variable), and when the face's
    minimiser is reached release the held variable whose multiplier has the wrong sign, until the
    KKT conditions hold.  A strictly convex QP: finite, usually one round.  Returns ``(p, info)``,
    ``info != 0`` when a Cholesky factorisation failed.
    """
    nv = len(g)
    p = np.zeros(nv)
    held_lo, held_hi = at_lo.copy(), at_hi.copy()
    held = held_lo | held_hi
    for _ in range(4 * nv + 4):
        some_held = bool(held.any())
        if some_held:
            fi = np.flatnonzero(~held)
            hj = np.flatnonzero(held)
            if fi.size:
                _, pf, info = dposv(A[fi[:, None], fi], -(g[fi] + A[fi[:, None], hj] @ p[hj]))
                if info != 0:
                    return p, info
            else:
                pf = np.zeros(0)
            cur, lo_f, hi_f = p[fi], lo[fi], hi[fi]
        else:
            _, pf, info = dposv(A, -g)
            if info != 0:
                return p, info
            cur, lo_f, hi_f = p, lo, hi
        if pf.size and float(np.maximum(lo_f - pf, pf - hi_f).max()) > 0.0:
            # a bound blocks the way to the face's minimiser: go as far as it, hold it
            d = pf - cur
            t = np.full(d.size, np.inf)
            up, down = d > 0, d < 0
            t[up] = (hi_f[up] - cur[up]) / d[up]
            t[down] = (lo_f[down] - cur[down]) / d[down]
            j = int(np.argmin(t))
            alpha = min(max(float(t[j]), 0.0), 1.0)
            new = cur + alpha * d
            k = int(fi[j]) if some_held else j
            if some_held:
                p[fi] = new
            else:
                p = new
            if d[j] > 0:
                p[k], held_hi[k] = hi[k], True
            else:
                p[k], held_lo[k] = lo[k], True
            held[k] = True
            continue
        if some_held:
            p[fi] = pf
        else:
            return pf, 0
        # multipliers of the held bounds: q >= 0 at a lower bound, q <= 0 at an upper one
        q = A[hj] @ p + g[hj]
        wrong = np.where(held_lo[hj], -q, q)
        j = int(np.argmax(wrong))
        if wrong[j] <= 1e-14 * (abs(float(q[j])) + float(np.abs(g).max()) + 1e-300):
            return p, 0
        k = int(hj[j])
        held_lo[k] = held_hi[k] = held[k] = False
    return p, 0


def _lm(prob: _Problem, z0: np.ndarray, lb: np.ndarray, ub: np.ndarray, max_iter: int, tol: float):
    """Levenberg-Marquardt on the box ``lb <= z <= ub`` (Nielsen's damping update).

    Each iteration minimises the damped Gauss-Newton model
    ``||r + J dz||^2 + mu dz^T diag(J^T J) dz`` -- without bounds by one Cholesky factorisation of
    the 2Nc x 2Nc normal equations (LAPACK ``dposv``; a matrix that is not positive definite raises
    ``mu``), with bounds exactly on the box ``lb - z <= dz <= ub - z`` by a small active-set
    method (:func:`_box_qp`, warm-started with the variables at a bound whose gradient pushes
    outwards).  ``J^T J``, ``J^T r`` and ``r^T r`` come together from one Gram product per
    evaluated point (:meth:`_Problem.gram`).  Stops ("converged") on a projected-gradient cosine
    <= 1e-8, on a relative cost decrease <= ``tol`` of an accepted step, on a relative step
    <= ``tol``, or -- without evaluating the step -- when the model predicts a relative decrease
    <= ``tol`` for an (almost) undamped step (``mu <= 1e-6`` relative to ``diag(J^T J)``: the
    model's own measure of stationarity); else ``max_iter`` (then ``status = "max_iter"``).
    Returns ``(z, f, status, iterations)`` with ``f = r^T r`` at ``z``.
    """
    dposv = _dposv()
    if lb is prob.bounds[0] and ub is prob.bounds[1]:
        boxed = prob.boxed
    else:
        boxed = bool(np.isfinite(lb).any() or np.isfinite(ub).any())
    z = np.clip(z0, lb, ub) if boxed else np.array(z0, dtype=float)
    G = prob.gram(z)
    mu = None
    nu = 2.0
    status = "max_iter"
    it = 0
    fl_iter = len(z) ** 3 // 3 + 3 * len(z) ** 2
    fresh = True                      # a new point: its gradient, held set and scaling are (re)computed
    was_lo = was_hi = np.zeros(len(z), dtype=bool)
    for it in range(1, max_iter + 1):
        if fresh:
            f = float(G[0, 0])
            g = G[0, 1:]
            H = G[1:, 1:]
            if boxed:
                at_lo = (z <= lb) & (g > 0)
                at_hi = (z >= ub) & (g < 0)
                pg = g * ~(at_lo | at_hi)
                # the QP's working set also starts with the variables the last QP held, when they
                # are at their bound (valid: they are active at dz = 0; the active-set method
                # releases those with the wrong multiplier).  Same minimiser, fewer rounds.
                start_lo = at_lo | ((z <= lb) & was_lo)
                start_hi = at_hi | ((z >= ub) & was_hi)
            else:
                pg = g
            d = H.diagonal()
            dmax = max(float(d.max()), 1e-12)
            dfl = np.maximum(d, 1e-12 * dmax)
            # cosine of the projected gradient with each column of J: |pg_i| / (||J_i|| ||r||) <= 1e-8
            if float((pg * (pg / dfl)).max()) <= 1e-16 * f or f <= 1e-30:
                status = "converged"
                break
            if mu is None:
                mu = 1e-9 * dmax
            Dm = prob.eye * dfl
            znorm = math.sqrt(float(z @ z))
            fresh = False
        prob.flops += fl_iter
        A = mu * Dm
        A += H
        if boxed:
            lo_z, hi_z = lb - z, ub - z
            dz, info = _box_qp(A, g, lo_z, hi_z, start_lo, start_hi, dposv)
            was_lo, was_hi = dz <= lo_z, dz >= hi_z
            z_try = np.minimum(np.maximum(z + dz, lb), ub)            # rounding only: dz is in the box
            z_try[was_lo] = lb[was_lo]                                # held variables exactly at their bound
            z_try[was_hi] = ub[was_hi]
            dz = z_try - z
            ss = float(dz @ dz)
            pred = -(2.0 * float(g @ dz) + float(dz @ (H @ dz)))     # f - ||r + J dz||^2
        else:
            _, step, info = dposv(A, g, overwrite_a=1)             # dz = -step
            ss = float(step @ step)
            z_try = z - step
            # A step = g: f - ||r - J step||^2 = g.step + mu sum(dfl step^2)
            pred = float(g @ step) + mu * float((step * step) @ dfl)
        if info != 0 or not math.isfinite(ss):
            mu *= nu
            nu *= 2.0
            continue
        if math.sqrt(ss) <= tol * (znorm + tol):
            status = "converged"
            break
        if 0.0 <= pred <= tol * f and mu <= 1e-6 * dmax:
            status = "converged"
            break
        G_t = prob.gram(z_try)
        f_t = float(G_t[0, 0])
        rho = (f - f_t) / pred if pred > 0 else -1.0
        if rho > 0:
            small = (f - f_t) <= tol * f and mu <= 1e-6 * dmax     # not a heavily damped step
            z, G, fresh = z_try, G_t, True
            mu *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            if small:
                status = "converged"
                break
        else:
            mu *= nu
            nu *= 2.0
    f = float(G[0, 0])
    prob._last = (z, f)
    return z, f, status, it


def _slsqp(prob: _Problem, z0: np.ndarray, lb: np.ndarray, ub: np.ndarray, max_iter: int, tol: float):
    """SLSQP with the analytic gradient of the cost and of the state constraints.

    Only the constraint rows that are near active at the start (``|x| >= 3 x_max / 4``) are passed
    to SLSQP; if the result violates another row, that row is added and SLSQP restarts from the
    result (at most 4 rounds).  The returned plan is checked on every row by the caller.
    """
    from scipy.optimize import minimize

    cache = {}

    def fg(z):
        key = z.tobytes()
        if key not in cache:
            r, J = prob.residual_jac(z)
            cache.clear()
            cache[key] = (r @ r, 2.0 * (J.T @ r))
        return cache[key]

    ccache = {}

    def cons(z):
        key = z.tobytes()
        if key not in ccache:
            ccache.clear()
            ccache[key] = prob.state_constraints(z)
        return ccache[key]

    bounds = [(None if not np.isfinite(a) else a, None if not np.isfinite(b) else b) for a, b in zip(lb, ub)]
    z = np.clip(z0, lb, ub)
    c0, _ = cons(z)
    xm2 = np.concatenate([np.tile(prob.s.x_max_vector(), len(c0) // (2 * prob.s.n))] * 2)
    rows = np.flatnonzero(c0 <= 0.25 * xm2)       # |x| >= 0.75 x_max on that side
    nit = 0
    res = None
    for _ in range(4):
        sel = rows.copy()
        res = minimize(lambda q: fg(q)[0], z, jac=lambda q: fg(q)[1], method="SLSQP", bounds=bounds,
                       constraints=[{"type": "ineq", "fun": lambda q: cons(q)[0][sel],
                                     "jac": lambda q: cons(q)[1][sel]}],
                       options={"maxiter": max_iter, "ftol": max(tol, 1e-14)})
        nit += int(res.nit)
        z = np.clip(res.x, lb, ub)
        c, _ = cons(z)
        bad = np.setdiff1d(np.flatnonzero(c < -1e-9), rows)
        if bad.size == 0:
            break
        rows = np.union1d(rows, np.flatnonzero(c <= 0.25 * xm2))
    return z, res, nit


def _violation(prob: _Problem, z) -> float:
    return prob.violation(z)


def solve(x0: Sequence[float], y_d: Sequence[float], s: NMPCSettings, guess=None, starts=None) -> SolveReport:
    """One NMPC optimisation (2): the plan of ``Nc`` moves minimising (1) from the model state ``x0``.

    Parameters
    ----------
    x0 : sequence of n floats
        Model state ``y_m(k)`` the prediction starts from.
    y_d : sequence of n floats
        Desired output ``y_d = y_ref - eps`` (constant over the prediction, Section IV-1).
    s : NMPCSettings
    guess : array (Nc, 2), optional
        Initial plan (e.g. the shifted last plan); default zero.
    starts : list of arrays (Nc, 2), optional
        Further initial plans (multistart); the lowest final cost wins (feasible first).

    Examples
    --------
    From ``x = (1, 0, 0, 0, 0)`` with one predicted step, a move back along ``x_1`` is the plan:

    >>> rep = solve([1, 0, 0, 0, 0], [0] * 5, NMPCSettings(Np=1, Nc=1))
    >>> rep.status, round(float(rep.u[0, 0]), 6), rep.cost < 1e-12
    ('converged', -1.0, True)
    """
    _dposv()                          # a one-time import is not solve time
    t0 = time.perf_counter()
    prob = _Problem(x0, y_d, s)
    lb, ub = prob.bounds
    candidates = [np.zeros(2 * s.Nc) if guess is None else np.asarray(guess, dtype=float).ravel()]
    for extra in starts or []:
        candidates.append(np.asarray(extra, dtype=float).ravel())
    best = None
    iters = 0
    method = "lm"
    explore = s.max_iter if len(candidates) == 1 else min(s.max_iter, 15)
    if s.x_max is not None:
        explore = min(explore, 60)  # a long LM run is wasted when its plan violates the state bounds
    for z0 in candidates:
        z, f, status, it = _lm(prob, z0, lb, ub, explore, s.tol)
        iters += it
        viol = _violation(prob, z)
        stage = "lm"
        if viol > 1e-9 and len(candidates) == 1:
            stage = "lm+slsqp"
            z2, res, it2 = _slsqp(prob, z, lb, ub, s.max_iter, s.tol)
            iters += it2
            v2 = _violation(prob, z2)
            status = "converged" if res.success else f"slsqp: {res.message}"
            z, viol = z2, v2
            if v2 > 1e-6:
                status = "infeasible" if res.success else status
        c = prob.cost_of(z)
        key = (viol > 1e-6, c)
        if best is None or key < best[0]:
            best = (key, z, status, viol, stage)
    (_, c), z, status, viol, stage = best
    if len(candidates) > 1:
        # multistart: each start explores (15 LM iterations, bounds on u only); the lowest
        # cost is then refined (LM, then SLSQP if it violates the state bounds)
        z, c, status, viol, refined, it = _refine(prob, z, s)
        iters += it
        stage = refined if refined != "lm" else stage
    method = stage if len(candidates) == 1 else f"{stage}, multistart({len(candidates)})"
    return SolveReport(u=z.reshape(s.Nc, 2), cost=c, status=status,
                       success=(status == "converged" and viol <= 1e-6), iterations=iters,
                       nfev=prob.nfev, njev=prob.njev, seconds=time.perf_counter() - t0,
                       method=method, flops=prob.flops, violation=viol)


# --------------------------------------------------------------------------------------------
# The first step: a search over many starts
# --------------------------------------------------------------------------------------------
@dataclass
class FirstSearch:
    """What the first-step search of a closed loop tried and found (:func:`first_search`)."""

    starts: int
    """Initial plans tried: the zero plan, the exact-steering plans, the seeded random plans (and the
    continuation plans and those of the inner searches, with continuation)."""
    distinct_minima: int
    """Distinct local minima among the refined plans (costs differing by more than 1e-7, relative)."""
    best_cost: float
    """Cost of the plan returned (the lowest feasible one)."""
    seconds: float
    """Wall time of the whole search."""
    minima: list = field(default_factory=list)
    """Costs of the distinct refined minima, lowest first."""


def _search_scales(s: NMPCSettings, e: np.ndarray) -> np.ndarray:
    """Move scales of the random starts: ``(v, w)`` bounds, or multiples of the homogeneous norm of the error."""
    if s.u_max is not None:
        return np.asarray(s.u_max, dtype=float)
    a = max(homogeneous_norm(e), 1e-3) / s.Te
    return np.array([2.0 * a, 2.0 * a])


def search_starts(x0: Sequence[float], y_d: Sequence[float], s: NMPCSettings, count: int, seed: int) -> list:
    """``count`` seeded random initial plans (shape ``(Nc, 2)``) for the first-step search.

    A move along the chained system needs a size ``~ |e_k|^{1/(k-1)}`` to correct an error ``e_k``
    (homogeneity, :func:`homogeneous_norm`); the scale is the bound on ``(v, w)`` if any, else twice
    the homogeneous norm of the error ``x0 - y_d``.  The plans cycle through four kinds, so that
    small and large excursions are both tried: uniform in the box of half-width 1, 1/2 and 1/4
    times the scale, and every move at 0.9 times the scale with random signs (near a corner of
    the box, as a plan with bounds active is).

    Examples
    --------
    >>> p = search_starts([0, 0, 0, 0, 1], [0] * 5, paper_settings(2), 6, seed=0)
    >>> len(p), p[0].shape, bool(max(np.abs(q).max() for q in p) <= 2)
    (6, (5, 2), True)
    """
    rng = np.random.default_rng(seed)
    e = np.asarray(x0, dtype=float) - np.asarray(y_d, dtype=float)
    lim = _search_scales(s, e)
    out = []
    for i in range(count):
        kind = i % 4
        if kind == 3:       # near a corner: every move near a bound (bang-bang), random signs
            out.append(rng.choice((-0.9, 0.9), size=(s.Nc, 2)) * lim)
        else:
            out.append(rng.uniform(-1, 1, size=(s.Nc, 2)) * lim * (1.0, 0.5, 0.25)[kind])
    return out


def _explore(prob: _Problem, z0: np.ndarray, s: NMPCSettings, iterations: int):
    """At most ``iterations`` LM iterations from ``z0`` on the box of ``(v, w)`` (state bounds ignored),
    stopped at the relative tolerance ``s.first_tol``: a plan near the bottom of its basin."""
    lb, ub = prob.bounds
    z, _, _, it = _lm(prob, z0, lb, ub, iterations, max(s.tol, s.first_tol))
    return z, it


def _lowest(pool: list, count: int) -> list:
    """The ``count`` lowest plans of ``pool`` (items ``((infeasible, cost), z)``) by cost, feasible or
    not (SLSQP repairs a plan that violates a state bound), the lowest feasible one among them,
    duplicates dropped."""
    order = sorted(pool, key=lambda item: item[0][1])
    first_ok = next((i for i, item in enumerate(order) if not item[0][0]), None)
    if first_ok is not None and first_ok >= count > 0:
        order.insert(count - 1, order.pop(first_ok))
    chosen = []
    for key, z in order:
        if len(chosen) >= count:
            break
        if any(abs(key[1] - k[1]) <= 1e-9 * max(abs(k[1]), 1e-300) and np.allclose(z, c, rtol=1e-6, atol=1e-9)
               for k, c in chosen):
            continue
        chosen.append((key, z))
    return chosen


#: Common values ``a`` of the ``v`` moves of the steering starts (:func:`steering_starts`).
STEERING_STEPS = (0.25, 0.5, 1.0)


def steering_starts(x0: Sequence[float], y_d: Sequence[float], s: NMPCSettings) -> list:
    """Initial plans built from exact steering (Proposition 1), for ``Nc >= n``.

    For ``m = n, ..., min(Nc, n + 3)`` moves and each step ``a`` of :data:`STEERING_STEPS`, the
    ``m``-move steering of :func:`liealg.steering.steer_float` from ``x0`` to ``y_d`` (first
    ``m - 1`` moves of ``v`` equal to ``a``, computed here in floats by :func:`_steer_moves`),
    followed by zero moves and clipped to the bounds on ``(v, w)``: plans that reach the target,
    whose basins hold low minima of the first problem.

    Examples
    --------
    >>> len(steering_starts([0, 0, 0, 0, 1], [0] * 5, paper_settings(1, Nc=6)))
    6
    >>> steering_starts([0, 0, 0, 0, 1], [0] * 5, paper_settings(1, Nc=4))
    []
    """
    if s.Nc < s.n:
        return []
    out = []
    for m in range(s.n, min(s.Nc, s.n + 3) + 1):
        for a in STEERING_STEPS:
            moves = _steer_moves(x0, y_d, m, a * s.Te)
            if moves is None:
                continue
            plan = np.zeros((s.Nc, 2))
            plan[:m] = moves / s.Te
            if s.u_max is not None:
                plan = np.clip(plan, -np.asarray(s.u_max), np.asarray(s.u_max))
            out.append(plan)
    return out


def _steer_moves(x0, y_d, m: int, a: float):
    """The ``m`` unit-time moves ``(v, w)`` of :func:`liealg.steering.steer_float` from ``x0`` to ``y_d``
    with the ``v`` moves ``(a, ..., a, s_1 - (m-1) a)`` (``None`` if that ``v`` makes the map
    ``w -> (s_2..s_n)`` rank deficient).  The same construction in floats, without the exact
    machinery that :mod:`liealg.steering` imports (sympy): for fixed ``v`` the endpoint from the
    identity is linear in ``w``, its columns the endpoints of ``(v, e_j)``."""
    from .group import group_inverse, group_product

    rel = np.array(group_product(group_inverse([float(c) for c in x0]), [float(c) for c in y_d]), dtype=float)
    n = len(rel)
    v = np.full(m, float(a))
    v[-1] = rel[0] - (m - 1) * a
    cols = []
    for j in range(m):
        x = np.zeros(n)
        for i in range(m):
            x = flow_float(x, v[i], 1.0 if i == j else 0.0)
        cols.append(x[1:])
    A = np.array(cols).T
    if np.linalg.matrix_rank(A) < n - 1:
        return None
    w = np.linalg.lstsq(A, rel[1:], rcond=None)[0]
    moves = np.column_stack([v, w])
    return moves if np.all(np.isfinite(moves)) else None


def _refine(prob: _Problem, z: np.ndarray, s: NMPCSettings):
    """Full solve from an explored plan: LM to convergence, then SLSQP if a state bound is violated."""
    lb, ub = prob.bounds
    z, f, status, it = _lm(prob, z, lb, ub, 3 * s.max_iter, s.tol)
    viol = _violation(prob, z)
    stage = "lm"
    if viol > 1e-9:
        stage = "lm+slsqp"
        z, res, it2 = _slsqp(prob, z, lb, ub, s.max_iter, s.tol)
        it += it2
        viol = _violation(prob, z)
        status = "converged" if res.success else f"slsqp: {res.message}"
        if viol > 1e-6 and res.success:
            status = "infeasible"
    return z, prob.cost_of(z), status, viol, stage, it


def first_search(x0: Sequence[float], y_d: Sequence[float], s: NMPCSettings, starts: int | None = None,
                 explore: int | None = None, refine: int | None = None, seed: int | None = None,
                 continuation: bool | None = None, extra: Sequence | None = None):
    """The first NMPC optimisation of a closed loop, searched over many starts (issue 10, point 6).

    The first problem is nonconvex with several local minima (there is no previous plan to
    warm-start from).  The search:

    1. the starts: the zero plan, the exact-steering plans of :func:`steering_starts` (when
       ``Nc >= n`` and ``s.first_steering``), ``starts`` seeded random plans (:func:`search_starts`)
       and, with *continuation in Nc* (``s.first_continuation``, off by default), the best plan
       found for ``Nc - 1`` (by this same search, recursively) padded with its last move (the
       moves after ``Nc - 1`` are held at the last one, so it has the same cost in the ``Nc``
       problem and the best cost never increases with ``Nc``);
    2. each start explored by at most ``explore`` Levenberg-Marquardt iterations on the box of
       ``(v, w)`` (state bounds ignored), stopped at the loose relative tolerance ``s.first_tol``:
       a cost after a few iterations predicts the basin poorly, near the bottom of it well;
    3. the ``refine`` lowest explored plans of the random starts, and the ``refine`` lowest of the
       others (by cost, feasible or not, the lowest feasible one among them; duplicates dropped),
       are solved to convergence (LM, then SLSQP when a state bound is
       violated: a plan that violates the bounds on the prediction is repaired); the lowest
       feasible wins.

    Parameters
    ----------
    x0, y_d : sequences of n floats
        Model state and desired output, as for :func:`solve`.
    s : NMPCSettings
        Its ``multistart``, ``first_explore``, ``first_refine``, ``first_continuation`` and
        ``seed`` are the defaults of the arguments below.
    starts, explore, refine, seed, continuation : optional
        Overrides of those settings (a wide reference search uses many more starts).
    extra : sequence of plans, optional
        Further starts, each of at most ``Nc`` moves (a shorter plan is padded with its last
        move, which keeps its cost).

    Returns
    -------
    (SolveReport, FirstSearch)
        The report of the winning plan (iterations, evaluations, flops and seconds summed over the
        whole search) and what the search tried.

    Examples
    --------
    >>> rep, fs = first_search([0, 0, 0, 0, 1], [0] * 5, paper_settings(1, Nc=2))
    >>> rep.success, fs.best_cost == rep.cost, fs.starts >= 2
    (True, True, True)
    """
    _dposv()
    t0 = time.perf_counter()
    count = s.random_starts() if starts is None else int(starts)
    explore = s.first_explore if explore is None else int(explore)
    refine = s.first_refine if refine is None else max(int(refine), 1)
    seed = s.seed if seed is None else int(seed)
    continuation = s.first_continuation if continuation is None else bool(continuation)
    prob = _Problem(x0, y_d, s)
    lb, ub = prob.bounds
    candidates = [np.zeros(2 * s.Nc)]
    inner = None
    if continuation and s.Nc >= 2:
        from dataclasses import replace

        inner = first_search(x0, y_d, replace(s, Nc=s.Nc - 1), starts=count, explore=explore, refine=refine,
                             seed=seed, continuation=True)
        u = inner[0].u
        candidates.append(np.vstack([u, u[-1:]]).ravel())
    for plan in extra or []:
        plan = np.asarray(plan, dtype=float).reshape(-1, 2)
        candidates.append(np.vstack([plan] + [plan[-1:]] * (s.Nc - len(plan))).ravel())
    if s.first_steering:
        candidates += [p.ravel() for p in steering_starts(x0, y_d, s)]
    structured = len(candidates)
    candidates += [p.ravel() for p in search_starts(x0, y_d, s, count, seed)]
    iters = 0
    pool = []
    for z0 in candidates:
        z, it = _explore(prob, z0, s, explore)
        iters += it
        pool.append(((_violation(prob, z) > 1e-6, prob.cost_of(z)), z))
    # the structured starts (zero, continuation, steering) compete among themselves: an explored
    # cost after a few iterations predicts the basin poorly, and they are few
    chosen_structured = _lowest(pool[:structured], refine)
    pool = pool[structured:]
    chosen = _lowest(pool, refine) + chosen_structured
    results = []
    for _, z in chosen:
        z, c, status, viol, stage, it = _refine(prob, z, s)
        iters += it
        results.append(((viol > 1e-6, c), z, status, viol, stage))
    results.sort(key=lambda item: item[0])
    (_, c), z, status, viol, stage = results[0]
    minima = []
    for (bad, cost_), *_ in results:
        if not bad and not any(abs(cost_ - m) <= 1e-7 * max(abs(m), 1e-300) for m in minima):
            minima.append(cost_)
    nfev, njev, flops = prob.nfev, prob.njev, prob.flops
    ntried = len(candidates)
    if inner is not None:
        rep_in, fs_in = inner
        iters += rep_in.iterations
        nfev, njev, flops = nfev + rep_in.nfev, njev + rep_in.njev, flops + rep_in.flops
        ntried += fs_in.starts
    seconds = time.perf_counter() - t0
    rep = SolveReport(u=z.reshape(s.Nc, 2), cost=c, status=status, success=(status == "converged" and viol <= 1e-6),
                      iterations=iters, nfev=nfev, njev=njev, seconds=seconds,
                      method=f"{stage}, first-step search({ntried} starts)", flops=flops, violation=viol)
    return rep, FirstSearch(starts=ntried, distinct_minima=len(minima), best_cost=c, seconds=seconds,
                            minima=sorted(minima))


# --------------------------------------------------------------------------------------------
# Exact extrema between samples
# --------------------------------------------------------------------------------------------
def interval_max_abs(x: Sequence[float], v: float, w: float, Te: float = 1.0) -> np.ndarray:
    """``max_{0<=t<=Te} |x_k(t)|`` for each k along a held control (exact up to rounding).

    ``x_k(t)`` is a polynomial of degree ``k`` in ``t`` (see the module docstring); its maximum
    modulus on ``[0, Te]`` is attained at an end or at a real root of its derivative, found by
    :func:`numpy.roots` (degree <= n - 2).

    Examples
    --------
    >>> interval_max_abs([0, 1, 0], 2.0, -2.0).tolist()   # x_3(t) = 2t - 2t^2 peaks at t = 1/2
    [2.0, 1.0, 0.5]
    """
    x = np.asarray(x, dtype=float)
    n = len(x)
    out = np.empty(n)
    for k in range(n):
        # coefficients of x_k(t), increasing degree
        if k == 0:
            c = np.array([x[0], v])
        else:
            c = np.zeros(k + 1)
            for m in range(k):
                c[m] = v ** m / math.factorial(m) * x[k - m]
            c[k] += v ** (k - 1) * w / math.factorial(k)
        p = np.polynomial.Polynomial(c)
        pts = [0.0, Te]
        d = p.deriv().coef
        # drop negligible leading coefficients (a tiny one would put roots near infinity)
        big = np.max(np.abs(d)) if d.size else 0.0
        while d.size > 1 and abs(d[-1]) <= 1e-14 * big:
            d = d[:-1]
        if d.size > 1 and big > 0:
            for root in np.polynomial.polynomial.polyroots(d):
                if abs(root.imag) < 1e-9 * max(1.0, abs(root)) and 0.0 < root.real < Te:
                    pts.append(root.real)
        out[k] = max(abs(p(t)) for t in pts)
    return out


# --------------------------------------------------------------------------------------------
# Closed loop with the IMC structure of Fig. 1
# --------------------------------------------------------------------------------------------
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
    """Applied moves, shape ``(steps, 2)``."""
    reports: list = field(default_factory=list)
    """One :class:`SolveReport` per step."""
    y_ref: np.ndarray | None = None
    """The reference (constant)."""
    first_search: "FirstSearch | None" = None
    """What the first-step search tried (:func:`first_search`); ``None`` when the first plan was given."""

    def costs(self) -> list:
        """The optimal cost of each solve, in order (``nan`` for a step of the steering terminal mode)."""
        return [float(r.cost) for r in self.reports]

    def residual(self, k: int) -> float:
        """``||y_p(k) - y_ref||_2`` after ``k`` steps (``k <= steps``)."""
        return float(np.linalg.norm(self.y[k] - self.y_ref))

    def failures(self) -> list:
        """Steps whose solve did not succeed, with status and message."""
        return [{"step": i, "status": r.status, "cost": r.cost, "violation": r.violation}
                for i, r in enumerate(self.reports) if not r.success]

    def between_samples_max_abs(self) -> np.ndarray:
        """Exact (root-based) ``max |x_k(t)|`` of the process over the whole run, per component."""
        m = np.abs(self.x[0]).copy()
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


def simulate(s: NMPCSettings, x0: Sequence[float], steps: int, *, y_ref=None,
             process: Callable | None = None, output_disturbance=None, imc: str = "parallel",
             warm: str = "shift", guess=None, multistart: int | None = None,
             finish: float | None = None) -> ClosedLoop:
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
        The process; default the exact model (then ``eps = 0`` up to the disturbance).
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
        :func:`liealg.steering.steer_float` from the model state to ``y_d`` is applied open loop
        (moves of size ``homogeneous_norm(error)``), then the NMPC resumes.  ``None``: the paper's
        NMPC alone.

    Returns
    -------
    ClosedLoop
        States, moves, the report of every solve and the first-step search.
    """
    n = s.n
    x0 = np.asarray(x0, dtype=float)
    if len(x0) != n:
        raise ValueError(f"x0 has {len(x0)} components, the system has n = {n}")
    y_ref = np.zeros(n) if y_ref is None else np.asarray(y_ref, dtype=float)
    if process is None:
        process = flow_float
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
    ms = s.random_starts() if multistart is None else multistart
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
            rep, searched = first_search(start, y_d, s, starts=ms)
        else:
            rep = solve(start, y_d, s, guess=plan)
        reports.append(rep)
        v, w = rep.u[0]
        us.append((v, w))
        xs.append(np.asarray(process(xs[-1], v, w, s.Te), dtype=float))
        ys.append(xs[-1] + dist(k + 1))
        xm = flow_float(start if imc == "reset" else xm, v, w, s.Te)
        prev_pred = xm
        if warm == "shift":
            plan = np.vstack([rep.u[1:], rep.u[-1:]]) if s.Nc > 1 else rep.u.copy()
        else:
            plan = None
    return ClosedLoop(settings=s, x=np.array(xs), y=np.array(ys), u=np.array(us), reports=reports, y_ref=y_ref,
                      first_search=searched)


def homogeneous_norm(e: Sequence[float]) -> float:
    """``max_k |e_k|^{1/r_k}`` with the dilation weights ``r = (1, 1, 2, ..., n-1)`` of (6).

    The chained system is homogeneous: ``Delta_d(x) = (d x_1, d x_2, d^2 x_3, ..., d^{n-1} x_n)``
    maps trajectories of the controls ``u`` to trajectories of ``d u`` (same times).  An error of
    size ``eps`` along ``x_k`` needs moves of size ``eps^{1/r_k}``, which is why a quadratic cost
    stalls (the excursion costs ``~eps^{2/r_k}``, the gain is ``~eps^2``).

    Examples
    --------
    >>> homogeneous_norm([0, 0, 0, 0, 1e-8])
    0.01
    """
    e = np.abs(np.asarray(e, dtype=float))
    r = np.maximum(np.arange(len(e)), 1).astype(float)
    return float(np.max(e ** (1.0 / r)))



def _steering_reports(start, y_d, s: NMPCSettings) -> list:
    """The n exact steering moves from ``start`` to ``y_d`` as n one-move reports (dual mode)."""
    from .group import group_inverse, group_product
    from .steering import steer_float

    t0 = time.perf_counter()
    e = np.array(group_product(group_inverse([float(c) for c in y_d]), [float(c) for c in start]))
    # steer the dilated error Delta_{1/a}(e) (unit size) to the identity, then scale the moves by a
    # (homogeneity; left invariance makes steering e to 0 the same as start to y_d)
    a = homogeneous_norm(e)
    r = np.maximum(np.arange(s.n), 1).astype(float)
    v, w = steer_float(e / a ** r, np.zeros(s.n), nc=s.n)
    v, w = v * a / s.Te, w * a / s.Te
    seconds = (time.perf_counter() - t0) / s.n
    out = []
    for i in range(s.n):
        plan = np.zeros((s.Nc, 2))
        plan[: s.n - i] = np.column_stack([v[i:], w[i:]])
        out.append(SolveReport(u=plan, cost=float("nan"), status="converged", success=True, iterations=0,
                               nfev=0, njev=0, seconds=seconds, method="steering (terminal mode)"))
    return out
