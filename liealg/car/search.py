"""Double-precision search for 3-move motions of the car (7) with steering close to ±π/2 (Remark 3).

The quadrature of :func:`liealg.car.moves.moves_float` (fixed Gauss-Legendre) loses accuracy when the
steering angle comes within ``1e-4`` of ``±π/2`` (the heading has a logarithmic singularity just
beyond the move's end); here each move is integrated on panels graded towards such an end.  A search only *proposes*
candidates: they are certified by :mod:`liealg.car.validated`.

The search family: steering rates ``u2 = (s β, -2 s β, s β)`` (``φ`` goes ``0 → sβ → -sβ → 0``,
so ``φ`` ends at 0 exactly) with ``β = π/2 - ε``, and the three speeds solved from
``(xc, yc, θ) = target``.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from fractions import Fraction

__all__ = ["moves_quad", "solve_speeds", "search_symmetric"]

_HALF_PI = math.pi / 2


def _logcos_ratio(phi0: float, db: float) -> float:
    return math.log1p(-2 * math.sin(db / 2) ** 2 - math.sin(db) * math.tan(phi0))


_NODES, _WEIGHTS = (None, None)


def _graded_rule(dist_start: float, dist_end: float):
    """Gauss-Legendre nodes and weights on ``[0, 1]``, panels graded geometrically towards an end
    whose distance to the singularity of the heading (where ``|φ| = π/2``) is small."""
    import numpy as np

    global _NODES, _WEIGHTS
    if _NODES is None:
        _NODES, _WEIGHTS = np.polynomial.legendre.leggauss(20)
    cuts = {0.0, 1.0, 0.5}
    for dist, at in ((dist_start, 0.0), (dist_end, 1.0)):
        h = 0.25
        while h > 0.05 * dist and h > 1e-300:
            cuts.add(at + h if at == 0.0 else at - h)
            h /= 2
        cuts.add(at + h if at == 0.0 else at - h)
    edges = np.array(sorted(cuts))
    lo, hi = edges[:-1], edges[1:]
    t = ((hi - lo)[:, None] * (_NODES[None, :] + 1) / 2 + lo[:, None]).ravel()
    w = ((hi - lo)[:, None] * _WEIGHTS[None, :] / 2).ravel()
    return t, w


def moves_quad(u1s: Sequence[float], u2s: Sequence[float], l: float = 1.0):
    """Final state ``[xc, yc, θ, φ]`` and ``max |θ|`` of held moves from the origin (graded quadrature).

    Each move is integrated by Gauss-Legendre on panels graded geometrically towards an end where
    ``|φ|`` is close to ``π/2``.  Returns ``(None, None)`` when ``|φ|`` reaches ``π/2``.

    Examples
    --------
    >>> end, tmax = moves_quad([1.0, -1.0], [0.5, -0.5])
    >>> max(abs(c) for c in end) < 1e-12, round(tmax, 6)
    (True, 0.261168)
    """
    import numpy as np

    x = y = th = ph = 0.0
    tmax = 0.0
    for a, b in zip(u1s, u2s):
        a, b = float(a), float(b)
        if max(abs(ph), abs(ph + b)) >= _HALF_PI:
            return None, None
        if b == 0:
            t, w = _graded_rule(1.0, 1.0)
            ths = th + a * t * math.tan(ph) / l
            g1 = math.tan(ph) / l
        else:
            t, w = _graded_rule((_HALF_PI - abs(ph)) / abs(b), (_HALF_PI - abs(ph + b)) / abs(b))
            ths = th - a * np.log1p(-2 * np.sin(b * t / 2) ** 2 - np.sin(b * t) * math.tan(ph)) / (l * b)
            g1 = -_logcos_ratio(ph, b) / (l * b)
        x += a * float(np.dot(w, np.cos(ths)))
        y += a * float(np.dot(w, np.sin(ths)))
        if b != 0 and 0 < -ph / b < 1:
            tmax = max(tmax, abs(th - a * _logcos_ratio(ph, -ph) / (l * b)))
        th = th + a * g1
        ph = ph + b
        tmax = max(tmax, abs(th))
    return [x, y, th, ph], tmax


def solve_speeds(target: Sequence[float], u2s: Sequence[float], guess: Sequence[float], l: float = 1.0):
    """Solve the three speeds for ``(xc, yc, θ) = target`` with the steering rates fixed (``fsolve``).

    Returns ``(u1s, residual, theta_max)`` or ``None`` when the solver does not converge.
    """
    from scipy.optimize import fsolve

    def F(u):
        end, _ = moves_quad(u, u2s, l)
        if end is None:
            return [1e6] * 3
        return [end[0] - target[0], end[1] - target[1], end[2] - target[2]]

    try:
        u, _, ier, _ = fsolve(F, list(guess), full_output=True, xtol=1e-13)
    except (ValueError, OverflowError, ZeroDivisionError):
        return None
    if ier != 1:
        return None
    end, tmax = moves_quad(u, u2s, l)
    if end is None:
        return None
    residual = max(abs(e - t) for e, t in zip(end[:3], target))
    return [float(c) for c in u], residual, tmax


def search_symmetric(rng: random.Random, d: float, margins: Sequence[float], starts: int, decimals: int = 7):
    """Seeded search of lateral motions ``(0, d, 0, 0)`` in the family ``u2 = (sβ, -2sβ, sβ)``.

    For each margin ``ε`` the rate ``β`` is ``π/2 - ε`` rounded to ``decimals`` decimals (an exact
    decimal, so that the validated step can use it exactly), ``s = ±1``; ``starts`` random
    guesses per sign (speeds of the first and last move ``U(-3, 3)/ln(1/ε)``, middle move
    ``±10^U(-1,1) d``).  Returns one record per margin: the smallest ``max|θ|`` found among the
    converged, non-trivial solutions (``None`` if none), with its controls and the number of
    solutions.
    """
    out = []
    for eps in margins:
        beta = Fraction(round((_HALF_PI - eps) * 10**decimals), 10**decimals)
        best, solved = None, 0
        L = max(1.0, math.log(1 / eps))
        for s in (1, -1):
            u2 = [s * beta, -2 * s * beta, s * beta]
            u2f = [float(b) for b in u2]
            for _ in range(starts):
                guess = [
                    rng.uniform(-3, 3) / L,
                    rng.choice((-1, 1)) * 10 ** rng.uniform(-1, 1) * max(abs(d), 0.05),
                    rng.uniform(-3, 3) / L,
                ]
                sol = solve_speeds((0.0, d, 0.0), u2f, guess)
                if sol is None or sol[1] > 1e-10 or abs(sol[0][0]) + abs(sol[0][2]) < 1e-9:
                    continue
                solved += 1
                if best is None or sol[2] < best["max_abs_theta"]:
                    best = {"u1": sol[0], "u2": [str(b) for b in u2], "max_abs_theta": sol[2], "residual": sol[1]}
        out.append({"d": d, "margin": eps, "beta": str(beta), "solutions": solved, "best": best})
    return out
