"""The filtration ``g_1 ⊂ g_2 ⊂ ...`` of Definition 1, its growth vector and the degree of nonholonomy.

``g_1 = span{Z_1..Z_m}`` and ``g_k = g_{k-1} + [g_1, g_{k-1}]``.  Two dimensions are computed,
both exactly:

* **generic** — the rank over the field of functions ``QQ(z)``: the dimension of ``g_k(z)`` at a
  generic point.  A rank at an exact random point is a *certain lower bound*; whenever a bracket
  looks dependent at that point, its dependence is *certified* by an exact rank over ``QQ(z)``
  (fraction-free elimination in sympy's ``DomainMatrix``).  The filtration ends when it is full or
  when ``g_{k+1} = g_k`` (then it never grows again).
* **at a point** — the dimension of the span of the values at the point of all brackets of length
  ``<= k``.  Here dependence over the functions is not enough (a coefficient may have a pole at the
  point), so brackets are pruned only when they are *constant* (``R``-) combinations of others,
  found on exact random points and verified as identities.  A pause in the dimension does not end
  it; it ends when it reaches the generic dimension (an upper bound at every point), when no
  bracket is new over ``R`` (the Lie algebra is spanned), or at ``max_length``.

All work is in a :mod:`~liealg.lie.charts`, where polynomial, rational and trigonometric fields
have exact rational entries.
"""

from __future__ import annotations

import random
from collections.abc import Mapping
from dataclasses import dataclass, field

import sympy as sp
from sympy import QQ
from sympy.polys.matrices import DomainMatrix
from sympy.polys.rings import ring

from ..exact import qq
from ..exact.fracs import DenominatorBasis, Frac
from ..exact.fracs import poly_diff as _poly_diff
from .charts import RationalChart, rational_chart
from .fields import DriftlessSystem

__all__ = [
    "Filtration",
    "generic_filtration",
    "filtration_at",
    "growth_vector",
    "degree_of_nonholonomy",
    "rank_condition",
    "is_regular",
    "lie_algebra_span",
    "growth_everywhere",
    "check_defined",
]


@dataclass(frozen=True)
class Filtration:
    """Dimensions of ``g_1 ⊂ g_2 ⊂ ...``, generically or at a point.

    Parameters
    ----------
    dims : tuple of int
        ``(dim g_1, dim g_2, ...)``, generic or at the point.
    n : int
        The dimension of the state space.
    point : dict or None
        The point (``None``: generic).
    stopped : str
        Why the computation stopped (``"full"``, ``"stationary"``, ``"generic"``, ``"max_length"``).
    brackets : tuple of str, optional
        The words of the brackets kept, in order.
    method : str, optional
        How the dimensions were computed.
    notes : tuple of str, optional
        Remarks (e.g. random values given to coordinates left out of the point).
    """

    dims: tuple
    """``dim g_k`` for ``k = 1, 2, ...`` up to where the computation ended."""
    n: int
    """Dimension of the state space."""
    point: dict | None
    """``None`` for the generic filtration, else the (partial) point as given, ``{coordinate: exact value}``
    (sympy objects); unassigned coordinates are generic."""
    stopped: str
    """Why it ended: ``"full"``, ``"stationary"`` (generic ``g_{k+1} = g_k``), ``"generic bound"``
    (the point reached the generic dimension), ``"closed"`` (no new bracket over R), or ``"max_length"``."""
    brackets: tuple = ()
    """The brackets kept (as words such as ``"[Z1,[Z1,Z2]]"``) with their length."""
    method: str = ""
    """How the ranks were decided."""
    notes: tuple = field(default_factory=tuple)
    """Anything a reader should know (random points used, certifications done)."""

    @property
    def growth(self) -> tuple:
        """The growth vector ``(dim g_1, ..., dim g_p)``, with repeats removed at the end."""
        dims = list(self.dims)
        while len(dims) > 1 and dims[-1] == dims[-2] and self.stopped != "max_length":
            dims.pop()
        return tuple(dims)

    @property
    def larc(self) -> bool:
        """Lie algebra rank condition (5): the filtration reaches the whole space."""
        return bool(self.dims) and self.dims[-1] == self.n

    @property
    def degree(self) -> int | None:
        """Degree of nonholonomy ``p = min{i : g_i = g}``, or ``None`` if the rank condition fails."""
        if not self.larc:
            return None
        return 1 + next(k for k, d in enumerate(self.dims) if d == self.n)

    @property
    def complete(self) -> bool:
        """Whether the dimensions are final (not cut by ``max_length``)."""
        return self.stopped != "max_length"


