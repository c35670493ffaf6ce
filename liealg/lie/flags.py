"""The derived flag and the Lie flag of a two-input distribution, and the Murray-Sastry distributions.

For ``Δ = span{g1, g2}``: the **derived flag** ``Δ^(i+1) = Δ^(i) + [Δ^(i), Δ^(i)]`` and the **Lie
flag** ``E_(i+1) = E_i + [Δ, E_i]`` (Definition 1's filtration), generically (exact ranks over the
field of functions, :mod:`liealg.lie.function_field`) and at a point; and, for normalised fields
``f1, f2``, the distributions ``span{f2, ad_f1 f2, ..., ad_f1^k f2}`` of Murray and Sastry's
construction.  :func:`liealg.chained_form.equivalence.chained_form` decides the conversion from them.

Every vector here is a tuple over the field ``K`` of a :class:`~liealg.lie.function_field.FunctionField`;
:attr:`Flag.basis` gives the readable sympy columns on demand.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from dataclasses import field as _field

import flint
import sympy as sp

from .fields import DriftlessSystem
from .function_field import FunctionField

__all__ = ["Flag", "system_field", "derived_flag", "lie_flag", "derived_flag_at", "murray_sastry", "flag_generators"]


@dataclass(frozen=True)
class Flag:
    """Dimensions of a flag of distributions and an adapted basis."""

    dims: tuple
    """``dim`` of each member, from ``Δ`` on, up to where it became full or stationary."""
    words: tuple
    """Bracket words of the adapted basis (``"Z1"``, ``"[Z1,Z2]"``, ...)."""
    vectors: tuple = ()
    """The adapted basis over the field of functions (generic flags only; ``()`` at a point)."""
    point: dict | None = None
    """``None`` for the generic flag, else the point as given (``{coordinate: exact value}``, sympy)."""
    stopped: str = ""
    """``"full"``, ``"stationary"``, ``"drops at the point"``."""
    function_field: FunctionField | None = _field(default=None, compare=False, repr=False)
    """The field of functions the vectors live in."""

    @property
    def basis(self) -> tuple:
        """The adapted basis as readable sympy columns (``()`` at a point)."""
        if self.function_field is None:
            return ()
        return tuple(sp.Matrix([self.function_field.to_trig(e) for e in v]) for v in self.vectors)


def system_field(system: DriftlessSystem, seed: int = 0, extra=()) -> FunctionField:
    """The :class:`~liealg.lie.function_field.FunctionField` of a system's coordinates and fields."""
    return FunctionField.for_exprs(system.coords, [e for g in system.fields for e in g], extra=extra, seed=seed)


def _fields(system: DriftlessSystem, F: FunctionField) -> list:
    return [F.vector(g) for g in system.fields]


class _GreedySpan:
    """An adapted basis grown one vector at a time, each addition decided exactly (:class:`.function_field.Echelon`)."""

    def __init__(self, F: FunctionField, n: int):
        self.F, self.n = F, n
        self.echelon = F.echelon()
        self.vectors: list = []
        self.words: list = []

    def add(self, v, word) -> bool:
        if len(self.vectors) >= self.n or not any(v):
            return False
        if self.echelon.add(v):
            self.vectors.append(v)
            self.words.append(word)
            return True
        return False


def derived_flag(system: DriftlessSystem, seed: int = 0, F: FunctionField | None = None) -> Flag:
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
    F = F or system_field(system, seed)
    span = _GreedySpan(F, n)
    for k, g in enumerate(_fields(system, F), 1):
        span.add(g, f"Z{k}")
    dims = [len(span.vectors)]
    stopped = "full" if dims[-1] == n else ""
    while not stopped:
        current = list(zip(span.vectors, span.words))
        for (a, wa), (b, wb) in itertools.combinations(current, 2):
            span.add(F.bracket(a, b), f"[{wa},{wb}]")
        dims.append(len(span.vectors))
        stopped = "full" if dims[-1] == n else ("stationary" if dims[-1] == dims[-2] else "")
    if stopped == "stationary":
        dims.pop()
    return Flag(tuple(dims), tuple(span.words), tuple(span.vectors), None, stopped, F)


