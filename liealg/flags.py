"""The derived flag and the Lie flag of a two-input distribution, and the Murray-Sastry distributions.

For ``Δ = span{g1, g2}``: the **derived flag** ``Δ^(i+1) = Δ^(i) + [Δ^(i), Δ^(i)]`` and the **Lie
flag** ``E_(i+1) = E_i + [Δ, E_i]`` (Definition 1's filtration), generically (exact ranks over the
field of functions, :mod:`liealg.function_field`) and at a point; and, for normalised fields
``f1, f2``, the distributions ``span{f2, ad_f1 f2, ..., ad_f1^k f2}`` of Murray and Sastry's
construction.  :func:`liealg.chained_form.chained_form` decides the conversion from them.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Mapping

import sympy as sp
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from .fields import DriftlessSystem
from .filtration import _evaluate
from .function_field import ExactFunctions, _bracket, _tidy_vector
from .rational_chart import angle_coordinates

__all__ = ["Flag", "derived_flag", "lie_flag", "derived_flag_at", "murray_sastry"]


@dataclass(frozen=True)
class Flag:
    """Dimensions of a flag of distributions and an adapted basis."""

    dims: tuple
    """``dim`` of each member, from ``Δ`` on, up to where it became full or stationary."""
    words: tuple
    """Bracket words of the adapted basis (``"Z1"``, ``"[Z1,Z2]"``, ...)."""
    basis: tuple
    """The adapted basis as sympy column vectors (generic flags only; ``()`` at a point)."""
    point: dict | None = None
    """``None`` for the generic flag, else the point as given (``{coordinate: exact value}``, sympy)."""
    stopped: str = ""
    """``"full"``, ``"stationary"``, ``"drops at the point"``."""



class _GreedySpan:
    def __init__(self, ex: ExactFunctions, n: int):
        self.ex, self.n = ex, n
        self.vectors, self.words = [], []

    def add(self, v, word) -> bool:
        if len(self.vectors) >= self.n:
            return False
        if self.ex.rank(self.vectors + [v]) == len(self.vectors) + 1:
            self.vectors.append(v)
            self.words.append(word)
            return True
        return False


def derived_flag(system: DriftlessSystem, seed: int = 0) -> Flag:
    """Generic derived flag ``Δ^(i+1) = Δ^(i) + [Δ^(i), Δ^(i)]``: dimensions and an adapted basis.

    Over the field of functions ``Δ^(i)`` is spanned by a basis ``B_i``, and ``Δ^(i+1)`` by ``B_i``
    and the brackets of pairs of elements of ``B_i`` (Leibniz: ``[fX, gY] = fg[X, Y] + f(Xg)Y - g(Yf)X``).

    Examples
    --------
    >>> import sympy as sp
    >>> x, y, p, q, z = sp.symbols("x y p q z")
    >>> hc = DriftlessSystem((x, y, p, q, z), (sp.Matrix([1, p, q, 0, q**2]), sp.Matrix([0, 0, 0, 1, 0])))
    >>> derived_flag(hc).dims  # Hilbert-Cartan: not Goursat
    (2, 3, 5)
    """
    n = system.dimension
    ex = ExactFunctions(system.coords, angle_coordinates(system), seed)
    span = _GreedySpan(ex, n)
    for k, g in enumerate(system.fields, 1):
        span.add(_tidy_vector(g), f"Z{k}")
    dims = [len(span.vectors)]
    stopped = "full" if dims[-1] == n else ""
    while not stopped:
        current = list(zip(span.vectors, span.words))
        for (a, wa), (b, wb) in itertools.combinations(current, 2):
            span.add(_bracket(a, b, system.coords), f"[{wa},{wb}]")
        dims.append(len(span.vectors))
        stopped = "full" if dims[-1] == n else ("stationary" if dims[-1] == dims[-2] else "")
    if stopped == "stationary":
        dims.pop()
    return Flag(tuple(dims), tuple(span.words), tuple(span.vectors), None, stopped)


def lie_flag(system: DriftlessSystem, seed: int = 0) -> Flag:
    """Generic Lie flag ``E_(i+1) = E_i + [Δ, E_i]`` (Definition 1's filtration), with an adapted basis.

    The dimensions are those of :func:`~liealg.filtration.generic_filtration` (an independent
    implementation on the rational chart); this one keeps the basis as sympy vectors for the
    singular set.

    Examples
    --------
    >>> from liealg.models import car
    >>> lie_flag(car()).dims
    (2, 3, 4)
    """
    n = system.dimension
    ex = ExactFunctions(system.coords, angle_coordinates(system), seed)
    span = _GreedySpan(ex, n)
    gens = []
    for k, g in enumerate(system.fields, 1):
        g = _tidy_vector(g)
        gens.append((g, f"Z{k}"))
        span.add(g, f"Z{k}")
    newest = list(zip(span.vectors, span.words))
    dims = [len(span.vectors)]
    stopped = "full" if dims[-1] == n else ""
    while not stopped:
        added = []
        for b, wb in newest:
            for j, (g, wg) in enumerate(gens):
                if wb.startswith("Z") and j >= int(wb[1:]) - 1:
                    continue  # [Z_i, Z_j], i >= j: zero or a sign
                c = _bracket(g, b, system.coords)
                if span.add(c, f"[{wg},{wb}]"):
                    added.append((c, span.words[-1]))
        dims.append(len(span.vectors))
        stopped = "full" if dims[-1] == n else ("stationary" if not added else "")
        newest = added
    if stopped == "stationary":
        dims.pop()
    return Flag(tuple(dims), tuple(span.words), tuple(span.vectors), None, stopped)


def _exact_point(ex: ExactFunctions, point: Mapping):
    """The point as exact rationals in ``ex``'s variables (``t_a = tan(a/2)``), or ``None`` if not rational."""
    vals = []
    angle_of = dict(zip(ex.tsyms, ex.angles))
    for g in ex.gens:
        if g in angle_of:
            v = point.get(angle_of[g], 0)
            t = sp.simplify(sp.tan(sp.sympify(v) / 2))
        elif g in ex.angles:
            t = sp.Integer(0)  # an angle appears only inside trigonometric functions of the fields
        else:
            t = sp.sympify(point.get(g, 0))
        if not t.is_Rational:
            return None
        vals.append(QQ(int(t.p), int(t.q)))
    return tuple(vals)


def _rank_at(vectors, point, ex: ExactFunctions | None = None, exact_point=None) -> int:
    if not vectors:
        return 0
    if ex is not None and exact_point is not None:
        rows = [[_evaluate(ex.elem(e), exact_point) if ex.elem(e) else QQ(0) for e in v] for v in vectors]
        if any(x is None for row in rows for x in row):
            raise ValueError("a bracket is undefined at the point")
        return DomainMatrix(rows, (len(rows), len(rows[0])), QQ).rank()
    M = sp.Matrix([[sp.simplify(sp.sympify(e).subs(point)) for e in v] for v in vectors])
    if M.has(sp.zoo, sp.nan, sp.oo):
        raise ValueError("a bracket is undefined at the point")
    return M.rank(iszerofunc=lambda x: sp.simplify(x) == 0)


def derived_flag_at(system: DriftlessSystem, point: Mapping, generic: Flag) -> Flag:
    """The derived flag at a point (all coordinates given), exactly, as long as it is regular there.

    While ``dim Δ^(i)(p)`` equals the generic dimension, ``Δ^(i)`` is spanned near ``p`` by basis
    elements independent at ``p``, whose pairwise brackets then give ``Δ^(i+1)(p)``.  Where the
    dimension first drops the flag is singular at ``p`` and the computation stops
    (``stopped = "drops at the point"``).  Values are exact: rational arithmetic when every angle
    has a rational half-angle tangent, else sympy's simplification of the exact values.
    """
    coords = system.coords
    ex = ExactFunctions(coords, angle_coordinates(system))
    xp = _exact_point(ex, point)
    chosen, words = [], []
    candidates = [(_tidy_vector(g), f"Z{k}") for k, g in enumerate(system.fields, 1)]
    dims = []
    for level, target in enumerate(generic.dims):
        for v, w in candidates:
            if len(chosen) < target and _rank_at(chosen + [v], point, ex, xp) == len(chosen) + 1:
                chosen.append(v)
                words.append(w)
        dims.append(len(chosen))
        if len(chosen) < target:
            return Flag(tuple(dims), tuple(words), (), dict(point), "drops at the point")
        basis = list(zip(chosen, words))
        candidates = [(_bracket(a, b, coords), f"[{wa},{wb}]") for (a, wa), (b, wb) in itertools.combinations(basis, 2)]
    return Flag(tuple(dims), tuple(words), (), dict(point), generic.stopped)


def _names(point):
    """A point with its names and values as strings (for the messages of the test)."""
    return {str(k): str(v) for k, v in point.items()} if point is not None else None


# --- the Murray-Sastry distributions -------------------------------------------------------------


def _kvec(ex: ExactFunctions, v) -> tuple:
    return tuple(ex.elem(e) for e in v)


def _kbracket(ex: ExactFunctions, X, Y) -> tuple:
    """``[X, Y] = DY X - DX Y`` on tuples of elements of ``K`` (components in the original coordinates)."""
    n = len(X)
    out = []
    for i in range(n):
        acc = ex.K.zero
        for j, c in enumerate(ex.coords[:n]):
            if X[j] and Y[i]:
                acc += ex.d(Y[i], c) * X[j]
            if Y[j] and X[i]:
                acc -= ex.d(X[i], c) * Y[j]
        out.append(acc)
    return tuple(out)


def _klie(ex: ExactFunctions, h, Y) -> object:
    """``L_Y h`` in ``K`` for an expression ``h`` and a field ``Y`` given in ``K``."""
    f = ex.elem(h)
    return sum((ex.d(f, c) * y for c, y in zip(ex.coords, Y) if y), ex.K.zero)


def murray_sastry(f1, f2, coords, ex: ExactFunctions) -> dict:
    """Dimensions and involutivity of ``D_k = span{f2, ad_f1 f2, ..., ad_f1^k f2}``, ``k = 0..n-2``.

    Computed in ``K`` (the derivative along an angle ``a`` is ``(1 + t_a²)/2 · d/dt_a``).  Returns
    ``{"ad": [f2, ad f2, ...] (tuples over K), "dims": [dim D_k], "full": rank of {f1} ∪ D_(n-2),
    "involutive": [bool per k], "failing": {k: "[ad^i,ad^j]"}}``.
    """
    n = len(coords)
    F1 = _kvec(ex, f1)
    ad = [_kvec(ex, f2)]
    for _ in range(1, n - 1):
        ad.append(_kbracket(ex, F1, ad[-1]))
    dims = [ex.rank_rows(ad[: k + 1]) for k in range(n - 1)]
    full = ex.rank_rows([F1] + ad)
    involutive, failing = [], {}
    for k in range(n - 1):
        ok = True
        if dims[k] == k + 1:
            for i, j in itertools.combinations(range(k + 1), 2):
                if ex.rank_rows(ad[: k + 1] + [_kbracket(ex, ad[i], ad[j])]) > k + 1:
                    ok = False
                    failing[k] = f"[ad^{i} f2, ad^{j} f2]"
                    break
        else:
            ok = None
        involutive.append(ok)
    return {"ad": ad, "dims": dims, "full": full, "involutive": involutive, "failing": failing}

