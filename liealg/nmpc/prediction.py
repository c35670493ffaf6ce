"""The prediction (11)-(12) of a plan and the cost (1): states at any times, with the analytic Jacobian."""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from .settings import NMPCSettings

__all__ = [
    "expand_moves",
    "predict",
    "predict_with_jacobian",
    "cost",
    "zero_plan_gradient",
    "stationary_zero_plan",
    "move_index",
    "states_at_offsets",
    "residual_scale",
]


def expand_moves(u: np.ndarray, Np: int, tail: str = "hold") -> np.ndarray:
    """The ``Np`` moves of the prediction from the ``Nc`` free ones (shape ``(Nc, 2)`` -> ``(Np, 2)``)."""
    u = np.asarray(u, dtype=float).reshape(-1, 2)
    if len(u) >= Np:
        return u[:Np]
    fill = u[-1] if tail == "hold" else np.zeros(2)
    return np.vstack([u, np.tile(fill, (Np - len(u), 1))])


def move_index(j: int, Nc: int, tail: str) -> int | None:
    """The free move that interval ``j`` of the horizon uses: ``j`` itself, the last one (``tail="hold"``), or none.

    Examples
    --------
    >>> move_index(1, 3, "hold"), move_index(5, 3, "hold"), move_index(5, 3, "zero")
    (1, 2, None)
    """
    if j < Nc:
        return j
    return Nc - 1 if tail == "hold" else None


class _Layout:
    """Index arrays of one prediction shape (n, Np, Nc, tail, offsets), built once by :func:`_layout`.

    A target is a time ``i Te + t`` inside interval ``i`` (offset ``0 < t <= Te``); the state there
    is ``x0 . g_0 ... g_{i-1} . g_i(t)`` with ``g_r = e^{Te Y_r}(0)``.  Since ``x . y = exp(A y_1) x + y``,

        x(i, t) = sum_{i' <= i} exp(A tau_{i'}) src_{i'} + b_i(t),   tau_{i'} = E_i + v_i t - E_{i'},

    with ``src_0 = x0``, ``src_{r+1} = b_r = g_r``, ``E`` the first coordinate at the samples.  The
    derivative with respect to the move of interval ``r < i`` is ``exp(A tau_{r+1}) d_r`` (``d_r`` the
    derivative of ``x_r . g_r`` alone), and with respect to the move of interval ``i`` it is
    ``d_i(t)``.  Everything is one contraction over the powers ``tau^m/m!``.
    """

    def __init__(self, n: int, Np: int, Nc: int, tail: str, offsets: tuple):
        M = len(offsets)
        self.n, self.Np, self.Nc, self.M = n, Np, Nc, M
        self.t = np.asarray(offsets, dtype=float)
        idx = np.array([(move_index(j, Nc, tail) if move_index(j, Nc, tail) is not None else -1) for j in range(Np)])
        self.live = (idx >= 0).astype(float)
        self.idx0 = np.maximum(idx, 0)
        sel = np.zeros((Np + 1, Nc))  # source i' = r + 1 -> column of move r
        for r, col in enumerate(idx):
            if col >= 0:
                sel[r + 1, col] = 1.0
        npow = max(n - 1, 1)
        # gather index: D[k, m] = src[k - m] if k - m >= 1, or k = m = 0; else the zero row n
        gi = np.full((n, npow), n)
        for k in range(n):
            for m in range(npow):
                if (k == 0 and m == 0) or (k >= 1 and k - m >= 1):
                    gi[k, m] = k - m
        q_interval = np.repeat(np.arange(Np), M)
        self.q_interval = q_interval
        self.q_t = np.tile(self.t, Np)
        mask = (np.arange(Np + 1)[None, :] <= q_interval[:, None]).astype(float)  # (Q, Np+1)
        self.kdiv_inv = 1.0 / np.maximum(np.arange(n, dtype=float), 1.0)
        self.npow = npow
        self.inv_k = 1.0 / np.maximum(np.arange(max(n, npow) + 1, dtype=float), 1.0)
        self.gather_t = np.ascontiguousarray(gi.T)  # (m, n)
        self.maskT3 = np.ascontiguousarray(mask.T)[:, :, None]  # (Np+1, Q, 1)
        self.selT = np.ascontiguousarray(sel.T)  # (Nc, Np+1)
        self.live3 = self.live[:, None, None]
        self.col_q = np.maximum(idx, 0)[q_interval]  # column of each target's own move
        self.arange_q = np.arange(len(q_interval))
        self.live_q3 = self.live[q_interval][:, None, None]


@functools.lru_cache(maxsize=64)
def _layout(n: int, Np: int, Nc: int, tail: str, offsets: tuple) -> _Layout:
    """The index arrays of one prediction shape, built once."""
    return _Layout(n, Np, Nc, tail, offsets)


def _powers_last(z: np.ndarray, count: int, inv: np.ndarray) -> np.ndarray:
    """``z^m / m!`` for ``m = 0..count-1`` along a new last axis."""
    out = np.empty(z.shape + (count,))
    out[..., 0] = 1.0
    if count > 1:
        out[..., 1] = z
        for m in range(2, count):
            np.multiply(out[..., m - 1], z * inv[m], out=out[..., m])
    return out