def lie_flag(system: DriftlessSystem, seed: int = 0, F: FunctionField | None = None) -> Flag:
    """Generic Lie flag ``E_(i+1) = E_i + [Δ, E_i]`` (Definition 1's filtration), with an adapted basis.

    The dimensions are those of :func:`~liealg.lie.filtration.generic_filtration` (an independent
    implementation on the rational chart); this one keeps the basis for the singular set.

    Examples
    --------
    >>> from liealg.models import car
    >>> lie_flag(car()).dims
    (2, 3, 4)
    """
    n = system.dimension
    F = F or system_field(system, seed)
    span = _GreedySpan(F, n)
    gens = []
    for k, g in enumerate(_fields(system, F), 1):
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
                c = F.bracket(g, b)
                if span.add(c, f"[{wg},{wb}]"):
                    added.append((c, span.words[-1]))
        dims.append(len(span.vectors))
        stopped = "full" if dims[-1] == n else ("stationary" if not added else "")
        newest = added
    if stopped == "stationary":
        dims.pop()
    return Flag(tuple(dims), tuple(span.words), tuple(span.vectors), None, stopped, F)


def flag_generators(system: DriftlessSystem, kind: str, level: int, F: FunctionField) -> list:
    """``(word, vector)`` generating the module of a flag's member (not only over the functions).

    ``kind = "lie"``: ``E_level`` is generated by the brackets of length ``<= level + 1`` of ``g1, g2``,
    and by Jacobi's identity by the Lyndon brackets among them (constant combinations give the
    others); ``kind = "derived"``: ``Δ^(level)`` is generated by ``W_0 = {g1, g2}``,
    ``W_(i+1) = W_i ∪ {[a, b] : a, b ∈ W_i}``, reduced to words independent in the free Lie algebra
    (again the others are constant combinations).  At a point, a member's dimension is the rank of
    the values of its generators there.
    """
    g = _fields(system, F)
    if kind == "lie":
        words = _lyndon(level + 1)
    elif kind == "derived":
        words = _derived_words(level)
    else:
        raise ValueError(f"kind must be 'lie' or 'derived', got {kind!r}")
    cache: dict = {}

    def value(word):
        if word not in cache:
            if isinstance(word, int):
                cache[word] = g[word]
            else:
                cache[word] = F.bracket(value(word[0]), value(word[1]))
        return cache[word]

    return [(_word_name(w), value(w)) for w in words]


def _word_name(w) -> str:
    return f"Z{w + 1}" if isinstance(w, int) else f"[{_word_name(w[0])},{_word_name(w[1])}]"


def _lyndon(length: int) -> list:
    """Standard bracketings of the Lyndon words on {0, 1} of length ``<= length`` (a Hall basis)."""
    words = []
    w = [0]
    out = []
    # Duval's generation of Lyndon words up to a length
    while w:
        if len(w) <= length:
            words.append(tuple(w))
        m = len(w)
        w = [w[i % m] for i in range(length)]
        while w and w[-1] == 1:
            w.pop()
        if w:
            w[-1] += 1
    for word in sorted(words, key=lambda x: (len(x), x)):
        out.append(_standard_bracket(word))
    return out


def _standard_bracket(word: tuple):
    if len(word) == 1:
        return word[0]
    # split at the longest proper Lyndon suffix
    for i in range(1, len(word)):
        right = word[i:]
        if _is_lyndon(right):
            return (_standard_bracket(word[:i]), _standard_bracket(right))
    raise AssertionError("a Lyndon word of length > 1 has a Lyndon suffix")


def _is_lyndon(w: tuple) -> bool:
    return all(w < w[i:] + w[:i] for i in range(1, len(w)))


def _derived_words(level: int) -> list:
    """Bracket words generating ``Δ^(level)``, pruned to those independent in the free Lie algebra
    (tested on exact random nilpotent matrices: two random strictly upper triangular integer matrices
    of size 12 give a faithful enough picture of the free Lie algebra in low degrees; a pruned word is
    checked to be a rational combination of the kept ones there)."""
    W = [0, 1]
    for _ in range(level):
        new = list(W)
        for a, b in itertools.combinations(W, 2):
            new.append((a, b))
        W = _prune_free(new)
    return W


def _prune_free(words: list) -> list:
    """Words independent as elements of the free Lie algebra on two letters (graded by length)."""
    # coordinates in the free associative algebra: expand brackets into noncommutative polynomials
    kept, rows = [], []
    for w in words:
        poly = _expand(w)
        if not poly:
            continue
        keys = sorted(set(k for r in rows + [poly] for k in r))
        M = [[r.get(k, 0) for k in keys] for r in rows + [poly]]
        if _rank_int(M) == len(rows) + 1:
            kept.append(w)
            rows.append(poly)
    return kept