# --- exact helpers on the chart's fraction field --------------------------------------------


def _diff(K, f, k):
    """``df/dz_k`` for ``f = p/q`` in the fraction field ``K``."""
    p, q = f.numer, f.denom
    dp = _poly_diff(p, k)
    if q.is_ground:
        return K.field.new(dp, q) if dp else K.zero
    dq = _poly_diff(q, k)
    num = dp * q - p * dq
    return K.field.new(num, q * q) if num else K.zero


def _jacobian(K, X):
    return [[_diff(K, e, j) if e else K.zero for j in range(len(X))] for e in X]


def _bracket(K, X, Y, DX=None):
    """``[X, Y] = DY X - DX Y`` on tuples of elements of the fraction field ``K``."""
    n = len(X)
    DX = DX if DX is not None else _jacobian(K, X)
    xs = [j for j in range(n) if X[j]]
    ys = [j for j in range(n) if Y[j]]
    out = []
    for i in range(n):
        acc = K.zero
        if Y[i]:
            for j in xs:
                dy = _diff(K, Y[i], j)
                if dy:
                    acc += dy * X[j]
        for j in ys:
            dx = DX[i][j]
            if dx:
                acc -= dx * Y[j]
        out.append(acc)
    return tuple(out)


def _bracket_generic(X, Y, DX, zero):
    """``[X, Y] = DY X - DX Y`` for entries with ``+ - *`` and ``.diff(k)`` (e.g. :class:`~liealg.exact.fracs.Frac`)."""
    n = len(X)
    xs = [j for j in range(n) if X[j]]
    ys = [j for j in range(n) if Y[j]]
    out = []
    for i in range(n):
        acc = zero
        if Y[i]:
            for j in xs:
                dy = Y[i].diff(j)
                if dy:
                    acc = acc + dy * X[j]
        for j in ys:
            dx = DX[i][j]
            if dx:
                acc = acc - dx * Y[j]
        out.append(acc.reduced() if acc else acc)
    return tuple(out)


def _eval_poly(p, values):
    # sympy's PolyElement.__call__ rebuilds a ring per variable; a direct sum over terms is much faster
    total = QQ(0)
    for monom, coeff in p.terms():
        term = QQ.convert(coeff)
        for v, e in zip(values, monom):
            if e:
                term *= v**e
        total += term
    return total


def _evaluate(f, values):
    """Value of a fraction at an exact point (``None`` if a denominator vanishes)."""
    if isinstance(f, Frac):
        d = QQ(1)
        for i, e in f.exps.items():
            d *= _eval_poly(f.basis.factors[i], values) ** e
        if not d:
            return None
        return _eval_poly(f.num, values) / d
    d = _eval_poly(f.denom, values)
    if not d:
        return None
    return _eval_poly(f.numer, values) / d


def _random_points(K, rng, avoid=()):
    """Exact random points where none of the polynomials ``avoid`` vanishes.

    Brackets only have denominators made of the generators' denominators, so points that avoid
    those are points where every bracket is defined.
    """
    gens = len(K.field.gens)
    while True:
        p = tuple(QQ(rng.randint(-97, 97), rng.randint(1, 31)) for _ in range(gens))
        if all(_eval_poly(q, p) for q in avoid):
            yield p


