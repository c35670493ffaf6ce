"""Where the Lie flag of a two-input distribution loses dimension: the intrinsic singular set, exactly.

A (2,n) system whose Lie flag ``E_0 ⊂ E_1 ⊂ ...`` has generic growth ``(2, 3, ..., n)`` is
feedback-equivalent to the chained form near every point where ``dim E_i(p) = i + 2`` for every
``i <= n - 2`` (Murray 1994; there the derived flag, which contains the Lie flag, is regular too).  The
singular set is the union over ``i`` of

    ``S_i = {p : rank of the generators of E_i at p < i + 2}``,

the common zeros of the ``(i + 2)``-minors of the matrix of generators (the Lyndon brackets of length
``<= i + 1``, which span ``E_i`` as a module, :func:`liealg.lie.flags.flag_generators`).  Computed here:

* **components** (hypersurfaces in ``S_i``): every one is a factor of ``g``, the gcd of the
  ``(i + 2)``-minors of an adapted basis ``B`` (these minors are among all the minors).  Each
  irreducible factor ``f`` of ``g`` is decided: the rank of the generators over the function field of
  ``f = 0``.  When ``f`` is of degree 1 in a chart variable, that field is rational (substitute the
  variable) and the rank is exact.  Otherwise the rank at a point of ``f = 0`` with random rational
  coordinates but one, which is a root of ``f`` (an algebraic number, exact arithmetic in the number
  field): rank ``i + 2`` there proves ``f`` is not a component (exact); a drop at ``k`` such points makes
  it a component with probability of error at most ``(deg f · deg m / N)^k`` (the resultant in the last
  variable of ``f`` and a nonvanishing minor ``m`` is a nonzero polynomial of degree ``<= deg f · deg m``
  in the others; Schwartz-Zippel over ``N`` values per coordinate).
* **the rest** (codimension >= 2): ``S_i`` minus the components is the common zero set of the minors
  divided by their gcd.  When every minor is computed it is exactly that set, and empty when one
  quotient is a nonzero constant; when there are too many minors, a subset gives a set that contains it.
* angles at ``π`` (outside the half-angle chart): the hypersurface ``a = π`` is decided like a
  factor of degree 1 (the values of the generators as ``t_a -> ∞``).

The sample points are exact; where rational, the Lie and derived flags at them are reported too.
"""

from __future__ import annotations

import itertools
import random
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import flint
import sympy as sp

from ..exact.ratfun import RF
from ..lie.flags import derived_flag_at, flag_generators
from ..lie.function_field import FunctionField

__all__ = ["Component", "Residual", "SingularSet", "singular_set"]

MAX_MINORS = 80
"""Most ``(i + 2)``-minors of the generators computed per level (beyond: the rest is contained in, not equal to)."""
SAMPLES = 3
"""Algebraic points tried on a factor of higher degree before it is called a component (probabilistic)."""
RANGE = 97
"""Random coordinates are ``a / b`` with ``|a| <= RANGE`` and ``1 <= b <= 31``: ``N = (2 RANGE + 1) · 31`` values."""


@dataclass(frozen=True)
class Component:
    """A hypersurface tested for the Lie flag's rank: a component of the singular set or not."""

    factor: sp.Expr
    """The irreducible factor, readable (sines and cosines of the angles)."""
    zero_set: str
    """``"factor = 0"`` with its solutions in ``(-π, π]`` for a single angle."""
    level: int
    """``i``: the member ``E_i`` (generic dimension ``i + 2``) whose rank was tested."""
    drops: bool
    """``True``: the rank of ``E_i`` is below ``i + 2`` on all of it (a component); ``False``: not."""
    strength: str
    """``"exact"`` or ``"probabilistic"``."""
    how: str
    """How it was decided (the substitution, or the algebraic points and the bound)."""
    point: dict | None = None
    """A rational point of it (``{coordinate: exact value}``), when one was used."""
    lie_dims: tuple | None = None
    """The Lie flag's dimensions at :attr:`point`."""
    derived_dims: tuple | None = None
    """The derived flag's dimensions at :attr:`point` (``None`` where not computed)."""
    bound: float | None = None
    """For a probabilistic verdict: the bound on the probability that it is wrong."""


