"""Replaying held moves with an integrator independent of the one that chose them.

A witness or a closed loop reports moves and states; :func:`replay` integrates the fields along the
moves with ``scipy.integrate.solve_ivp`` (DOP853, adaptive, ``rtol = atol = 1e-13`` by default) from
the start, move by move, so that any reported state can be checked against it.  The right-hand
side is compiled by ``sympy.lambdify`` from the sympy fields (sympy objects, never text: the
command line's expressions are parsed by :mod:`verify.safe_expr` first).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from ..lie.fields import DriftlessSystem

__all__ = ["replay"]


def replay(
    system: DriftlessSystem,
    x0: Sequence[float] | np.ndarray,
    U,
    Te: float = 1.0,
    rtol: float = 1e-13,
    atol: float = 1e-13,
) -> dict:
    """States after each held move, by ``solve_ivp`` (DOP853) at tight tolerance.

    Parameters
    ----------
    system : DriftlessSystem
        The fields (no free symbol other than the coordinates).
    x0 : sequence of n floats
        The start.
    U : array_like, shape (N, m)
        Row ``j``: the inputs held during move ``j`` (length ``Te``).
    Te : float
        Duration of a move.
    rtol, atol : float
        Tolerances of ``solve_ivp``.

    Returns
    -------
    dict
        ``x``: array ``(N + 1, n)``, the start and the state after each move; ``method``: a
        one-line description; ``success``: whether every integration succeeded.

    Examples
    --------
    >>> from liealg.models import unicycle
    >>> got = replay(unicycle(), [0, 0, 0], [[1.0, 0.0], [0.0, 1.0]])
    >>> [round(float(c), 12) for c in got["x"][-1]]
    [1.0, 0.0, 1.0]
    """
    from scipy.integrate import solve_ivp

    coords = list(system.coords)
    u = [sp.Dummy(f"u_{i}", real=True) for i in range(1, system.inputs + 1)]  # never a coordinate's name
    rhs = sp.Matrix.hstack(*system.fields) * sp.Matrix(u)
    f = sp.lambdify([coords, list(u)], list(rhs), "math")
    U = np.asarray(U, dtype=float).reshape(-1, system.inputs)
    xs = [np.asarray(x0, dtype=float)]
    ok = True
    for move in U:
        sol = solve_ivp(
            lambda t, y, m=tuple(move): f(y, m), (0.0, float(Te)), xs[-1], method="DOP853", rtol=rtol, atol=atol
        )
        ok = ok and bool(sol.success)
        xs.append(sol.y[:, -1])
    return {"x": np.array(xs), "method": f"solve_ivp (DOP853, rtol = {rtol:g}, atol = {atol:g})", "success": ok}