def _denominators(vectors):
    return [e.denom for v in vectors for e in v if e]


def _rank_qq(rows):
    return qq.rank(rows)


class _GenericSpan:
    """An incrementally grown family of fields, independent over the function field ``K``."""

    def __init__(self, K, n, rng, generators=(), raw_avoid=False):
        self.K, self.n = K, n
        avoid = [q for v in generators for q in v] if raw_avoid else _denominators(generators)
        self.point = next(_random_points(K, rng, avoid))
        self.vectors, self.values = [], []
        self.certified = 0

    def _values(self, vector):
        vals = [_evaluate(e, self.point) for e in vector]
        if any(v is None for v in vals):
            raise RuntimeError("a bracket has a pole where the generators have none")
        return vals

    def add_if_independent(self, vector) -> bool:
        if not any(vector):
            return False
        if len(self.vectors) >= self.n:
            return False
        vals = self._values(vector)
        if _rank_qq(self.values + [vals]) == len(self.vectors) + 1:
            self.vectors.append(vector)
            self.values.append(vals)
            return True
        # Dependent at the random point: decide exactly over the function field.
        self.certified += 1
        rows = [[e.to_field(self.K) if isinstance(e, Frac) else e for e in v] for v in self.vectors + [vector]]
        M = DomainMatrix(rows, (len(self.vectors) + 1, self.n), self.K)
        if M.rank() == len(self.vectors) + 1:
            self.vectors.append(vector)
            self.values.append(vals)
            return True
        return False


class _RealSpan:
    """Fields independent over R (constant coefficients), tested by exact signatures at random points.

    The signature of a field is its values at a few random exact points; fields that are
    R-dependent have dependent signatures.  A dependence of the signatures is confirmed exactly:
    the combination (solved over QQ by :mod:`liealg.exact.qq`) must give the field identically.
    """

    def __init__(self, K, n, rng, generators=(), points=8):
        self.K, self.n = K, n
        gen = _random_points(K, rng, _denominators(generators))
        self.points = [next(gen) for _ in range(points)]
        self.vectors, self.signatures = [], []

    def _signature(self, vector):
        sig = []
        for p in self.points:
            for e in vector:
                v = _evaluate(e, p)
                if v is None:
                    return None
                sig.append(v)
        return sig

    def add_if_independent(self, vector) -> bool:
        if not any(vector):
            return False
        sig = self._signature(vector)
        if sig is None:
            raise RuntimeError("a bracket has a pole where the generators have none")
        if qq.rank(self.signatures + [sig]) > len(self.signatures):
            self.vectors.append(vector)
            self.signatures.append(sig)
            return True
        # sig = sum_i c_i signature_i: solve on independent columns, then verify the identity exactly
        _, cols = qq.rref(self.signatures)
        combo = qq.solve([[row[c] for row in self.signatures] for c in cols], [sig[c] for c in cols])
        residual = list(vector)
        for c, v in zip(combo, self.vectors):
            if c:
                residual = [a - self.K.convert(QQ(c.numerator, c.denominator)) * b for a, b in zip(residual, v)]
        if any(residual):
            raise RuntimeError("random signature points were degenerate; increase the number of points")
        return False


def _redundant(i, y_word):
    """``[Z_i, Z_j]`` with ``i >= j`` is zero or ``-[Z_j, Z_i]``: skip it (antisymmetry)."""
    return y_word.startswith("Z") and i >= int(y_word[1:]) - 1


def _word(i, j_word=None):
    return f"Z{i + 1}" if j_word is None else f"[Z{i + 1},{j_word}]"


