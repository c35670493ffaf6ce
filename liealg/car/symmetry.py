"""Exact facts about the car (7) used by Remark 3: two symmetries, and the feedback (8) along held moves.

- Reflection ``R(xc, yc, θ, φ) = (xc, -yc, -θ, -φ)`` with ``u2 -> -u2`` maps solutions of (7) to
  solutions: a lateral motion by ``d`` becomes one by ``-d`` with the same ``max |θ|``.
- Scaling ``S(xc, yc, θ, φ) = (xc/l, yc/l, θ, φ)`` with ``u1 -> u1/l`` maps the car of wheelbase
  ``l`` to the car of wheelbase 1: a motion by ``d`` for ``l = 1`` is one by ``l d`` for wheelbase ``l``.
- Along a held ``(u1, u2)`` move, the chained inputs ``(v, w)`` of the feedback (8) are not
  constant (:func:`feedback_rates_along_held_move`); along a held ``(v, w)`` move of (9), ``u1`` is
  not constant (:func:`speed_rate_along_held_chained_move`).

All checks are symbolic identities (``sympy.simplify`` of a difference to 0).
"""

from __future__ import annotations

import sympy as sp

from ..models import car, car_chained_feedback

__all__ = [
    "pushforward_identity",
    "reflection_symmetry",
    "wheelbase_scaling",
    "feedback_rates_along_held_move",
    "speed_rate_along_held_chained_move",
]


def pushforward_identity(l, phi_map, u1_new, u2_new, l_new) -> bool:
    """Whether ``DΦ · (u1 Z1 + u2 Z2)(z) = (u1' Z1 + u2' Z2)(Φ(z))`` identically (car (7)).

    ``phi_map`` maps the coordinate tuple to the image tuple; ``u1_new``, ``u2_new`` are
    expressions in the symbols ``u1, u2`` (and ``l``); ``Z1`` on the right uses wheelbase ``l_new``.
    """
    system = car(l)
    z = sp.Matrix(system.coords)
    u1, u2 = sp.symbols("u1 u2", real=True)
    image = sp.Matrix(phi_map(tuple(z)))
    lhs = image.jacobian(z) * (system.fields[0] * u1 + system.fields[1] * u2)
    target = car(l_new)
    subs = dict(zip(target.coords, image))
    rhs = (target.fields[0] * u1_new(u1, u2) + target.fields[1] * u2_new(u1, u2)).subs(subs, simultaneous=True)
    return all(sp.simplify(e) == 0 for e in (lhs - rhs))


def reflection_symmetry() -> bool:
    """``(xc, yc, θ, φ) -> (xc, -yc, -θ, -φ)``, ``(u1, u2) -> (u1, -u2)`` maps (7) to (7) (``l = 1``).

    Examples
    --------
    >>> reflection_symmetry()
    True
    """
    return pushforward_identity(1, lambda z: (z[0], -z[1], -z[2], -z[3]), lambda a, b: a, lambda a, b: -b, 1)


def wheelbase_scaling() -> bool:
    """``(xc, yc, θ, φ) -> (xc/l, yc/l, θ, φ)``, ``u1 -> u1/l`` maps (7) with wheelbase ``l`` to ``l = 1``.

    Examples
    --------
    >>> wheelbase_scaling()
    True
    """
    l = sp.Symbol("l", positive=True)
    return pushforward_identity(l, lambda z: (z[0] / l, z[1] / l, z[2], z[3]), lambda a, b: a / l, lambda a, b: b, 1)


def feedback_rates_along_held_move(l=1) -> dict:
    """Time derivatives of the chained inputs ``(v, w)`` of (8) along (7) with ``(u1, u2)`` held.

    Returns ``{"dv_dt": expr, "dv_dt_closed_form_holds": bool, "dw_dt": expr, "coords": ..., "inputs": ...}``;
    the closed form is ``dv/dt = -u1² sin θ tan φ / l``.
    """
    system = car(l)
    z = sp.Matrix(system.coords)
    (v, w), (u1, u2) = car_chained_feedback(l)
    f = system.fields[0] * u1 + system.fields[1] * u2
    dv = (sp.Matrix([v]).jacobian(z) * f)[0]
    dw = (sp.Matrix([w]).jacobian(z) * f)[0]
    th, ph = system.coords[2], system.coords[3]
    closed = sp.simplify(dv - (-(u1**2) * sp.sin(th) * sp.tan(ph) / l)) == 0
    return {
        "dv_dt": sp.simplify(dv),
        "dv_dt_closed_form_holds": closed,
        "dw_dt": dw,
        "coords": system.coords,
        "inputs": (u1, u2),
    }


def speed_rate_along_held_chained_move() -> dict:
    """Along (9) with ``(v, w)`` held, ``u1 = v sqrt(1 + x3²)`` (from (8), ``x3 = tan θ``) has
    ``du1/dt = v² x2 x3 / sqrt(1 + x3²)``.

    Returns ``{"du1_dt": expr, "closed_form_holds": bool}``.
    """
    x1, x2, x3, x4, v, w = sp.symbols("x1 x2 x3 x4 v w", real=True)
    u1 = v * sp.sqrt(1 + x3**2)
    field = sp.Matrix([v, w, x2 * v, x3 * v])
    du1 = (sp.Matrix([u1]).jacobian(sp.Matrix([x1, x2, x3, x4])) * field)[0]
    closed = sp.simplify(du1 - v**2 * x2 * x3 / sp.sqrt(1 + x3**2)) == 0
    return {"du1_dt": du1, "closed_form_holds": closed}