def states_at_offsets(x0, u, s: NMPCSettings, offsets: tuple, jac: bool):
    """States at the targets (interval i, offset t), shape (Np*M, n), and the Jacobian (Np*M, n, 2Nc)."""
    n, T, Np = s.n, s.Te, s.Np
    u = np.asarray(u, dtype=float).reshape(-1, 2)
    nc = len(u)
    L = _layout(n, Np, nc, s.tail, offsets)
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
    C = _powers_last(VT, n, inv)  # (Np, n): (vT)^k/k!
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
    tauT = (E[qi] + Vt)[None, :] - E[:, None]  # (Np+1, Q)
    P = _powers_last(tauT, L.npow, inv)  # (Np+1, Q, m)
    P *= L.maskT3
    Ct = _powers_last(Vt, n, inv)  # (Q, n)
    bt = np.empty((Q, n))
    bt[:, 0] = Vt
    bt[:, 1:] = (Wq * tq)[:, None] * (Ct[:, :-1] * kdi[1:])
    D = src[:, L.gather_t]  # (Np+1, m, n)
    X = np.matmul(P, D).sum(axis=0) + bt
    if not jac:
        return X, None
    if L.t[-1] == T:
        Xs = X.reshape(Np, L.M, n)[:, -1, :]
    else:
        Xs = states_at_offsets(x0, u, s, (T,), False)[0]
    # local derivatives over a full period (sources r+1 = move r)
    # d/dv: k=0: T; k>=2: T (x_{r+1,k-1} - b_{r,k-1}) + w T^2 C[k-2]/k ; d/dw: k=1: T; k>=2: T C[k-1]/k
    dsrc = np.zeros((Np + 1, n + 1, 2))
    dsrc[1:, 0, 0] = T
    dsrc[1:, 1, 1] = T
    if n > 2:
        kk = kdi[2:]
        dsrc[1:, 2:n, 0] = T * (Xs[:, 1 : n - 1] - src[1:, 1 : n - 1]) + (W * T * T)[:, None] * (C[:, : n - 2] * kk)
        dsrc[1:, 2:n, 1] = T * (C[:, 1 : n - 1] * kk)
    dsrc[1:] *= L.live3
    Dd = dsrc[:, L.gather_t, :].reshape(Np + 1, L.npow, 2 * n)  # (Np+1, m, n*2)
    Y = np.matmul(P, Dd)  # (Np+1, Q, n*2)
    S = (L.selT @ Y.reshape(Np + 1, -1)).reshape(nc, Q, n, 2)  # sum over the intervals of a column
    # own move of the target's interval, at offset t: x_i . g_i(t)
    own = np.zeros((Q, n, 2))
    own[:, 0, 0] = tq
    own[:, 1, 1] = tq
    if n > 2:
        kk = kdi[2:]
        own[:, 2:, 0] = tq[:, None] * (X[:, 1 : n - 1] - bt[:, 1 : n - 1]) + (Wq * tq * tq)[:, None] * (
            Ct[:, : n - 2] * kk
        )
        own[:, 2:, 1] = tq[:, None] * (Ct[:, 1 : n - 1] * kk)
    own *= L.live_q3
    S[L.col_q, L.arange_q] += own
    return X, S.transpose(1, 2, 0, 3).reshape(Q, n, 2 * nc)


def predict(x0: Sequence[float], u, s: NMPCSettings) -> np.ndarray:
    """Predicted states ``x(k+1..k+Np | k)`` (shape ``(Np, n)``) of the plan ``u`` (``Nc`` moves).

    Examples
    --------
    >>> predict([0, 0, 0, 0, 1], [[1.0, 2.0]], NMPCSettings(Np=1, Nc=1)).tolist()
    [[1.0, 2.0, 1.0, 0.3333333333333333, 1.0833333333333333]]
    """
    return states_at_offsets(x0, u, s, (float(s.Te),), False)[0]


def predict_with_jacobian(x0: Sequence[float], u, s: NMPCSettings, substeps: int = 1):
    """Predicted states and their analytic Jacobian with respect to the decision vector.

    Returns ``X`` of shape ``(Np*substeps, n)`` (states at ``t = (j + m/substeps) Te``,
    ``j = 0..Np-1``, ``m = 1..substeps``, in time order) and ``S`` of shape
    ``(Np*substeps, n, 2 Nc)``; the decision vector is ``(v_1, w_1, ..., v_Nc, w_Nc)``.  With
    ``substeps = 1`` these are the samples ``x(k+1..k+Np | k)`` of (11).
    """
    offsets = tuple(float(s.Te) * m / substeps for m in range(1, substeps + 1))
    return states_at_offsets(x0, u, s, offsets, True)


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


def residual_scale(s: NMPCSettings) -> np.ndarray:
    """sqrt of the weights, normalised so that the last weight is 1 (shape (Np, n))."""
    w = s.weights() / s.weights()[-1]
    return np.sqrt(w[:, None] * s.q1_vector()[None, :])


# --------------------------------------------------------------------------------------------
# Why zero plans stall: the gradient of J at u = 0
# --------------------------------------------------------------------------------------------
def zero_plan_gradient(x: Sequence[float], y_d: Sequence[float], s: NMPCSettings) -> np.ndarray:
    """Gradient of ``J`` at the zero plan (analytic Jacobian; exact up to rounding)."""
    u0 = np.zeros((s.Nc, 2))
    X, S = predict_with_jacobian(x, u0, s)
    r = (X - np.asarray(y_d, dtype=float)) * (s.weights()[:, None] * s.q1_vector()[None, :])
    return 2.0 * np.einsum("jk,jkl->l", r, S)


def stationary_zero_plan(x: Sequence[float] | np.ndarray, y_d: Sequence[float] | None = None) -> bool:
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
