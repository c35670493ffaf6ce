"""The targets of a horizon profile: the (2,n) chained system recognised, and the top layer of the filtration.

The default targets from a point ``z0`` are the points ``exp(s Y)(z0)`` reached along the flow, for
a time ``s`` (1 by default), of the top-layer bracket fields ``Y``: the brackets of the last level
``p`` where ``dim g_k(z0)`` grows whose values at ``z0`` are independent of ``g_{p-1}(z0)`` (and of
each other), in the order of the filtration.  They are what a control horizon reaches last, and
they do not depend on the coordinates: a bracket is a vector field, its flow a map of the state
space, so a system in disguise ``z = psi(x)`` has the targets ``psi(exp(s Y)(x0))``
(:func:`top_layer_targets`).  The flow is exact when the Lie series ``sum_k s^k/k! L_Y^k(z)(z0)``
terminates (tried for polynomial ``Y``: every polynomial flow, e.g. a constant or triangular nilpotent ``Y``; and
for any ``Y`` whose components do not depend on the coordinates it moves, as the unicycle's and the
car's, where it ends at order 2), else
integrated by ``solve_ivp`` (DOP853, ``rtol = atol = 1e-13``, checked against ``1e-11``) and rounded
to 13 significant digits.

:func:`top_layer_directions` (directions orthogonal to ``g_{p-1}(z0)``) depends on the coordinates;
it is kept for the record, the profile no longer uses it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from ..flows.held import dummy_cse
from ..lie.fields import DriftlessSystem, bracket
from ..lie.filtration import filtration_at
from ..models import chained

__all__ = [
    "as_chained",
    "top_layer_directions",
    "top_layer_fields",
    "bracket_flow",
    "top_layer_targets",
    "default_targets",
]


def as_chained(system: DriftlessSystem) -> int | None:
    """``n`` when the fields are exactly those of the (2,n) chained system (6) in the given coordinates.

    Examples
    --------
    >>> from liealg.models import chained
    >>> as_chained(chained(5))
    5
    """
    n = system.dimension
    if system.inputs != 2 or n < 2:
        return None
    ref = chained(n)
    sub = dict(zip(ref.coords, system.coords))
    for Z, R in zip(system.fields, ref.fields):
        if any(sp.expand(a - b.subs(sub)) != 0 for a, b in zip(Z, R)):
            return None
    return n


def _parse_word(word: str, fields: Sequence, coords) -> sp.Matrix:
    if word.startswith("Z"):
        return fields[int(word[1:]) - 1]
    inner = word[1:-1]
    head, rest = inner.split(",", 1)
    return bracket(fields[int(head[1:]) - 1], _parse_word(rest, fields, coords), coords)


def top_layer_directions(system: DriftlessSystem, point: dict, seed: int = 0):
    """Directions of the top layer ``g_p(z0)`` minus ``g_{p-1}(z0)`` and the filtration at the point.

    The directions are a basis of the orthogonal complement of ``g_{p-1}(z0)`` in ``g_p(z0)``
    (exact), each scaled so that its largest component is 1 (a coordinate axis ``e_k`` when
    the complement is one).  Returns ``(directions, filtration)``.

    Examples
    --------
    >>> from liealg.models import car
    >>> sysc = car()
    >>> dirs, filt = top_layer_directions(sysc, {c: 0 for c in sysc.coords})
    >>> dirs, filt.growth
    ([[0, 1, 0, 0]], (2, 3, 4))
    """
    filt = filtration_at(system, point, seed=seed)
    dims = list(filt.dims)
    top = max((k for k in range(1, len(dims)) if dims[k] > dims[k - 1]), default=0)
    level = top + 1  # 1-based level of the last increase
    coords = system.coords
    subs = {c: point[c] for c in coords}
    lower, upper = [], []
    for word, lv in filt.brackets:
        vec = [sp.nsimplify(sp.simplify(e.subs(subs))) for e in _parse_word(word, system.fields, coords)]
        if lv < level:
            lower.append(vec)
        if lv <= level:
            upper.append(vec)
    n = len(coords)
    L = sp.Matrix(lower) if lower else sp.zeros(0, n)
    U = sp.Matrix(upper)
    # complement of span(L) inside span(U): vectors of span(U) orthogonal to span(L)
    basis_u = U.T.columnspace()
    if L.rows:
        perp = L.nullspace()  # vectors orthogonal to every row of L
        P = sp.Matrix.hstack(*perp) if perp else sp.zeros(n, 0)
    else:
        P = sp.eye(n)
    Bu = sp.Matrix.hstack(*basis_u)
    # x in span(Bu) with x orthogonal to L: Bu c, L Bu c = 0
    if L.rows:
        coeffs = (L * Bu).nullspace()
    else:
        coeffs = [sp.eye(Bu.cols)[:, i] for i in range(Bu.cols)]
    dirs = []
    for c in coeffs:
        v = Bu * c
        v = [sp.nsimplify(sp.simplify(e)) for e in v]
        big = max(v, key=lambda e: abs(float(e)))
        dirs.append([sp.nsimplify(sp.simplify(e / big)) for e in v])
    del P
    return dirs, filt


def _value_at(expr, subs):
    return sp.nsimplify(sp.simplify(sp.sympify(expr).subs(subs)))


def top_layer_fields(system: DriftlessSystem, point: dict, seed: int = 0):
    """The top-layer bracket fields at a point: ``([(word, Y)], filtration)``.

    The words of the filtration at the point (:func:`liealg.lie.filtration.filtration_at`) of the last
    level ``p`` where the dimension grows, in the filtration's order, each kept when its value at
    the point is independent of ``g_{p-1}(z0)`` and of the words kept before: as many fields as
    ``dim g_p(z0) - dim g_{p-1}(z0)``.  The choice uses only values of brackets at the point, so it is
    the same in any coordinates.

    Examples
    --------
    >>> from liealg.models import chained
    >>> sys4 = chained(4)
    >>> [(w, list(Y)) for w, Y in top_layer_fields(sys4, {c: 0 for c in sys4.coords})[0]]
    [('[Z1,[Z1,Z2]]', [0, 0, 0, 1])]
    """
    filt = filtration_at(system, point, seed=seed)
    dims = list(filt.dims)
    top = max((k for k in range(1, len(dims)) if dims[k] > dims[k - 1]), default=0)
    level = top + 1
    coords = system.coords
    subs = {c: point[c] for c in coords}
    lower: list = []
    chosen: list = []
    for word, lv in filt.brackets:
        if lv > level:
            continue
        Y = _parse_word(word, system.fields, coords)
        vec = [_value_at(e, subs) for e in Y]
        if lv < level:
            lower.append(vec)
            continue
        rows = lower + [v for _, _, v in chosen]
        if sp.Matrix(rows + [vec]).rank() > (sp.Matrix(rows).rank() if rows else 0):
            chosen.append((word, Y, vec))
    return [(word, Y) for word, Y, _ in chosen], filt


def _is_zero(expr) -> bool:
    """Proved zero (sympy's ``expand`` gives 0); ``False`` when not proved."""
    expr = sp.sympify(expr)
    return expr == 0 or sp.expand(expr) == 0


def _decimal(value: float, scale: float = 1.0, digits: int = 13):
    """A float to ``digits`` significant digits (0 under ``10^-digits scale``), as a sympy number printed so."""
    v = float(value)
    if abs(v) < 10.0**-digits * max(1.0, scale):
        return sp.Integer(0)
    text = f"{v:.{digits}g}"
    if "e" not in text and float(text) == int(float(text)):
        return sp.Integer(int(float(text)))
    mantissa = text.split("e")[0].replace("-", "").replace(".", "").lstrip("0")
    return sp.Float(text, len(mantissa))


def bracket_flow(Y: sp.Matrix, coords, point: dict, s=1, max_order: int | None = None, max_ops: int = 2000):
    """``exp(s Y)(z0)`` for a vector field ``Y``: exact when its Lie series terminates, else by ``solve_ivp``.

    The Lie series ``z0 + sum_{k >= 1} s^k/k! (L_Y^k z)(z0)`` is exact when ``L_Y^K z`` is proved zero
    (``expand``) for some ``K <= max_order`` (default ``2 n + 2``) before the terms grow past
    ``max_ops`` operations.  Otherwise ``z' = Y(z)`` is integrated from ``z0`` for the time ``s`` by
    ``solve_ivp`` (DOP853, ``rtol = atol = 1e-13``; the difference from ``1e-11`` is stated as the
    error estimate) and rounded to 13 significant digits (components under ``1e-13`` times the largest: 0).

    Returns
    -------
    (list, dict)
        The point (exact sympy numbers; decimals for an integrated flow) and how it was computed
        (``{"flow": "exact"|"numerical", "method", ...}``).

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y")
    >>> bracket_flow(sp.Matrix([1, x]), (x, y), {x: 0, y: 0}, 2)
    ([2, 2], {'flow': 'exact', 'method': 'Lie series, L_Y^3 z = 0: a polynomial of degree 2 in s'})
    """
    coords = tuple(coords)
    n = len(coords)
    s = sp.nsimplify(s)
    subs = {c: point[c] for c in coords}
    z0 = [sp.sympify(point[c]) for c in coords]
    max_order = 2 * n + 2 if max_order is None else max_order
    moved = {c for c, e in zip(coords, Y) if not _is_zero(e)}
    polynomial = all(sp.sympify(e).is_polynomial(*coords) for e in Y)
    if moved & set().union(*(sp.sympify(e).free_symbols for e in Y)) and not polynomial:
        return _integrate(Y, coords, z0, float(s))  # a series of non-polynomial terms: seldom terminates
    term = sp.Matrix(coords)
    terms: list = []
    for k in range(1, max_order + 1):
        term = (term.jacobian(coords) * Y).applyfunc(sp.expand if polynomial else (lambda e: e))
        if all(_is_zero(e) for e in term):
            total = list(z0)
            for j, t in enumerate(terms, 1):
                total = [a + s**j / sp.factorial(j) * _value_at(e, subs) for a, e in zip(total, t)]
            value = [sp.nsimplify(sp.simplify(v)) for v in total]
            return value, {"flow": "exact", "method": f"Lie series, L_Y^{k} z = 0: a polynomial of degree {k - 1} in s"}
        if sum(sp.count_ops(e) for e in term) > max_ops:
            break
        terms.append(term)
    return _integrate(Y, coords, z0, float(s))


def _integrate(Y, coords, z0, s: float):
    from scipy.integrate import solve_ivp

    f = sp.lambdify([list(coords)], list(Y), "math", cse=dummy_cse)  # no temporary named like a coordinate
    start = np.array([float(sp.N(c)) for c in z0])

    def rhs(t, y):
        return f(y)

    ends = []
    for tol in (1e-13, 1e-11):
        with np.errstate(all="ignore"):
            sol = solve_ivp(rhs, (0.0, s), start, method="DOP853", rtol=tol, atol=tol)
        if not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
            raise ValueError(f"the flow of the bracket field leaves its domain before time {s:g}")
        ends.append(sol.y[:, -1])
    error = float(np.max(np.abs(ends[0] - ends[1])))
    scale = float(np.max(np.abs(ends[0])))
    return [_decimal(v, scale) for v in ends[0]], {
        "flow": "numerical",
        "method": "solve_ivp (DOP853, rtol = atol = 1e-13), to 13 significant digits",
        "error_estimate": float(f"{error:.3g}"),
        "error_estimate_method": "difference from rtol = atol = 1e-11",
    }


def top_layer_targets(system: DriftlessSystem, point: dict, seed: int = 0, s=1):
    """The default targets ``exp(s Y)(z0)`` for the top-layer bracket fields ``Y`` (:func:`top_layer_fields`).

    Returns ``(targets, sources, filtration)``: the targets (lists of exact sympy numbers), and per
    target ``{"kind": "top-layer bracket flow", "bracket", "s", "flow", "method", ...}``.

    Examples
    --------
    >>> from liealg.models import unicycle
    >>> uni = unicycle()
    >>> targets, sources, _ = top_layer_targets(uni, {c: 0 for c in uni.coords})
    >>> targets, sources[0]["bracket"], sources[0]["flow"]
    ([[0, -1, 0]], '[Z1,Z2]', 'exact')
    """
    fields, filt = top_layer_fields(system, point, seed)
    targets, sources = [], []
    for word, Y in fields:
        value, how = bracket_flow(Y, system.coords, point, s)
        targets.append(value)
        sources.append(
            {
                "kind": "top-layer bracket flow",
                "bracket": word,
                "s": str(sp.nsimplify(s)),
                "level": max(lv for w, lv in filt.brackets if w == word),
                **how,
            }
        )
    return targets, sources, filt


def default_targets(system: DriftlessSystem, point: dict, seed: int = 0, s=1):
    """The default targets ``exp(s Y)(z0)`` and the filtration (see :func:`top_layer_targets`)."""
    targets, _, filt = top_layer_targets(system, point, seed, s)
    return targets, filt
