"""The reference float evaluator of the chained model: one held move at a time (the flow of (6)).

A control ``(v, w)`` held for ``t`` moves ``x`` to ``x . e^{t(X1 v + X2 w)}(0)`` (left invariance
for the group law (A.16)); with 0-based indices ``x_0(t) = x_0 + v t`` and
``x_k(t) = sum_{m<k} (v t)^m / m! x_{k-m} + v^{k-1} w t^k / k!``.  :func:`flow_float` and its
sensitivities (:class:`_Model`) are what the fast evaluators of :mod:`.prediction` and
:mod:`.samples` are tested against (and :mod:`liealg.chained.group` in exact Fractions); the closed loop
steps the process and the parallel model with it.  :func:`interval_max_abs` gives the exact
extrema between samples, :func:`homogeneous_norm` the size of an error under the dilations of (6).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np

__all__ = ["flow_float", "interval_max_abs", "homogeneous_norm"]


class _Model:
    """Precomputed constants of the flow on R^n for one sampling period (and its sub-steps); one per n
    (:func:`_model`)."""

    def __init__(self, n: int):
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
        tk = (t**self.k) * self.inv_fact  # t^k/k!
        vk = v**self.e_v
        b = w * vk * tk
        b[0] = tau
        b[1] = w * t
        # db/dv = (k-1) v^{k-2} w t^k/k! for k >= 2
        dbv = (self.k - 1) * (v**self.e_dv) * w * tk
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


def flow_float(x: Sequence[float] | np.ndarray, v: float, w: float, Te: float = 1.0) -> np.ndarray:
    """State after holding ``(v, w)`` for ``Te`` from ``x`` (float version of :func:`liealg.chained.group.flow`).

    Examples
    --------
    >>> flow_float([0, 0, 0, 0, 1], 1.0, 2.0).tolist()
    [1.0, 2.0, 1.0, 0.3333333333333333, 1.0833333333333333]
    """
    x = np.asarray(x, dtype=float)
    return _model(len(x)).step(x, float(v), float(w), float(Te))[0]


@functools.lru_cache(maxsize=16)
def _model(n: int) -> _Model:
    """The constants of the flow on R^n, built once per n."""
    return _Model(n)


# --------------------------------------------------------------------------------------------
def interval_max_abs(x: Sequence[float] | np.ndarray, v: float, w: float, Te: float = 1.0) -> np.ndarray:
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
                c[m] = v**m / math.factorial(m) * x[k - m]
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


def homogeneous_norm(e: Sequence[float] | np.ndarray) -> float:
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