def generic_filtration(system: DriftlessSystem, max_length: int | None = None, seed: int = 0) -> Filtration:
    """Generic dimensions of ``g_1, g_2, ...`` (over the field of functions), exactly.

    Parameters
    ----------
    system : DriftlessSystem
        The driftless system (its fields in its coordinates).
    max_length : int, optional
        Longest bracket to try (default: ``n``, enough for any regular system since the
        dimension grows at every step until it stops).
    seed : int
        Seed of the exact random point used for the lower bounds.

    Returns
    -------
    Filtration
        The generic dimensions, with the kept brackets.

    Examples
    --------
    >>> from liealg.models import chained, unicycle
    >>> generic_filtration(chained(5)).growth
    (2, 3, 4, 5)
    >>> generic_filtration(unicycle()).degree
    2
    """
    _doors(system, max_length=max_length, seed=seed)
    chart = rational_chart(system)
    K, n = chart.domain, system.dimension
    rng = random.Random(seed)
    # fractions over the generators' denominator factors: exact, and no gcds in the bracket loop
    basis = DenominatorBasis(K.field.ring)
    fields = [tuple(basis.from_field(e) for e in Z) for Z in chart.fields]
    zero = Frac(basis, basis.ring.zero)
    span = _GenericSpan(K, n, rng, [[basis.factors[i] for i in range(len(basis.factors))]], raw_avoid=True)
    max_length = max_length or n
    words, newest = [], []
    for i, Z in enumerate(fields):
        if span.add_if_independent(Z):
            newest.append((Z, _word(i)))
            words.append((_word(i), 1))
    generators = [(i, Z, [[e.diff(j) for j in range(n)] for e in Z]) for i, Z in enumerate(fields)]
    dims = [len(span.vectors)]
    stopped = "full" if dims[-1] == n else None
    length = 1
    while stopped is None:
        if length >= max_length:
            stopped = "max_length"
            break
        length += 1
        added = []
        for Y, yw in newest:
            for i, Z, DZ in generators:
                if _redundant(i, yw):
                    continue
                C = _bracket_generic(Z, Y, DZ, zero)
                if span.add_if_independent(C):
                    added.append((C, _word(i, yw)))
                    words.append((_word(i, yw), length))
        dims.append(len(span.vectors))
        if dims[-1] == n:
            stopped = "full"
        elif not added:
            stopped = "stationary"
        newest = added
    notes = (
        f"lower bounds: exact rank at a random rational point of the chart (seed {seed})",
        f"{span.certified} apparent dependence(s) certified by exact rank over "
        f"QQ({', '.join(map(str, chart.symbols))})",
    )
    return Filtration(tuple(dims), n, None, stopped, tuple(words), "exact: rank over the field of functions", notes)


def _doors(system, point=..., max_length=None, seed: int = 0, optional_point: bool = False) -> None:
    """The arguments of a public function of this module, checked (``TypeError``/``ValueError`` naming them);
    ``point=...``: the function takes no point."""
    from ..arguments import expression, integer, shown

    if not isinstance(system, DriftlessSystem):
        raise TypeError(
            f"system must be a liealg.DriftlessSystem (coordinates and vector fields), got "
            f"{type(system).__name__} {shown(system)}"
        )
    if max_length is not None:
        integer(max_length, "max_length", low=1)
    integer(seed, "seed")
    if point is ... or (point is None and optional_point):
        return
    if not isinstance(point, Mapping):
        raise TypeError(f"point must be a mapping coordinate -> value, got {type(point).__name__}")
    for c, v in point.items():
        if c not in system.coords:
            raise ValueError(f"the point names {c!r}, which is not a coordinate of the system")
        expression(v, f"point[{c}]")


def check_defined(system: DriftlessSystem, point: Mapping) -> None:
    """Raise ``ValueError`` if a field of ``system`` is undefined at ``point`` (a pole: ``tan(pi/2)``,
    ``1/0``, ``log(0)``), as :func:`filtration_at` does; the point's values are numbers or sympy
    expressions (text is refused)."""
    _doors(system, point)
    _check_defined(system, point)


