"""The samples ``x(k+1..k+Np|k)`` of a plan and their Jacobian in two matrix products: what the solver evaluates."""

from __future__ import annotations

import functools

import numpy as np

from .prediction import move_index
from .settings import NMPCSettings

__all__ = ["SampleLayout", "sample_layout", "fill_samples", "samples_t"]


class SampleLayout:
    """Constants and work buffers of the sample-only prediction (targets ``x(k+1..k+Np|k)``), per shape
    (built once per shape by :func:`sample_layout`).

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

    def __init__(self, n: int, Np: int, Nc: int, tail: str, Te: float):
        self.n, self.Np, self.Nc, self.T = n, Np, Nc, float(Te)
        T = self.T
        idx = [(-1 if move_index(j, Nc, tail) is None else move_index(j, Nc, tail)) for j in range(Np)]
        npow = max(n - 1, 1)  # powers m = 0..n-2 of exp(A tau)
        NS = Np + 2  # sources s = 0..Np, and the pseudo-source of a^e/e!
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
        o_P1 = NS * Np  # P[1:] starts here
        o_a = npow * NS * Np
        o_w = o_a + Np
        o_x0 = o_w + Np
        o_b = o_x0 + n  # b_{r,k}, k = 1..n-1
        o_dv = o_b + (n - 1) * Np  # d/dv of x_{r+1,k} from move r, k = 2..n-1
        o_dw = o_dv + max(n - 2, 0) * Np  # d/dw, k = 1..n-1
        o_T = o_dw + (n - 1) * Np
        o_0 = o_T + 1
        v = self.vals = np.zeros(o_0 + 1)
        v[o_T] = T
        self.P = v[:o_a].reshape(npow, NS, Np)
        self.P[0, : Np + 1] = np.arange(Np + 1)[:, None] <= np.arange(1, Np + 1)[None, :]
        self.P[0, Np + 1] = 1.0
        self.Pflat = v[:o_a].reshape(npow * NS, Np)
        self.lin = v[o_P1:o_x0]  # P[1:], a, w: written by one product
        self.pw = self.P[:, Np + 1, :]  # a^e/e!, e = 0..n-2 (a view)
        self.x0v = v[o_x0:o_b]
        self.w = v[o_w:o_x0]
        self.bk = v[o_b:o_dv].reshape(n - 1, Np)
        self.dv = v[o_dv:o_dw].reshape(max(n - 2, 0), Np)
        self.dw = v[o_dw:o_T].reshape(n - 1, Np)
        self.x0_of = None  # the start state now in x0v (by identity)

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


@functools.lru_cache(maxsize=32)
def sample_layout(n: int, Np: int, Nc: int, tail: str, Te: float) -> SampleLayout:
    """The layout of one shape, built once (its work buffers are reused: one evaluation at a time)."""
    return SampleLayout(n, Np, Nc, tail, Te)


def fill_samples(L: SampleLayout, x0: np.ndarray, z: np.ndarray, jac: bool = True) -> np.ndarray:
    """Evaluate the plan ``z`` into ``L.B``: rows ``0..n-1`` the samples ``X^T``, then ``S^T`` (if ``jac``).

    Returns the buffer itself (overwritten by the next evaluation of this shape).
    """
    n = L.n
    if L.x0_of is not x0:
        L.x0v[:] = x0
        L.x0_of = x0
    np.dot(L.mlin, z, out=L.lin)  # (E_j - E_s)/m, a_r/m (m >= 1); a_r = v_r Te, w_r
    P = L.P
    for m in range(2, L.npow):
        P[m] *= P[m - 1]  # (E_j - E_s)^m/m!, a_r^m/m!
    np.multiply(L.pw, L.tk, out=L.dw)  # d b_{r,k}/dw = Te a^{k-1}/k!
    np.multiply(L.dw, L.w, out=L.bk)  # b_{r,k} = w Te a^{k-1}/k!
    L.vals.take(L.gather, out=L.Dbuf)
    np.matmul(L.Dbuf, L.Pflat, out=L.XT)
    if jac:
        if n > 2:
            # d/dv x_{r+1,k} = Te (x_{r+1,k-1} - b_{r,k-1}) + d b_{r,k}/dv = Te (x_{r+1,k-1} - b_{r,k-1}/k)
            dv = L.dv
            np.multiply(L.bk[: n - 2], L.ik, out=dv)
            np.subtract(L.XT[1 : n - 1], dv, out=dv)
            if L.T != 1.0:
                dv *= L.T
        L.Zflat[L.zpos] = L.vals[L.zsrc]
        np.matmul(L.Zbuf, L.Pflat, out=L.STflat)
    return L.B


def samples_t(x0: np.ndarray, z: np.ndarray, L: SampleLayout, jac: bool = True):
    """Transposed samples ``X^T`` (n, Np) and Jacobian ``S^T`` (2Nc, n, Np) of the plan ``z`` (fresh arrays)."""
    B = fill_samples(L, x0, z, jac)
    XT = B[: L.n].copy()
    if not jac:
        return XT, None
    return XT, B[L.n :].reshape(2 * L.Nc, L.n, L.Np).copy()


def _samples(x0: np.ndarray, z: np.ndarray, s: NMPCSettings, jac: bool = True, L=None):
    """Samples ``X`` (Np, n) of the plan ``z`` and, if ``jac``, the Jacobian (Np, n, 2Nc): two matrix products.

    Same values as :func:`predict_with_jacobian` with ``substeps = 1`` (tested against it and
    against the exact group law), with about 20 array operations and no loop over the horizon;
    this is what the solver evaluates (in the transposed layout of :func:`samples_t`).
    """
    if L is None:
        L = sample_layout(s.n, s.Np, len(z) // 2, s.tail, float(s.Te))
    XT, ST = samples_t(np.array(x0, dtype=float), np.asarray(z, dtype=float).ravel(), L, jac)
    return XT.T, (None if ST is None else ST.transpose(2, 1, 0))
