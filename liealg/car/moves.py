"""Held-control flows of the car-like vehicle (7) in natural coordinates, for Remark 3.

The car ``z = (xc, yc, θ, φ)``, ``z' = u1 Z1(z) + u2 Z2``, ``Z1 = (cos θ, sin θ, tan φ / l, 0)``,
``Z2 = e_4`` (:func:`liealg.models.car`).  With ``(u1, u2) = (a, b)`` held for ``Te = 1`` the
steering angle is linear, ``φ(t) = φ0 + b t``, the heading has a closed form

    θ(t) = θ0 + (a/l) ∫_0^t tan(φ0 + b τ) dτ = θ0 - (a/(l b)) (ln cos(φ0 + b t) - ln cos φ0),

and ``xc, yc`` are the quadratures ``a ∫ cos θ``, ``a ∫ sin θ``.  The path is defined while
``|φ| < π/2``.  Two implementations: mpmath (any precision, tanh-sinh quadrature) for residuals
and root polishing, and a numpy composite Gauss-Legendre one for fast exploration.

A held move is a straight segment in the plane of ``(σ, φ)``, ``σ`` the signed arclength
(``σ' = u1``); the state depends only on that polygon.  A *retracing* sequence (all
``(u1_j, u2_j)`` parallel, ``sum u = 0``) goes back and forth on one segment and returns to its
start whatever the car does on the way (:func:`is_retracing`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mpmath as mp
import numpy as np

__all__ = [
    "move_mp",
    "moves_mp",
    "heading_integral_mp",
    "theta_max_abs",
    "is_retracing",
    "moves_float",
    "heading_integral_float",
    "solve_three_moves_mp",
    "solve_three_moves_float",
]


# ---------------------------------------------------------------------------------------------
# mpmath: residuals at high precision
# ---------------------------------------------------------------------------------------------


def _logcos_ratio_mp(phi0, db):
    """``ln(cos(φ0 + δ)/cos φ0) = log1p(-2 sin²(δ/2) - sin δ tan φ0)``, without cancellation."""
    return mp.log1p(-2 * mp.sin(db / 2) ** 2 - mp.sin(db) * mp.tan(phi0))


def heading_integral_mp(phi0, b):
    """``∫_0^1 tan(φ0 + b t) dt`` (mpmath): ``-ln(cos(φ0+b)/cos φ0)/b``, ``tan φ0`` at ``b = 0``."""
    phi0, b = mp.mpf(phi0), mp.mpf(b)
    if b == 0:
        return mp.tan(phi0)
    return -_logcos_ratio_mp(phi0, b) / b


def _theta_mp(theta0, phi0, a, b, l, t):
    if b == 0:
        return theta0 + a * t * mp.tan(phi0) / l
    return theta0 - (a / (l * b)) * _logcos_ratio_mp(phi0, b * t)


def move_mp(state: Sequence, u1, u2, l=1) -> list:
    """State after holding ``(u1, u2)`` for one unit of time from ``state`` (mpmath numbers).

    Raises ``ValueError`` when ``φ`` reaches ``±π/2`` during the move (the model (7) is
    undefined there).

    Examples
    --------
    Straight ahead:

    >>> [float(c) for c in move_mp([0, 0, 0, 0], 2, 0)]
    [2.0, 0.0, 0.0, 0.0]
    """
    xc, yc, th, ph = (mp.mpf(c) for c in state)
    a, b, l = mp.mpf(u1), mp.mpf(u2), mp.mpf(l)
    if max(abs(ph), abs(ph + b)) >= mp.pi / 2:
        raise ValueError("the steering angle reaches ±π/2 during the move")
    if a == 0:
        return [xc, yc, th, ph + b]
    cx = mp.quad(lambda t: mp.cos(_theta_mp(th, ph, a, b, l, t)), [0, 1])
    sy = mp.quad(lambda t: mp.sin(_theta_mp(th, ph, a, b, l, t)), [0, 1])
    return [xc + a * cx, yc + a * sy, th + a * heading_integral_mp(ph, b) / l, ph + b]


def moves_mp(u1s: Sequence, u2s: Sequence, start: Sequence = (0, 0, 0, 0), l=1) -> list:
    """Final state of a held-control sequence (mpmath)."""
    state = [mp.mpf(c) for c in start]
    for a, b in zip(u1s, u2s):
        state = move_mp(state, a, b, l)
    return state


def theta_max_abs(u1s: Sequence, u2s: Sequence, start: Sequence = (0, 0, 0, 0), l=1) -> float:
    """``max_t |θ(t)|`` along the path, exactly located.

    In a move ``θ' = u1 tan φ / l`` vanishes only where ``φ = 0``, so the extremes of ``θ`` are
    at the move ends and at ``t = -φ0/b`` when it lies inside the move.

    Examples
    --------
    >>> round(theta_max_abs([1, -1], [0.5, -0.5]), 6) == round(float(heading_integral_mp(0, 0.5)), 6)
    True
    """
    th, ph = mp.mpf(start[2]), mp.mpf(start[3])
    best = abs(th)
    for a, b in zip(u1s, u2s):
        a, b = mp.mpf(a), mp.mpf(b)
        if b != 0 and 0 < -ph / b < 1:
            best = max(best, abs(_theta_mp(th, ph, a, b, mp.mpf(l), -ph / b)))
        th = th + a * heading_integral_mp(ph, b) / l
        ph = ph + b
        best = max(best, abs(th))
    return float(best)


def is_retracing(u1s: Sequence, u2s: Sequence, tol: float = 1e-9) -> bool:
    """Whether the moves are parallel in the ``(σ, φ)`` plane (relative tolerance ``tol``).

    Examples
    --------
    >>> is_retracing([1, -3, 2], [0.5, -1.5, 1.0]), is_retracing([1, -1, 0], [1, 0, -1])
    (True, False)
    """
    vecs = [(float(a), float(b)) for a, b in zip(u1s, u2s)]
    scale = max(1.0, max(math.hypot(a, b) for a, b in vecs))
    for i in range(len(vecs)):
        for j in range(i + 1, len(vecs)):
            (a1, b1), (a2, b2) = vecs[i], vecs[j]
            if abs(a1 * b2 - a2 * b1) > tol * scale * scale:
                return False
    return True


def solve_three_moves_mp(target: Sequence, u2s: Sequence, guess: Sequence, l=1, dps: int = 30):
    """Polish a 3-move solution with ``mp.findroot``: the ``u2`` fixed, ``u1`` solved.

    ``target = (xc, yc, θ, φ)`` from the origin; ``u2s = (b1, b2)`` (``b3 = φ_target - b1 - b2``);
    the heading equation is linear in ``u1``, so ``u1_3`` is eliminated and ``findroot`` solves
    the two position equations for ``(u1_1, u1_2)`` from ``guess``.

    Returns ``(u1s, u2s, residual)`` with ``residual`` the max-norm of ``final - target``
    recomputed from scratch at the working precision.
    """
    with mp.workdps(dps):
        xt, yt, tht, pht = (mp.mpf(c) for c in target)
        b1, b2 = mp.mpf(u2s[0]), mp.mpf(u2s[1])
        bs = [b1, b2, pht - b1 - b2]
        phis = [mp.mpf(0), b1, b1 + b2]
        T = [heading_integral_mp(phis[j], bs[j]) for j in range(3)]
        ll = mp.mpf(l)

        def third(a1, a2):
            return (ll * tht - a1 * T[0] - a2 * T[1]) / T[2]

        def F(a1, a2):
            end = moves_mp([a1, a2, third(a1, a2)], bs, l=l)
            return [end[0] - xt, end[1] - yt]

        a1, a2 = mp.findroot(F, (mp.mpf(guess[0]), mp.mpf(guess[1])), tol=mp.mpf(10) ** (-dps + 5))
        u1s = [a1, a2, third(a1, a2)]
        end = moves_mp(u1s, bs, l=l)
        residual = max(abs(e - t) for e, t in zip(end, [xt, yt, tht, pht]))
        return u1s, bs, residual


# ---------------------------------------------------------------------------------------------
# numpy: fast exploration
# ---------------------------------------------------------------------------------------------

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(24)
_PANELS = 6
_T = np.concatenate([(k + (_GL_NODES + 1) / 2) / _PANELS for k in range(_PANELS)])
_W = np.concatenate([_GL_WEIGHTS / (2 * _PANELS)] * _PANELS)


def _logcos_ratio(phi0, db):
    """Double-precision ``ln(cos(φ0 + δ)/cos φ0)`` (``δ`` may be a numpy array)."""
    return np.log1p(-2 * np.sin(db / 2) ** 2 - np.sin(db) * math.tan(phi0))


def heading_integral_float(phi0: float, b: float) -> float:
    """``∫_0^1 tan(φ0 + b t) dt`` in double precision (``tan φ0`` at ``b = 0``)."""
    if b == 0:
        return math.tan(phi0)
    return float(-_logcos_ratio(phi0, b) / b)


def moves_float(
    u1s: Sequence[float], u2s: Sequence[float], start: Sequence[float] = (0.0, 0.0, 0.0, 0.0), l: float = 1.0
):
    """Final state and ``max |θ|`` of a held-control sequence (composite Gauss-Legendre).

    Returns ``(state, theta_max)``, or ``(None, None)`` when ``|φ|`` reaches ``π/2``.
    """
    xc, yc, th, ph = (float(c) for c in start)
    tmax = abs(th)
    for a, b in zip(u1s, u2s):
        a, b = float(a), float(b)
        if max(abs(ph), abs(ph + b)) >= math.pi / 2:
            return None, None
        if b == 0:
            ths = th + a * _T * math.tan(ph) / l
        else:
            ths = th - (a / (l * b)) * _logcos_ratio(ph, b * _T)
        xc += a * float(np.dot(_W, np.cos(ths)))
        yc += a * float(np.dot(_W, np.sin(ths)))
        if abs(b) > 1e-12 and 0 < -ph / b < 1:
            t = -ph / b
            tmax = max(tmax, abs(th - (a / (l * b)) * float(_logcos_ratio(ph, b * t))))
        th = th + a * heading_integral_float(ph, b) / l
        ph = ph + b
        tmax = max(tmax, abs(th))
    return np.array([xc, yc, th, ph]), tmax


def solve_three_moves_float(target: Sequence[float], u2s: Sequence[float], guess: Sequence[float], l: float = 1.0):
    """Double-precision version of :func:`solve_three_moves_mp` (``scipy.optimize.fsolve``).

    Returns ``(u1s, u2s, residual, theta_max)`` or ``None`` when the solver does not converge.
    """
    from scipy.optimize import fsolve

    xt, yt, tht, pht = (float(c) for c in target)
    b1, b2 = float(u2s[0]), float(u2s[1])
    bs = [b1, b2, pht - b1 - b2]
    phis = [0.0, b1, b1 + b2]
    if max(abs(p) for p in phis + [pht]) >= math.pi / 2:
        return None
    T = [heading_integral_float(phis[j], bs[j]) for j in range(3)]
    if abs(T[2]) < 1e-12:
        return None

    def third(a1, a2):
        return (l * tht - a1 * T[0] - a2 * T[1]) / T[2]

    def F(p):
        end, _ = moves_float([p[0], p[1], third(p[0], p[1])], bs, l=l)
        if end is None:
            return [1e6, 1e6]
        return [end[0] - xt, end[1] - yt]

    sol, info, ier, _ = fsolve(F, list(guess), full_output=True, xtol=1e-13)
    if ier != 1:
        return None
    u1s = [float(sol[0]), float(sol[1]), float(third(*sol))]
    end, tmax = moves_float(u1s, bs, l=l)
    if end is None:
        return None
    residual = float(np.max(np.abs(end - np.array([xt, yt, tht, pht]))))
    return u1s, bs, residual, tmax