def _check_defined(system: DriftlessSystem, point: Mapping) -> None:
    from ..arguments import expression

    subs = {c: expression(v, f"point[{c}]") for c, v in point.items()}
    for k, Z in enumerate(system.fields, 1):
        for i, e in enumerate(Z):
            value = sp.sympify(e).subs(subs)
            if value.has(sp.zoo, sp.oo, sp.nan, sp.S.ComplexInfinity):
                raise ValueError(f"field Z{k} is undefined at the point (component {i + 1}: {e})")


class _Jets:
    """Truncated Taylor expansions at a point: exact polynomials in local coordinates ``h``.

    The value at ``z0`` of a bracket of length ``L + m`` built on a bracket ``B`` depends only on
    the ``m``-jet of ``B``; so with brackets up to length ``R`` in view, a bracket of length ``L``
    is kept to order ``R - L`` and pruned when its jet is a constant combination of the others'.
    """

    def __init__(self, chart: RationalChart, point: tuple, order: int):
        self.n = len(chart.symbols)
        self.R, *self.h = ring([sp.Dummy(f"h{i}") for i in range(self.n)], QQ)  # never a coordinate's name
        self.order = order
        self.shift = [self.R(QQ.convert(c)) + self.h[i] for i, c in enumerate(point)]
        self.K = chart.domain

    def truncate(self, p, order):
        return self.R.from_dict({m: c for m, c in p.terms() if sum(m) <= order}) if p else p

    def _compose(self, poly, order):
        # poly(z0 + h), truncated
        out = self.R.zero
        cache = {}
        for monom, coeff in poly.terms():
            term = self.R(QQ.convert(coeff))
            for i, e in enumerate(monom):
                if e:
                    key = (i, e)
                    if key not in cache:
                        cache[key] = self.truncate(self.shift[i] ** e, order)
                    term = self.truncate(term * cache[key], order)
            out += term
        return out

    def expand(self, f, order):
        """Jet of a fraction-field element: ``P/Q`` with ``1/Q`` as a truncated geometric series."""
        if not f:
            return self.R.zero
        P = self._compose(f.numer, order)
        Q = self._compose(f.denom, order)
        q0 = dict(Q.terms()).get((0,) * self.n, QQ(0))
        if not q0:
            raise ValueError("a field is undefined at the point")
        rest = (Q - q0) * (1 / q0)
        inv, power = self.R(1 / q0), self.R(1 / q0)
        for _ in range(order):
            power = self.truncate(-power * rest, order)
            if not power:
                break
            inv += power
        return self.truncate(P * inv, order)

    def diff(self, p, k):
        return _poly_diff(p, k)

    def bracket(self, X, Y, order):
        out = []
        for i in range(self.n):
            acc = self.R.zero
            for j in range(self.n):
                if X[j] and Y[i]:
                    acc += self.truncate(self.diff(Y[i], j), order) * X[j]
                if Y[j] and X[i]:
                    acc -= self.truncate(self.diff(X[i], j), order) * Y[j]
            out.append(self.truncate(acc, order))
        return tuple(out)


def _jet_key_vector(jet, order):
    return {(i, m): c for i, p in enumerate(jet) for m, c in p.terms() if sum(m) <= order}


class _SparseEchelon:
    """Exact incremental rank of sparse rational vectors (dicts ``key -> coefficient``).

    The keys met so far are the columns; each candidate is tested by one exact rank
    (:func:`liealg.exact.qq.rank`) of the kept vectors and the candidate.
    """

    def __init__(self):
        self.rows = []  # kept vectors (dicts)
        self.columns = {}  # key -> column index

    def add(self, vec) -> bool:
        vec = {k: v for k, v in vec.items() if v}
        if not vec:
            return False
        for k in vec:
            self.columns.setdefault(k, len(self.columns))
        dense = []
        for row in self.rows + [vec]:
            line = [0] * len(self.columns)
            for k, v in row.items():
                line[self.columns[k]] = v
            dense.append(line)
        if qq.rank(dense) > len(self.rows):
            self.rows.append(vec)
            return True
        return False


