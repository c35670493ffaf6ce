"""The targets of a horizon profile: the (2,n) chained system recognised, and the top layer of the filtration.

The default targets from a point ``z0`` are ``z0 + d`` for the directions ``d`` of ``g_p(z0)`` not in
``g_{p-1}(z0)``: the directions a control horizon reaches last.
"""
from __future__ import annotations

from typing import Sequence

import sympy as sp

from .fields import DriftlessSystem, bracket
from .filtration import filtration_at
from .models import chained

__all__ = ["as_chained", "top_layer_directions", "default_targets"]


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


def default_targets(system: DriftlessSystem, point: dict, seed: int = 0):
    """The targets ``z0 + d`` for each top-layer direction ``d`` (see :func:`top_layer_directions`)."""
    dirs, filt = top_layer_directions(system, point, seed)
    z0 = [point[c] for c in system.coords]
    return [[sp.nsimplify(a + b) for a, b in zip(z0, d)] for d in dirs], filt
