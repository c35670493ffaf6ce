"""Krawczyk's test: an exact solution of ``s(u) = target`` lies within a stated radius of printed moves.

The free controls are enclosed in ball arithmetic (python-flint ``arb``); ``K`` inside ``X``
proves that ``X`` holds exactly one solution.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from ..flows.held import NotEnclosable, arb_of
from .data import float_str

__all__ = ["krawczyk"]


def krawczyk(flow, target: Sequence, U: np.ndarray, radii=(1e-12, 1e-10, 1e-8, 1e-6)) -> dict | None:
    """An existence certificate (Krawczyk) near the approximate solution ``U`` of ``s(u) = target``.

    ``n`` free controls (columns of a pivoted QR of the Jacobian) are kept; the others are fixed
    exactly at the printed decimal values.  The free controls are polished by Newton, printed as
    decimals ``x~``, and with ``X = x~ + [-r, r]^n`` and ``C ~ J_S(x~)^{-1}`` the Krawczyk operator
    ``K = x~ - C F(x~) + (I - C J_S(X)) (X - x~)`` is enclosed in ball arithmetic; ``K`` inside
    ``X`` proves that ``X`` holds exactly one solution.  Returns the certificate and the witness
    strings, or ``None``.
    """
    from flint import arb, arb_mat
    from scipy.linalg import qr

    nc, m = U.shape
    n = flow.n
    got = flow.evaluate(U)
    if got is None:
        return None
    _, J = got
    if np.linalg.matrix_rank(J) < n:
        return None
    _, _, piv = qr(J, pivoting=True)
    free = sorted(int(c) for c in piv[:n])
    x = U.ravel().astype(float).copy()
    fixed_str = {c: float_str(float(f"{x[c]:.15g}")) for c in range(nc * m) if c not in free}
    for c, s in fixed_str.items():
        x[c] = float(s)
    tgt = np.array([float(sp.N(c, 30)) for c in target])
    for _ in range(8):  # Newton on the square system
        g = flow.evaluate(x.reshape(nc, m))
        if g is None:
            return None
        z, Jf = g
        step = np.linalg.solve(Jf[:, free], tgt - z)
        x[free] += step
        if np.max(np.abs(step)) < 1e-15 * max(1.0, np.max(np.abs(x))):
            break
    g = flow.evaluate(x.reshape(nc, m))
    if g is None:
        return None
    C = np.linalg.inv(g[1][:, free])
    Cb = arb_mat([[arb(float(c)) for c in row] for row in C])
    strings = {c: float_str(x[c]) for c in free}
    strings.update(fixed_str)
    target_b = [_ball_of(c) for c in target]

    def controls(radius):
        balls = []
        for c in range(nc * m):
            b = arb(strings[c])
            if radius and c in free:
                b = arb(b.mid(), radius)
            balls.append(b)
        return [balls[j * m : (j + 1) * m] for j in range(nc)]

    try:
        zc, _ = flow.evaluate_ball(controls(0))
    except NotEnclosable:
        return None
    F = arb_mat([[zc[i] - target_b[i]] for i in range(n)])
    CF = Cb * F
    for r in radii:
        try:
            _, JX = flow.evaluate_ball(controls(arb(r)))
        except NotEnclosable:
            continue
        JS = arb_mat([[JX[i, c] for c in free] for i in range(n)])
        Mx = arb_mat([[(1 if i == j else 0) for j in range(n)] for i in range(n)]) - Cb * JS
        delta = arb_mat([[arb(0, r)] for _ in range(n)])
        K = Mx * delta - CF  # K - x~
        if all((K[i, 0].abs_upper() < r) for i in range(n)):
            resid = max(float(abs(zc[i] - target_b[i]).abs_upper()) for i in range(n))
            u = [[strings[j * m + i] for i in range(m)] for j in range(nc)]
            cert = {
                "kind": "krawczyk",
                "strength": "validated",
                "radius": r,
                "free": [[c // m + 1, c % m + 1] for c in free],
                "enclosed_residual_at_printed_moves": f"{resid:.3g}",
            }
            return {"certificate": cert, "witness": {"u": u, "strength": "validated", "radius": r}}
    return None


def _ball_of(value):
    return arb_of(value)