def filtration_at(system: DriftlessSystem, point: Mapping, max_length: int | None = None, seed: int = 0) -> Filtration:
    """Dimensions of ``g_k(z0)`` at a point ``z0`` (a mapping coordinate -> exact value), exactly.

    Brackets are computed on exact truncated Taylor expansions at the point (see :class:`_Jets`),
    pruned when their jets are constant combinations of others'.  The filtration ends when it is
    full, when it reaches the generic dimension (an upper bound at every point), or when brackets
    of length ``max_length`` (default ``3 n``) add nothing; a pause in the dimension does not end it.
    Coordinates left out of ``point`` take a random rational value if a field depends on them
    (reported in ``notes``) and any value otherwise.

    Parameters
    ----------
    system : DriftlessSystem
        The driftless system (its fields in its coordinates).
    point : mapping
        Coordinate -> exact value (rational, or a multiple of pi/2 for an angle).
    max_length : int, optional
        Longest bracket to try (default ``3 n``).
    seed : int
        Seed of the random values of coordinates left out of ``point``.

    Returns
    -------
    Filtration
        The dimensions at the point.

    Examples
    --------
    >>> import sympy as sp
    >>> from liealg.models import trailers
    >>> sys2 = trailers(2)
    >>> x, y, th0, th1, th2 = sys2.coords
    >>> filtration_at(sys2, {x: 0, y: 0, th0: 0, th1: sp.pi / 2, th2: sp.pi}).dims  # perpendicular trailers
    (2, 3, 4, 4, 5)
    """
    _doors(system, point, max_length=max_length, seed=seed)
    n = system.dimension
    point = dict(point)
    unknown = [c for c in point if c not in system.coords]
    if unknown:
        raise ValueError(f"the point names {unknown[0]}, which is not a coordinate")
    _check_defined(system, point)
    generic = generic_filtration(system, seed=seed)
    bound = generic.dims[-1]
    used = set().union(*(e.free_symbols for Z in system.fields for e in Z)) & set(system.coords)
    rng = random.Random(seed + 1)
    notes = []
    full_point = dict(point)
    for c in system.coords:
        if c not in full_point:
            if c in used:
                full_point[c] = sp.Rational(rng.randint(-97, 97), rng.randint(1, 31))
                notes.append(
                    f"{c} not given: the fields depend on it, so it took the random value {full_point[c]} (seed "
                    f"{seed + 1})"
                )
            else:
                full_point[c] = sp.Integer(0)
    _check_defined(system, full_point)
    chart = rational_chart(system, near=full_point)
    cpoint = chart.chart_point(full_point)
    irrational = [(c, s) for c, s in zip(system.coords, chart.symbols) if s in cpoint and not cpoint[s].is_Rational]
    if irrational:
        # named by the user's coordinates (the chart's half-angle tangents are internal)
        raise ValueError(
            "the point is not exact in the half-angle chart: "
            + ", ".join(
                f"{c} = {full_point[c]} has the half-angle tangent {cpoint[s]}, not rational" for c, s in irrational
            )
            + "; give an angle as a multiple of pi/2 or as 2*atan(p/q)"
        )
    z0 = tuple(sp.Rational(cpoint[s]) for s in chart.symbols)
    max_length = max_length or 3 * n
    R = min(max_length, max(generic.degree or len(generic.dims), 2) + 1)
    while True:
        dims, words, stopped = _jet_filtration(chart, z0, R, bound)
        if stopped != "max_length" or R >= max_length:
            break
        R = min(max_length, R + max(2, R // 2))  # deepen: longer brackets may still add directions
    notes.insert(0, f"exact Taylor jets at the point, brackets up to length {R}")
    return Filtration(
        tuple(dims), n, dict(point), stopped, tuple(words), "exact: values of brackets on Taylor jets", tuple(notes)
    )


def _jet_filtration(chart: RationalChart, z0: tuple, R: int, bound: int):
    n = len(chart.symbols)
    jets = _Jets(chart, z0, R - 1)
    gens = [tuple(jets.expand(e, R - 1) for e in Z) for Z in chart.fields]
    values = _SparseEchelon()
    kept = []  # (jet, level, word)
    newest = []
    ech = _SparseEchelon()  # jets of the kept brackets, truncated to the current level's order

    def keep(jet, level, word):
        kept.append((jet, level, word))
        values.add({i: c for i, p in enumerate(jet) for m, c in p.terms() if sum(m) == 0})

    for i, Z in enumerate(gens):
        if any(Z) and ech.add(_jet_key_vector(Z, R - 1)):
            keep(Z, 1, _word(i))
            newest.append((Z, _word(i)))
    dims = [len(values.rows)]
    level = 1
    while True:
        words = [(w, lv) for _, lv, w in kept]
        if dims[-1] == n:
            return dims, words, "full"
        if dims[-1] == bound:
            return dims, words, "generic bound"
        if level >= R:
            return dims, words, "max_length"
        level += 1
        ech = _SparseEchelon()
        for jet, _, _ in kept:
            ech.add(_jet_key_vector(jet, R - level))
        added = []
        for Y, yw in newest:
            for i, Z in enumerate(gens):
                if _redundant(i, yw):
                    continue
                C = jets.bracket(Z, Y, R - level)
                if any(C) and ech.add(_jet_key_vector(C, R - level)):
                    keep(C, level, _word(i, yw))
                    added.append((C, _word(i, yw)))
        dims.append(len(values.rows))
        newest = added


def lie_algebra_span(system: DriftlessSystem, max_length: int | None = None, seed: int = 0):
    """A basis over R of the Lie algebra generated by the fields, if brackets stop adding to it.

    Returns ``(basis, words, closed)``: sympy column vectors, their bracket words, and whether the
    span closed (no bracket of the next length is new over R) within ``max_length`` (default ``n + 1``).
    Exact: independence on exact signatures at random points, dependences verified as identities.
    Used to decide properties *at every point* for nilpotent systems such as the chained system.
    """
    _doors(system, max_length=max_length, seed=seed)
    chart = rational_chart(system)
    K, n = chart.domain, system.dimension
    span = _RealSpan(K, n, random.Random(seed), chart.fields)
    generators = [(i, Z, _jacobian(K, Z)) for i, Z in enumerate(chart.fields)]
    words, newest = [], []
    for i, Z, _ in generators:
        if span.add_if_independent(Z):
            words.append(_word(i))
            newest.append((Z, _word(i)))
    max_length = max_length or n + 1
    length, closed = 1, False
    while newest and length < max_length:
        length += 1
        added = []
        for Y, yw in newest:
            for i, Z, DZ in generators:
                if _redundant(i, yw):
                    continue
                C = _bracket(K, Z, Y, DZ)
                if span.add_if_independent(C):
                    words.append(_word(i, yw))
                    added.append((C, _word(i, yw)))
        newest = added
    closed = not newest
    basis = [sp.Matrix([K.to_sympy(e) for e in v]) for v in span.vectors]
    return basis, words, closed


def growth_vector(system: DriftlessSystem, point: Mapping | None = None) -> tuple:
    """Growth vector, generic or at ``point``.

    Parameters
    ----------
    system : DriftlessSystem
        The driftless system (its fields in its coordinates).
    point : mapping, optional
        Coordinate -> exact value; generic when omitted.

    Returns
    -------
    tuple of int
        The growth vector (the dimensions up to the first repeated one).

    Examples
    --------
    >>> from liealg.models import car
    >>> growth_vector(car())
    (2, 3, 4)
    """
    _doors(system, point, optional_point=True)
    f = generic_filtration(system) if point is None else filtration_at(system, point)
    return f.growth


def degree_of_nonholonomy(system: DriftlessSystem, point: Mapping | None = None) -> int | None:
    """Degree of nonholonomy ``p`` (Definition 1), or ``None`` if the rank condition fails.

    Parameters
    ----------
    system : DriftlessSystem
        The driftless system (its fields in its coordinates).
    point : mapping, optional
        Coordinate -> exact value; generic when omitted.

    Returns
    -------
    int or None
        ``p = min{i : g_i = g}``, or ``None`` when the filtration stops short of the full dimension.
    """
    _doors(system, point, optional_point=True)
    f = generic_filtration(system) if point is None else filtration_at(system, point)
    return f.degree


def rank_condition(system: DriftlessSystem, point: Mapping | None = None) -> bool:
    """Lie algebra rank condition (5), generically or at ``point``.

    Parameters
    ----------
    system : DriftlessSystem
        The driftless system (its fields in its coordinates).
    point : mapping, optional
        Coordinate -> exact value; generic when omitted.

    Returns
    -------
    bool
        Whether the brackets span the whole tangent space.
    """
    _doors(system, point, optional_point=True)
    f = generic_filtration(system) if point is None else filtration_at(system, point)
    return f.larc


def is_regular(system: DriftlessSystem, point: Mapping) -> bool:
    """Whether ``point`` is regular: its growth vector equals the generic one.

    Parameters
    ----------
    system : DriftlessSystem
        The driftless system (its fields in its coordinates).
    point : mapping
        Coordinate -> exact value.

    Returns
    -------
    bool
        Whether the growth vector at ``point`` equals the generic growth vector.
    """
    _doors(system, point)
    return filtration_at(system, point).growth == generic_filtration(system).growth


def growth_everywhere(system: DriftlessSystem, seed: int = 0):
    """The growth vector at *every* point, when an exact certificate for it exists.

    For each length ``k`` the fields of an R-basis of the brackets of length ``<= k`` (see
    :func:`lie_algebra_span`; the span must close) have a generic rank ``r_k``, an upper bound at
    every point.  If some ``r_k x r_k`` minor of them is a *nonzero constant*, the rank is also
    ``>= r_k`` at every point, hence equal to ``r_k`` everywhere.

    Returns
    -------
    (growth, certificate) : the growth vector and, per length, the rows of the constant minor and
    its value; or ``(None, reason)`` when no such certificate was found.

    Examples
    --------
    >>> from liealg.models import chained
    >>> growth_everywhere(chained(4))[0]
    (2, 3, 4)
    """
    _doors(system, seed=seed)
    basis, words, closed = lie_algebra_span(system, seed=seed)
    if not closed:
        return None, "the Lie algebra did not close over R within the length tried"
    lengths = [w.count("Z") for w in words]
    rng = random.Random(seed)
    point = {c: sp.Rational(rng.randint(-97, 97), rng.randint(1, 31)) for c in system.coords}
    dims, certificate = [], []
    for k in range(1, max(lengths) + 1):
        M = sp.Matrix.hstack(*[v for v, L in zip(basis, lengths) if L <= k])
        # pivot rows at a random exact point pick a candidate minor; it must be a nonzero constant
        at = [[sp.Rational(e) for e in M.subs(point).row(i)] for i in range(M.rows)]
        _, rows = qq.rref([list(r) for r in zip(*at)])
        _, cols = qq.rref(at)  # independent columns at the point
        minor = sp.simplify(M.extract(rows, list(cols)).det())
        if minor.free_symbols or minor == 0:
            return None, f"no constant minor certifies rank {len(rows)} at length {k}"
        dims.append(len(rows))
        certificate.append({"length": k, "rank": len(rows), "rows": [r + 1 for r in rows], "minor": str(minor)})
    growth = list(dims)
    while len(growth) > 1 and growth[-1] == growth[-2]:
        growth.pop()
    return tuple(growth), certificate
