"""Checking a change of coordinates and feedback that claims to put a system in chained form.

Given a system ``z' = Σ u_i Z_i(z)``, new coordinates ``x = φ(z)`` and a feedback ``(v, w) = β(z, u)``,
the transformation is exact when ``dφ/dt`` along the system equals ``X1(x) v + X2(x) w`` identically.
Trigonometric identities are decided exactly by writing every angle through its half-angle
tangent, which turns both sides into rational functions over QQ (then ``cancel`` is a decision
procedure).  The singular set is where the map, the feedback or their inverses are undefined.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from ..lie.charts import angle_coordinates, to_sin_cos
from ..lie.fields import DriftlessSystem, jacobian

__all__ = ["half_angle_rational", "transformation_residual", "singular_factors"]


def half_angle_rational(expr: sp.Expr, angles: Sequence[sp.Symbol]) -> sp.Expr:
    """Rewrite ``expr`` as a rational function of ``t_a = tan(a/2)`` for each angle ``a`` (exactly).

    Examples
    --------
    >>> th = sp.Symbol("theta")
    >>> half_angle_rational(sp.sin(th) ** 2 + sp.cos(th) ** 2, [th])
    1
    """
    e = to_sin_cos(sp.sympify(expr))
    rep = {}
    for a in angles:
        t = sp.Dummy(f"t_{a.name}")  # never a name a user can type
        rep[sp.cos(a)] = (1 - t**2) / (1 + t**2)
        rep[sp.sin(a)] = 2 * t / (1 + t**2)
    return sp.cancel(sp.together(e.xreplace(rep)))


def transformation_residual(
    system: DriftlessSystem,
    phi: sp.Matrix,
    target: Sequence[sp.Matrix],
    feedback: Sequence[sp.Expr],
    inputs: Sequence[sp.Symbol],
) -> list:
    """Components of ``dφ/dt - Σ_k X_k(φ(z)) β_k(z, u)``, each as an exact rational function.

    Parameters
    ----------
    system : the original system ``z' = Σ u_i Z_i(z)`` with inputs ``inputs``.
    phi : the new coordinates ``x = φ(z)``.
    target : the new fields ``X_k(x)`` as functions of ``x`` (in the symbols ``x1..xn``).
    feedback : the new inputs ``β_k(z, u)``.

    Returns
    -------
    list of sympy expressions; all zero exactly when the transformation is exact.
    """
    z = system.coords
    zdot = sum((u * Z for u, Z in zip(inputs, system.fields)), sp.zeros(len(z), 1))
    xdot = jacobian(phi, z) * zdot
    xs = sp.symbols(f"x1:{len(phi) + 1}")  # the symbols of ``target`` (liealg.models.chained)
    on_x = {xs[i]: phi[i] for i in range(len(phi))}  # simultaneous: a coordinate named x2 is not substituted twice
    rhs = sum((sp.Matrix(X).xreplace(on_x) * b for X, b in zip(target, feedback)), sp.zeros(len(phi), 1))
    angles = sorted(
        angle_coordinates(system)
        | {
            a
            for a in z
            if any(e.has(sp.sin(a)) or e.has(sp.cos(a)) or e.has(sp.tan(a)) for e in list(phi) + list(feedback))
        },
        key=str,
    )
    return [half_angle_rational(xdot[i] - rhs[i], angles) for i in range(len(phi))]


def singular_factors(exprs: Sequence[sp.Expr], variables: Sequence[sp.Symbol]) -> list:
    """Irreducible factors of the denominators of ``exprs`` that involve ``variables``.

    Works on the expressions as written (sin/cos/tan form), so a factor such as ``cos(θ)`` names
    where the expression is undefined.
    """
    factors = set()
    for e in exprs:
        num, den = sp.fraction(sp.together(to_sin_cos(sp.sympify(e))))
        for f, _ in sp.factor_list(den)[1] if den.free_symbols else []:
            if f.free_symbols & set(variables):
                factors.add(f)
    return sorted(factors, key=str)