@dataclass(frozen=True)
class Residual:
    """The part of ``S_i`` off the components: common zeros of the quotients of the minors by their gcd."""

    level: int
    polynomials: tuple
    """The distinct quotients (readable), ``()`` when the part is empty."""
    exact: bool
    """Whether all minors were computed: ``True``, the part is the common zero set; ``False``, it contains it."""
    minors: int
    """How many minors were computed."""
    empty: bool
    """``True`` when a quotient is a nonzero constant (then the part is empty, exactly)."""


@dataclass(frozen=True)
class SingularSet:
    """The singular set of the Lie flag (and the fields' poles), with the checks that decided it."""

    components: tuple
    """:class:`Component` s on which the Lie flag drops."""
    regular: tuple
    """Candidate hypersurfaces (factors of an adapted basis' minors) on which it does not drop."""
    residual: tuple
    """:class:`Residual` per level (codimension >= 2 parts)."""
    poles: tuple
    """Readable factors of the fields' denominators (where the fields are undefined)."""
    levels: int
    """Number of members of the flag examined (``n - 1``)."""


def _poly_rows(rows: Sequence[tuple]) -> list:
    """Rows over ``K`` scaled by their common denominators (polynomial rows, same span over ``K``)."""
    out = []
    for v in rows:
        dens = [e.den for e in v if e]
        L: Any = dens[0] if dens else None  # no denominator: every entry is zero, L is not used
        for d in dens[1:]:
            if d != L:
                L = L * (d // L.gcd(d))
        out.append([e.num * (L // e.den) if e else e.num for e in v])
    return out


def _det(M: list):
    """Determinant of a square matrix of polynomials (fraction-free Bareiss, exact divisions)."""
    M = [list(r) for r in M]
    n = len(M)
    if n == 0:
        return None
    sign, prev = 1, None
    for k in range(n - 1):
        piv = next((i for i in range(k, n) if not M[i][k].is_zero()), None)
        if piv is None:
            return M[0][0] * 0
        if piv != k:
            M[k], M[piv] = M[piv], M[k]
            sign = -sign
        for i in range(k + 1, n):
            for j in range(k + 1, n):
                val = M[k][k] * M[i][j] - M[i][k] * M[k][j]
                M[i][j] = val if prev is None else val // prev
        prev = M[k][k]
    return M[n - 1][n - 1] * sign


def _minors(P: list, r: int, row_sets, limit: int) -> tuple:
    """``r``-minors of the polynomial matrix ``P`` over the given row subsets and every column subset."""
    n = len(P[0])
    out: list = []
    count, complete = 0, True
    for rows in row_sets:
        for cols in itertools.combinations(range(n), r):
            if count >= limit:
                complete = False
                return out, complete
            d = _det([[P[i][j] for j in cols] for i in rows])
            count += 1
            if d is not None and not d.is_zero():
                out.append(d)
    return out, complete


def _gcd(polys: list):
    g = None
    for p in polys:
        g = p if g is None else g.gcd(p)
        if g.is_constant():
            break
    return g


class _Substitution:
    """Elements of ``K`` restricted to ``y_k = -b/a`` (``f = a y_k + b``): a rational map onto ``K`` without ``y_k``."""

    def __init__(self, F: FunctionField, f, k: int):
        self.F, self.k = F, k
        ctx = F.K.ctx
        parts: dict = {}
        for monom, c in f.to_dict().items():
            e = monom[k]
            m = list(monom)
            m[k] = 0
            parts.setdefault(e, {})[tuple(m)] = c
        self.a = ctx.from_dict(parts.get(1, {}))
        self.b = ctx.from_dict(parts.get(0, {}))

    def poly(self, p):
        """``p(y_k = -b/a) · a^deg`` and ``deg``."""
        ctx = self.F.K.ctx
        by: dict = {}
        for monom, c in p.to_dict().items():
            e = int(monom[self.k])
            m = list(monom)
            m[self.k] = 0
            by.setdefault(e, {})[tuple(m)] = c
        deg = max(by) if by else 0
        out = ctx.from_dict({})
        minus_b = -self.b
        for e, terms in by.items():
            out = out + ctx.from_dict(terms) * minus_b**e * self.a ** (deg - e)
        return out, deg

    def __call__(self, x: RF):
        if not x:
            return x
        n, dn = self.poly(x.num)
        d, dd = self.poly(x.den)
        if d.is_zero():
            return None  # a pole along the whole hypersurface
        if dd > dn:
            n = n * self.a ** (dd - dn)
        elif dn > dd:
            d = d * self.a ** (dn - dd)
        return RF(self.F.K, n, d)


class _AtInfinity:
    """Elements of ``K`` restricted to ``t_a = ∞`` (the angle ``a = π``): the leading behaviour in ``t_a``."""

    def __init__(self, F: FunctionField, k: int):
        self.F, self.k = F, k

    def _lead(self, p):
        ctx = self.F.K.ctx
        best, terms = -1, {}
        for monom, c in p.to_dict().items():
            e = int(monom[self.k])
            m = list(monom)
            m[self.k] = 0
            if e > best:
                best, terms = e, {tuple(m): c}
            elif e == best:
                terms[tuple(m)] = c
        return ctx.from_dict(terms), best

    def __call__(self, x: RF):
        if not x:
            return x
        n, dn = self._lead(x.num)
        d, dd = self._lead(x.den)
        if dn > dd:
            return None  # a pole at a = π
        if dn < dd:
            return self.F.K.zero
        return RF(self.F.K, n, d)


def _rank_restricted(F: FunctionField, rows: Sequence[tuple], restrict) -> int | None:
    """Exact rank over ``K`` of the rows restricted by ``restrict`` (``None`` if a row has a pole there)."""
    E = F.echelon()
    for v in rows:
        w = []
        for e in v:
            val = restrict(e)
            if val is None:
                return None
            w.append(val)
        if any(w):
            E.add(tuple(w))
    return len(E)


class _NumberField:
    """``QQ(α)`` for ``α`` a root of the irreducible ``p`` (``fmpq_poly``): exact arithmetic mod ``p``."""

    def __init__(self, p):
        self.p = p

    def red(self, q):
        return q % self.p

    def inv(self, q):
        g, s, _ = q.xgcd(self.p)
        return (s / g) % self.p  # g is a nonzero constant when q is nonzero mod the irreducible p


def _rank_algebraic(F: FunctionField, rows: Sequence[tuple], f, k: int, rng: random.Random):
    """Rank of the rows at a random point of ``f = 0``: rationals but ``y_k``, a root of an irreducible factor
    of ``f`` in ``y_k``.  Returns ``(rank, point description)`` or ``None`` if no usable point was found."""
    ctx = F.K.ctx
    names = ctx.names()
    for _ in range(8):
        values = {
            names[j]: flint.fmpq(rng.randint(-RANGE, RANGE), rng.randint(1, 31)) for j in range(F.K.nvars) if j != k
        }
        uni = _univariate(f.subs(values), k)
        if uni.degree() < 1:
            continue
        _, factors = uni.factor()
        p = min((q for q, _ in factors), key=lambda q: q.degree())
        Q = _NumberField(p)
        M = []
        ok = True
        for v in rows:
            row = []
            for e in v:
                if not e:
                    row.append(flint.fmpq_poly([0]))
                    continue
                num = Q.red(_univariate(e.num.subs(values), k))
                den = Q.red(_univariate(e.den.subs(values), k))
                if den.is_zero():
                    ok = False
                    break
                row.append(Q.red(num * Q.inv(den)))
            if not ok:
                break
            M.append(row)
        if not ok:
            continue
        return _rank_mod(M, Q), {
            "values": {str(s): str(values[names[j]]) for j, s in enumerate(F.chart_symbols) if j != k},
            "root_of": str(p),
            "variable": str(F.chart_symbols[k]),
        }
    return None


def _univariate(p, k: int):
    coeffs: dict = {}
    for monom, c in p.to_dict().items():
        coeffs[int(monom[k])] = coeffs.get(int(monom[k]), 0) + c
    if not coeffs:
        return flint.fmpq_poly([0])
    return flint.fmpq_poly([coeffs.get(i, 0) for i in range(max(coeffs) + 1)])


def _rank_mod(M: list, Q: _NumberField) -> int:
    M = [list(r) for r in M]
    rank, col, ncols = 0, 0, len(M[0]) if M else 0
    for col in range(ncols):
        piv = next((i for i in range(rank, len(M)) if not M[i][col].is_zero()), None)
        if piv is None:
            continue
        M[rank], M[piv] = M[piv], M[rank]
        inv = Q.inv(M[rank][col])
        for i in range(rank + 1, len(M)):
            if not M[i][col].is_zero():
                c = Q.red(M[i][col] * inv)
                M[i] = [Q.red(a - c * b) for a, b in zip(M[i], M[rank])]
        rank += 1
    return rank


def _chart_to_point(F: FunctionField, values: dict) -> dict:
    """A chart point (``{chart symbol: fmpq}``) as a point of the coordinates (angles ``2 atan t``)."""
    point = {}
    for c in F.coords:
        if c in F.tsyms:
            t = values.get(F.tsyms[c], flint.fmpq(0))
            t = sp.Rational(int(t.p), int(t.q))
            point[c] = 2 * sp.atan(t) if t != 0 else sp.Integer(0)
        else:
            v = values.get(c, flint.fmpq(0))
            point[c] = sp.Rational(int(v.p), int(v.q))
    return point


def _degree(rows: Sequence[tuple]) -> int:
    """A bound on the total degree of a polynomial minor: the sum over rows of the largest entry degree."""
    total = 0
    for v in _poly_rows(rows):
        total += max((int(p.total_degree()) for p in v if not p.is_zero()), default=0)
    return total


def singular_set(system, F: FunctionField, seed: int = 0, pole_factors: Sequence = (), derived=None) -> SingularSet:
    """The singular set of the Lie flag of a 2-input system whose generic Lie flag grows ``(2, 3, ..., n)``.

    Parameters
    ----------
    system : DriftlessSystem
    F : FunctionField
        The field of the system's functions (:func:`liealg.lie.flags.system_field`).
    seed : int
        Seed of the random points.
    pole_factors : sequence
        Readable factors of the fields' denominators (reported as where the fields are undefined).
    derived : Flag, optional
        The generic derived flag; with it, the derived flag is also computed at each rational sample point.

    Examples
    --------
    >>> import sympy as sp
    >>> from liealg.lie.fields import DriftlessSystem
    >>> from liealg.lie.flags import system_field
    >>> x1, x2, x3, x4 = sp.symbols("x1 x2 x3 x4")
    >>> s = DriftlessSystem((x1, x2, x3, x4), (sp.Matrix([1, 0, 0, 0]), sp.Matrix([0, 1, x1, x1**3])))
    >>> S = singular_set(s, system_field(s))
    >>> [(str(c.factor), c.level, c.drops, c.strength) for c in S.components]
    [('x1', 2, True, 'exact')]
    """
    n = system.dimension
    rng = random.Random(seed + 11)
    components: list = []
    regular: list = []
    residual: list = []
    seen: dict = {}
    dropped: dict = {}  # chart factors of the components found so far
    skip = _units_and_poles(system, F)
    for level in range(n - 1):
        r = level + 2
        gens = [v for _, v in flag_generators(system, "lie", level, F)]
        E = F.echelon()
        basis_idx = [i for i, v in enumerate(gens) if any(v) and E.add(v)]
        if len(basis_idx) < r:
            raise ValueError(f"the Lie flag does not have generic dimension {r} at level {level}")
        P = _poly_rows(gens)
        extra = [i for i in range(len(gens)) if i not in basis_idx]
        B = basis_idx[:r]
        row_sets = [tuple(B)] + [tuple(sorted(set(B) - {b} | {e})) for e in extra for b in B]
        row_sets += [rs for rs in itertools.combinations(range(len(gens)), r) if rs not in row_sets]
        basis_minors, _ = _minors(P, r, row_sets[:1], 10**6)
        g = _gcd(basis_minors) if basis_minors else None
        # components: the irreducible factors of the basis minors' gcd
        if g is not None and not g.is_constant():
            _, factors = g.factor()
            for f, _ in factors:
                key = str(f)
                if key in seen or key in skip or f.is_constant():
                    continue
                comp = _decide(system, F, gens, r, level, f, rng, derived)
                seen[key] = comp
                (components if comp.drops else regular).append(comp)
                if comp.drops:
                    dropped[key] = f
        # the rest: off the components (and the poles), S_i is where every minor's other factors vanish;
        # it is empty as soon as one minor has no other factor (then no more minors are needed)
        strip = dict(skip)
        strip.update(dropped)
        quotients: list = []
        empty, count, complete = False, 0, True
        for rows in row_sets:
            if empty:
                break
            ms = basis_minors if rows == row_sets[0] else None
            if ms is None:
                if count >= MAX_MINORS:
                    complete = False
                    break
                ms, _ = _minors(P, r, [rows], 10**6)
            for m in ms:
                count += 1
                q = _strip(m, strip)
                if q.is_constant():
                    empty = True
                    break
                if all(str(q) != str(x) for x in quotients):
                    quotients.append(q)
        if not empty and quotients and _no_common_zero(F, quotients):
            empty = True
        readable = () if empty else tuple(_polynomial_form(F, q) for q in quotients)
        residual.append(Residual(level, readable, complete or empty, count, empty))
    # angles at pi, outside the chart
    for a in F.angles:
        k = F._tvar[a]
        for level in range(n - 1):
            r = level + 2
            gens = [v for _, v in flag_generators(system, "lie", level, F)]
            rank = _rank_restricted(F, gens, _AtInfinity(F, k))
            if rank is None or rank < r:
                comp = Component(
                    sp.cos(a) + 1,
                    f"{a} = pi",
                    level,
                    True,
                    "exact",
                    f"rank over the function field of the hypersurface (the generators' values as tan({a}/2) -> oo)"
                    if rank is not None
                    else "the generators have a pole there",
                )
                components.append(comp)
                break
    return SingularSet(tuple(components), tuple(regular), tuple(residual), tuple(pole_factors), n - 1)


def _units_and_poles(system, F: FunctionField) -> dict:
    """Chart factors that are never a hypersurface of the system: ``1 + t_a²`` (no real zero) and the
    factors of the fields' denominators (where the fields are undefined, reported apart)."""
    out = {}
    for a in F.angles:
        t = F.K.gens[F._tvar[a]]
        u = (F.K.one + t * t).num
        out[str(u)] = u
    for g in system.fields:
        for e in g:
            x = F.elem(e)
            if x and not x.den.is_constant():
                for f, _ in x.den.factor()[1]:
                    out[str(f)] = f
    return out


def _strip(q, skip: dict):
    """``q`` without the factors in ``skip`` (units of the chart and poles of the fields)."""
    for f in skip.values():
        while True:
            d, r = divmod(q, f)
            if not r.is_zero() or q.is_constant():
                break
            q = d
    return q


def _no_common_zero(F: FunctionField, polys: list) -> bool:
    """Whether the polynomials have no common complex zero (reduced Groebner basis ``{1}``), when small enough
    to ask sympy; ``False`` when too large to decide (then the part is reported, not claimed empty)."""
    if sum(len(p) for p in polys) > 80:  # sympy's Buchberger: only for small systems (the car's cos, sin)
        return False
    exprs = [F.to_sympy(RF(F.K, p, F.K.one.den)) for p in polys]
    gens = sorted(set().union(*(e.free_symbols for e in exprs)), key=str)
    if not gens:
        return True
    try:
        G = sp.groebner(exprs, *gens, order="grevlex", domain=sp.QQ)
    except Exception:  # too large or unsupported: undecided, so not claimed empty
        return False
    return list(G.exprs) == [1]


def _polynomial_form(F: FunctionField, q) -> sp.Expr:
    """A readable polynomial of the chart: its numerator as sines and cosines (the ``(1 + t²)`` powers dropped)."""
    const, num, _ = F.factors(RF(F.K, q, F.K.one.den))
    return sp.Mul(*(b**k for b, k in num.items())) if num else sp.Integer(1)


def _label(F: FunctionField, f, point: dict | None) -> tuple:
    """``(factor, zero set)`` for an irreducible chart factor: a simple ``cos``/``sin`` of an angle or of a sum or
    difference of two whose numerator it divides, with the branch it is (from a rational point of it), else the
    trig form of ``f`` itself (whose zero set may add ``a = π`` for an odd degree in ``t_a``)."""
    from .transform import zero_set_text

    for e, g in _TrigFactors.of(F):
        if divmod(g.num, f)[1].is_zero():
            branch = ""
            arg = e.args[0]
            if point is not None:
                value = float(arg.subs(point))
                sols = [
                    sv
                    for sv in _solutions(e)
                    if abs(((value - float(sv)) + 3.141592653589793) % 6.283185307179586 - 3.141592653589793) < 1e-9
                ]
                if sols:
                    branch = f" ({sp.sstr(arg)} = {sp.sstr(sols[0])} mod 2 pi)"
            return e, f"{sp.sstr(e)} = 0{branch}"
    expr = _polynomial_form(F, f)
    return expr, zero_set_text(expr, F.coords)


def _solutions(e: sp.Expr) -> list:
    return [sp.pi / 2, -sp.pi / 2] if e.func is sp.cos else [sp.Integer(0), sp.pi]


class _TrigFactors:
    _cache: dict = {}

    @classmethod
    def of(cls, F: FunctionField) -> list:
        key = id(F)
        if key not in cls._cache:
            if len(cls._cache) > 8:
                cls._cache.clear()
            out = []
            for a, b in itertools.combinations(F.angles, 2):
                for e in (sp.cos(a - b), sp.sin(a - b), sp.cos(a + b), sp.sin(a + b)):
                    out.append((e, F.elem(e)))
            for a in F.angles:
                out += [(sp.cos(a), F.elem(sp.cos(a))), (sp.sin(a), F.elem(sp.sin(a)))]
            cls._cache[key] = (F, out)
        return cls._cache[key][1]


def _decide(system, F: FunctionField, gens, r: int, level: int, f, rng, derived=None) -> Component:
    """Whether the Lie flag's member ``E_level`` drops on ``f = 0`` (an irreducible polynomial of the chart)."""
    degs = [int(d) for d in f.degrees()]
    linear = [k for k, d in enumerate(degs) if d == 1]
    if linear:
        k = min(linear, key=lambda j: len(_Substitution(F, f, j).a))
        sub = _Substitution(F, f, k)
        rank = _rank_restricted(F, gens, sub)
        half = {t: sp.tan(a / 2) for a, t in F.tsyms.items()}
        var = F.chart_symbols[k]
        how = (
            f"exact rank over the function field of the hypersurface ({sp.sstr(half.get(var, var))} = "
            f"{sp.sstr(F.to_sympy(RF(F.K, -sub.b, sub.a)).xreplace(half))})"
        )
        drops = rank is None or rank < r
        point, lie_dims, derived_dims = _rational_point(system, F, sub, k, rng, derived)
        readable, zero = _label(F, f, point)
        return Component(
            readable,
            zero,
            level,
            drops,
            "exact",
            how + (f": rank {rank}" if rank is not None else ": the generators have a pole there"),
            point,
            lie_dims,
            derived_dims,
        )
    readable, zero = _label(F, f, None)
    k = min((j for j, d in enumerate(degs) if d > 0), key=lambda j: degs[j])
    ranks, points = [], []
    for _ in range(SAMPLES):
        got = _rank_algebraic(F, gens, f, k, rng)
        if got is None:
            break
        rank, where = got
        ranks.append(rank)
        points.append(where)
        if rank == r:
            how = (
                f"exact: rank {r} at a point of it over the algebraic numbers ({where['variable']} a root of "
                f"{where['root_of']}, the other chart coordinates {where['values']})"
            )
            return Component(readable, zero, level, False, "exact", how)
    if not ranks:
        return Component(
            readable,
            zero,
            level,
            True,
            "probabilistic",
            "undecided: no point of it found (kept as a component, the safe side)",
            bound=1.0,
        )
    N = (2 * RANGE + 1) * 31
    bound = min(1.0, (sum(degs) * _degree(gens[:r]) / N) ** len(ranks))
    how = (
        f"probabilistic: rank below {r} at {len(ranks)} random points of it over the algebraic numbers "
        f"(error probability <= {bound:.2g})"
    )
    return Component(readable, zero, level, True, "probabilistic", how, bound=bound)


def _rational_point(system, F: FunctionField, sub: _Substitution, k: int, rng, derived=None):
    """A rational point of the hypersurface (the substituted variable solved), with the flags there."""
    from ..lie.filtration import filtration_at

    for _ in range(6):
        values = {s: flint.fmpq(rng.randint(-9, 9), rng.randint(1, 5)) for j, s in enumerate(F.chart_symbols) if j != k}
        pt = [values.get(s, flint.fmpq(0)) for s in F.chart_symbols]
        a = sub.a(*pt)
        if a == 0:
            continue
        b = sub.b(*pt)
        values[F.chart_symbols[k]] = -b / a
        point = _chart_to_point(F, values)
        try:
            lie = tuple(filtration_at(system, point).dims)
            dflag = tuple(derived_flag_at(system, point, derived).dims) if derived is not None else None
        except (ValueError, ZeroDivisionError):
            continue
        return point, lie, dflag
    return None, None, None