def _expand(w) -> dict:
    if isinstance(w, int):
        return {(w,): 1}
    a, b = _expand(w[0]), _expand(w[1])
    out: dict = {}
    for ka, va in a.items():
        for kb, vb in b.items():
            out[ka + kb] = out.get(ka + kb, 0) + va * vb
            out[kb + ka] = out.get(kb + ka, 0) - va * vb
    return {k: v for k, v in out.items() if v}


def _rank_int(M: list) -> int:
    if not M:
        return 0
    return flint.fmpq_mat(M).rank()


def _rank_at(F: FunctionField, vectors, point: Mapping) -> int:
    """Exact rank of the values of ``vectors`` (over ``K``) at a point of the coordinates."""
    if not vectors:
        return 0
    cp = F.chart_point(point)
    rows = []
    for v in vectors:
        row = []
        for e in v:
            val = e.evaluate(cp) if (cp is not None and e) else (flint.fmpq(0) if not e else None)
            if val is None:
                val = F.value_at(e, point)
                if val is None:
                    raise ValueError("a bracket is undefined at the point")
                row.append(sp.sympify(val))
            else:
                row.append(sp.Rational(int(val.p), int(val.q)))
        rows.append(row)
    M = sp.Matrix(rows)
    if all(x.is_Rational for x in M):
        return flint.fmpq_mat([[flint.fmpq(int(x.p), int(x.q)) for x in r] for r in rows]).rank()
    return M.rank(iszerofunc=lambda x: sp.simplify(x) == 0)


def derived_flag_at(system: DriftlessSystem, point: Mapping, generic: Flag) -> Flag:
    """The derived flag at a point (all coordinates given), exactly, as long as it is regular there.

    While ``dim Δ^(i)(p)`` equals the generic dimension, ``Δ^(i)`` is spanned near ``p`` by basis
    elements independent at ``p``, whose pairwise brackets then give ``Δ^(i+1)(p)``.  Where the
    dimension first drops the flag is singular at ``p`` and the computation stops
    (``stopped = "drops at the point"``).  Values are exact.
    """
    F = generic.function_field or system_field(system)
    chosen, words = [], []
    candidates = [(g, f"Z{k}") for k, g in enumerate(_fields(system, F), 1)]
    dims = []
    for target in generic.dims:
        for v, w in candidates:
            if len(chosen) < target and _rank_at(F, chosen + [v], point) == len(chosen) + 1:
                chosen.append(v)
                words.append(w)
        dims.append(len(chosen))
        if len(chosen) < target:
            return Flag(tuple(dims), tuple(words), (), dict(point), "drops at the point", F)
        basis = list(zip(chosen, words))
        candidates = [(F.bracket(a, b), f"[{wa},{wb}]") for (a, wa), (b, wb) in itertools.combinations(basis, 2)]
    return Flag(tuple(dims), tuple(words), (), dict(point), generic.stopped, F)


# --- the Murray-Sastry distributions -------------------------------------------------------------


def murray_sastry(f1: tuple, f2: tuple, F: FunctionField) -> dict:
    """Dimensions and involutivity of ``D_k = span{f2, ad_f1 f2, ..., ad_f1^k f2}``, ``k = 0..n-2``.

    ``f1, f2`` are tuples over ``F``'s field.  Returns ``{"ad": [f2, ad f2, ...], "dims": [dim D_k],
    "full": rank of {f1} ∪ D_(n-2), "involutive": [bool per k, None where the dimension is not k + 1],
    "failing": {k: "[ad^i f2, ad^j f2]"}}``.
    """
    n = len(f1)
    ad = [tuple(f2)]
    for _ in range(1, n - 1):
        ad.append(F.bracket(f1, ad[-1]))
    E = F.echelon()
    dims, spans = [], []
    for a in ad:
        E.add(a)
        dims.append(len(E))
        spans.append(E.copy())
    full = len(E) + (1 if E.copy().add(tuple(f1)) else 0)
    involutive, failing = [], {}
    for k in range(n - 1):
        ok = True
        if dims[k] == k + 1:
            for i, j in itertools.combinations(range(k + 1), 2):
                if not spans[k].contains(F.bracket(ad[i], ad[j])):
                    ok = False
                    failing[k] = f"[ad^{i} f2, ad^{j} f2]"
                    break
        else:
            ok = None
        involutive.append(ok)
    return {"ad": ad, "dims": dims, "full": full, "involutive": involutive, "failing": failing}
