"""Whether a two-input driftless system is feedback-equivalent to the (2,n) chained form (6).

The theorem used
----------------
Let ``Δ = span{g1, g2}`` be the distribution of ``z' = g1(z) u1 + g2(z) u2`` on an open set of
``R^n``, ``n >= 2``.  Two flags are built from it:

* the **derived flag** ``Δ^(0) = Δ``, ``Δ^(i+1) = Δ^(i) + [Δ^(i), Δ^(i)]``;
* the **Lie flag** ``E_0 = Δ``, ``E_(i+1) = E_i + [Δ, E_i]`` (the filtration ``g_(i+1) = E_i`` of
  Definition 1); always ``E_i ⊂ Δ^(i)``.

Both are intrinsic to ``Δ``: a change of coordinates and an invertible input transformation
(a *feedback* ``u = β(z) (v, w)``) map the flags of one system onto those of the other.  For the
chained form ``X1 = (1, 0, x2, ..., x_(n-1))``, ``X2 = e2`` both flags are
``span{X1, e2, ..., e_(i+2)}``, of dimension ``i + 2`` at every point.

**Theorem** (Murray 1994, the conversion theorem for two-input distributions; the Goursat normal
form of Tilbury, Murray and Sastry 1995 and Bushnell, Tilbury and Sastry 1995).  ``Δ`` is feedback-equivalent to the (2,n)
chained form on a neighbourhood of ``p`` if and only if, near ``p``,
``dim Δ^(i) = dim E_i = i + 2`` for ``i = 0, ..., n - 2``.

So the generic verdict is: the three conditions ``rank Δ = 2``, derived flag of growth
``(2, 3, ..., n)`` and Lie flag of growth ``(2, 3, ..., n)`` hold at a generic point (exact ranks
over the field of functions); the equivalence then holds near every point off the *singular set*,
where one of the flags drops.  At a point ``p`` it holds iff the Lie flag at ``p`` has growth
``(2, ..., n)`` (then, since ``E_i(p) ⊂ Δ^(i)(p)`` and the generic dimension bounds every point,
the derived flag is regular at ``p`` too).  A Goursat point (derived flag regular) where the Lie
flag drops, such as the trailer system with a trailer perpendicular to the one before, is *not*
a point where a chained form exists.

**Construction** (Murray and Sastry 1993, conversion to chained form; Murray 1994).  If a feedback gives fields
``f1, f2`` spanning ``Δ`` and functions ``h1, h2`` with ``L_f1 h1 = 1``, ``L_f2 h1 = 0``,
``dh2 · ad_f1^k f2 = 0`` for ``k = 0, ..., n - 3`` and ``L_(ad_f1^(n-2) f2) h2 ≠ 0``, then

    x1 = h1,  x_n = h2,  x_(n-1) = L_f1 h2,  ...,  x2 = L_f1^(n-2) h2,
    v = L_g1 h1 u1 + L_g2 h1 u2,  w = L_g1 x2 u1 + L_g2 x2 u2

puts the system in the form ``x1' = v, x2' = w, x_k' = x_(k-1) v`` (paper's (6)).  Two remarks
make a search practical.  (i) With ``f2`` chosen in ``Δ ∩ ker dh1`` and ``f1 = g1/L_g1 h1``,
``dh1`` annihilates every ``ad_f1^k f2`` (Cartan's formula ``dh1([X, Y]) = X dh1(Y) - Y dh1(X)``),
so only ``h2`` is constrained: it is a first integral of ``span{f2, ..., ad_f1^(n-3) f2}``
(involutive, by Frobenius, exactly when such ``h2`` exist).  (ii) The indices: ``h1`` annihilates
``span{f2, ..., ad^(n-2) f2}`` (dimension ``n - 1``), ``h2`` the smaller
``span{f2, ..., ad^(n-3) f2}`` (dimension ``n - 2``); for the chained form itself ``h1 = x1``,
``h2 = x_n``.  (iii) For ``n >= 4``, ``dh1`` annihilates the Cauchy characteristic of ``Δ^(n-3)``
(intrinsic: ``span{e2, ..., e_(n-2)}`` in chained form).  :func:`construct_transform` tries ``h1``
among the combinations of coordinates, sines and cosines that do (coordinates first, then sums and
differences of two: this finds the trailer's position ``x - cos θ1`` for the 1-trailer system), then
solves *linearly* for ``h2`` in a finite family of functions
(coordinates, sines and cosines; then monomials of degree <= 3, then 4, in the non-angle coordinates,
while there are at most 80 of them);
every candidate is verified exactly like a user's transformation (:func:`verify_transform`,
the method of claim E1).  When the family holds no ``h2`` it says so: the system may still be
convertible (the verdict is the theorem's).

Exactness: generic ranks are decided over the field of functions (a rank at an exact random point
is a lower bound; every apparent dependence is certified by an exact rank over ``QQ(z, t)`` where
each angle is written through its half-angle tangent ``t``); zero tests are exact in the same
representation (``cancel`` decides).  Candidate singular factors (of the determinant of the flag's
adapted basis, a superset of the singular set) are each tested at an exact point on their zero set
with :func:`~liealg.filtration.filtration_at`; factors where the flag turns out regular are dropped.

References
----------
R. M. Murray, S. S. Sastry, "Nonholonomic motion planning: steering using sinusoids", IEEE TAC 38(5), 1993.
R. M. Murray, "Nilpotent bases for a class of nonintegrable distributions with applications to trajectory
generation for nonholonomic systems", Math. Control Signals Systems 7, 1994.
D. Tilbury, R. M. Murray, S. S. Sastry, "Trajectory generation for the N-trailer problem using Goursat
normal form", IEEE TAC 40(5), 1995.
L. Bushnell, D. Tilbury, S. S. Sastry, "Steering three-input nonholonomic systems: the fire truck example",
IJRR 14(4), 1995 (Goursat and extended Goursat normal forms).

Examples
--------
>>> from liealg.models import unicycle
>>> report = chained_form(unicycle())
>>> report.convertible, [str(c) for c in report.transform.coordinates]
(True, ['x', 'tan(theta)', 'y'])
"""
from __future__ import annotations

import itertools
import random
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import sympy as sp
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from .feedback import half_angle_rational, singular_factors, transformation_residual
from .fields import DriftlessSystem, bracket, jacobian, lie_derivative
from .filtration import _evaluate, filtration_at
from .models import chained
from .rational_chart import NotRational, _to_sin_cos, angle_coordinates, rational_chart

__all__ = [
    "Condition",
    "Flag",
    "Transform",
    "ChainedReport",
    "derived_flag",
    "lie_flag",
    "derived_flag_at",
    "murray_sastry",
    "verify_transform",
    "construct_transform",
    "chained_form",
]


# --- results ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Condition:
    """One condition of the test, with where it was decided."""

    name: str
    """Short identifier, e.g. ``"derived flag growth (2,...,n)"``."""
    holds: bool | None
    """``True``/``False`` when decided, ``None`` when not."""
    where: str
    """``"generic"`` or ``"at the point ..."``."""
    fails_on: tuple = ()
    """For a condition that holds generically: the zero sets (strings) where it fails."""
    detail: str = ""
    """Dimensions found, the failing bracket, ..."""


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
    """``None`` for the generic flag, else the point (names -> strings)."""
    stopped: str = ""
    """``"full"``, ``"stationary"``, ``"drops at the point"``."""


@dataclass(frozen=True)
class Transform:
    """A change of coordinates ``x = φ(z)`` and feedback ``(v, w) = β(z) u``, checked exactly."""

    coordinates: tuple
    """``φ(z)``, the new coordinates ``x1, ..., xn`` as sympy expressions of ``z``."""
    feedback: tuple
    """``(v, w)`` as sympy expressions of ``z`` and the original inputs."""
    inputs: tuple
    """The original input symbols ``(u1, u2)``."""
    residual: tuple
    """``dφ/dt - X1(φ) v - X2(φ) w`` along the system, exact rational functions (all 0 iff exact)."""
    linear_in_inputs: bool
    """Whether ``(v, w)`` is linear in ``(u1, u2)`` (a feedback of a driftless system must be)."""
    det_jacobian: sp.Expr
    """``det dφ/dz``."""
    det_feedback: sp.Expr
    """``det d(v, w)/d(u1, u2)``."""
    singular: tuple
    """Zero sets (strings) where the map, the feedback or their inverses are undefined."""
    singular_factors: tuple
    """The irreducible factors behind :attr:`singular` (sympy expressions)."""
    source: str
    """``"given"`` or ``"constructed"``."""
    h1: sp.Expr | None = None
    """For a constructed transformation: ``h1`` (``x1``)."""
    h2: sp.Expr | None = None
    """For a constructed transformation: ``h2`` (``x_n``)."""

    @property
    def exact(self) -> bool:
        """The transformation maps the system onto the chained form identically, with a
        generically invertible Jacobian and feedback."""
        return (all(r == 0 for r in self.residual) and self.linear_in_inputs
                and self.det_jacobian != 0 and self.det_feedback != 0)

    def singular_at(self, point: Mapping) -> bool | None:
        """Whether ``point`` lies on :attr:`singular_factors` (``None`` if a factor keeps free symbols)."""
        undecided = False
        for f in self.singular_factors:
            value = sp.simplify(f.subs(point))
            if value == 0:
                return True
            if value.free_symbols:
                undecided = True
        return None if undecided else False


@dataclass(frozen=True)
class ChainedReport:
    """Everything :func:`chained_form` found."""

    n: int
    """Dimension of the state space."""
    convertible: bool | None
    """Generic verdict: feedback-equivalent to the (2,n) chained form near every point off
    :attr:`singular` (``True``), nowhere (``False``), or undecided (``None``)."""
    reason: str
    """Which condition decided the verdict, or why it is undecided."""
    conditions: tuple
    """:class:`Condition` s, generic ones first, then those at the point."""
    singular: tuple
    """Zero sets (strings) where the system is undefined or a flag drops (verified points)."""
    derived: Flag | None
    """The generic derived flag."""
    lie: Flag | None
    """The generic Lie flag (Definition 1's filtration)."""
    point: dict | None = None
    """The point given (names -> strings), or ``None``."""
    convertible_at_point: bool | None = None
    """At the point: a chained form exists on a neighbourhood of it."""
    point_singular: bool | None = None
    """Whether the point is singular (a flag drops there, or the fields are undefined)."""
    derived_at: Flag | None = None
    """The derived flag at the point."""
    lie_at: Flag | None = None
    """The Lie flag at the point (from :func:`~liealg.filtration.filtration_at`)."""
    transform: Transform | None = None
    """The transformation given or constructed (checked exactly), or ``None``."""
    transform_singular_at_point: bool | None = None
    """Whether the point lies on the transformation's singular set (``None``: no point or no transformation)."""
    construction: str = ""
    """How the transformation was obtained, or why none was constructed."""
    notes: tuple = field(default_factory=tuple)
    """Checks done on the singular set, random values used, cross-checks."""


# --- exact arithmetic on sympy expressions ------------------------------------------------------


class _Fallback(Exception):
    """An expression the direct evaluator does not take (handed to sympy's ``cancel``)."""


_TRIG_FUNCS = (sp.sin, sp.cos, sp.tan, sp.cot, sp.sec, sp.csc)


class _Exact:
    """Exact zero tests and generic ranks for expressions in the coordinates.

    Every expression is mapped into the fraction field ``K = QQ(z, t)``, each angle ``a`` also
    through ``t_a = tan(a/2)`` (``cos a = (1 - t²)/(1 + t²)``, ``sin a = 2t/(1 + t²)``); an angle
    that also appears outside trigonometric functions is kept as its own variable, which is exact
    since ``a`` is transcendental over ``QQ(t_a)``.  Sums, products, integer powers and sines and
    cosines of integer combinations of angles are evaluated directly in ``K`` (fast); anything
    else goes through :func:`~liealg.feedback.half_angle_rational`.
    """

    def __init__(self, coords: Sequence[sp.Symbol], angles: Sequence[sp.Symbol], seed: int = 0):
        self.coords = tuple(coords)
        self.angles = sorted(angles, key=str)
        self.tsyms = tuple(sp.Symbol(f"t_{a.name}") for a in self.angles)
        self.gens = self.coords + self.tsyms
        self._t_of = dict(zip(self.angles, self.tsyms))
        self.K = QQ.frac_field(*self.gens)
        self._sym = {g: self.K.from_sympy(g) for g in self.gens}
        one = self.K.one
        self._cs_angle = {}
        for a, t in zip(self.angles, self.tsyms):
            T = self._sym[t]
            self._cs_angle[a] = ((one - T**2) / (one + T**2), (2 * T) / (one + T**2))
        self.rng = random.Random(seed)
        self._cache: dict = {}
        self._point = None

    # expressions -> K
    def elem(self, e):
        """``e`` as an element of ``K`` (exact)."""
        e = sp.sympify(e)
        if e not in self._cache:
            try:
                value = self._eval(e)
            except (_Fallback, ZeroDivisionError):
                try:
                    value = self.K.from_sympy(half_angle_rational(e, self.angles))
                except Exception as exc:
                    raise ValueError(f"{e} is not a rational or trigonometric expression over QQ ({exc})") from None
            self._cache[e] = value
        return self._cache[e]

    def _eval(self, e):
        K = self.K
        if e.is_Rational:
            return K.from_sympy(e)
        if e.is_Symbol:
            if e in self._sym:
                return self._sym[e]
            raise _Fallback
        if e.is_Add:
            out = K.zero
            for a in e.args:
                out += self._eval(a)
            return out
        if e.is_Mul:
            out = K.one
            for a in e.args:
                out *= self._eval(a)
            return out
        if e.is_Pow and e.exp.is_Integer:
            b = self._eval(e.base)
            k = int(e.exp)
            return b**k if k >= 0 else K.one / b ** (-k)
        if isinstance(e, _TRIG_FUNCS):
            c, s = self._cs(e.args[0])
            return {sp.sin: lambda: s, sp.cos: lambda: c, sp.tan: lambda: s / c, sp.cot: lambda: c / s,
                    sp.sec: lambda: K.one / c, sp.csc: lambda: K.one / s}[e.func]()
        raise _Fallback

    def _cs(self, arg):
        """``(cos arg, sin arg)`` in ``K`` for ``arg`` an integer combination of angles."""
        c, s = self.K.one, self.K.zero
        for term in sp.Add.make_args(sp.expand(arg)):
            k, a = term.as_coeff_Mul()
            if a not in self._cs_angle or not k.is_Integer:
                raise _Fallback
            ca, sa = self._cs_angle[a]
            ck, sk = self.K.one, self.K.zero
            for _ in range(abs(int(k))):
                ck, sk = ck * ca - sk * sa, sk * ca + ck * sa
            if k < 0:
                sk = -sk
            c, s = c * ck - s * sk, s * ck + c * sk
        return c, s

    def is_zero(self, e) -> bool:
        return not self.elem(e)

    def d(self, f, c):
        """``df/dc`` for ``f`` in ``K`` and a coordinate ``c`` (through ``t_c`` for an angle)."""
        if not f:
            return self.K.zero
        out = f.diff(self._sym[c])
        if c in self._t_of:
            t = self._sym[self._t_of[c]]
            out += f.diff(t) * (self.K.one + t**2) / 2
        return out

    # ranks
    def _values(self, rows):
        for _ in range(20):
            if self._point is None:
                self._point = tuple(QQ(self.rng.randint(-97, 97), self.rng.randint(1, 31)) for _ in self.gens)
            vals = [[_evaluate(x, self._point) if x else QQ(0) for x in row] for row in rows]
            if all(v is not None for row in vals for v in row):
                return vals
            self._point = None
        raise RuntimeError("no exact random point avoids the poles")

    def rank(self, vectors) -> int:
        """Generic rank (over the field of functions) of a list of column vectors, exactly.

        The rank at an exact random point is a lower bound; if it is below the number of vectors
        the rank is decided by elimination over ``K``.
        """
        return self.rank_rows([[self.elem(e) for e in v] for v in vectors])

    def rank_rows(self, rows) -> int:
        """:meth:`rank` of vectors already in ``K``."""
        rows = [list(r) for r in rows if any(r)]
        if not rows:
            return 0
        low = DomainMatrix(self._values(rows), (len(rows), len(rows[0])), QQ).rank()
        if low == min(len(rows), len(rows[0])):
            return low
        return DomainMatrix(rows, (len(rows), len(rows[0])), self.K).rank()


def _tidy(e: sp.Expr) -> sp.Expr:
    """A cheap normal form for brackets' entries (no trigonometric identities used)."""
    e = sp.sympify(e)
    return sp.cancel(e) if e.free_symbols else e


def _tidy_vector(v) -> sp.Matrix:
    return sp.Matrix([_tidy(e) for e in v])


def _bracket(X, Y, coords):
    return _tidy_vector(bracket(X, Y, coords))


def _simple(e: sp.Expr) -> sp.Expr:
    """A readable form for reports (trigonometric simplification)."""
    e = sp.sympify(e)
    if not e.free_symbols:
        return e
    s = sp.trigsimp(sp.cancel(e))
    return min((s, sp.factor(s), e), key=sp.count_ops)


# --- the flags ---------------------------------------------------------------------------------


class _GreedySpan:
    def __init__(self, ex: _Exact, n: int):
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
    ex = _Exact(system.coords, angle_coordinates(system), seed)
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
    ex = _Exact(system.coords, angle_coordinates(system), seed)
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


def _exact_point(ex: _Exact, point: Mapping):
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


def _rank_at(vectors, point, ex: _Exact | None = None, exact_point=None) -> int:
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
    ex = _Exact(coords, angle_coordinates(system))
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
            return Flag(tuple(dims), tuple(words), (), _names(point), "drops at the point")
        basis = list(zip(chosen, words))
        candidates = [(_bracket(a, b, coords), f"[{wa},{wb}]") for (a, wa), (b, wb) in itertools.combinations(basis, 2)]
    return Flag(tuple(dims), tuple(words), (), _names(point), generic.stopped)


def _names(point):
    return {str(k): str(v) for k, v in point.items()} if point is not None else None


# --- the Murray-Sastry distributions -------------------------------------------------------------


def _kvec(ex: _Exact, v) -> tuple:
    return tuple(ex.elem(e) for e in v)


def _kbracket(ex: _Exact, X, Y) -> tuple:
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


def _klie(ex: _Exact, h, Y) -> object:
    """``L_Y h`` in ``K`` for an expression ``h`` and a field ``Y`` given in ``K``."""
    f = ex.elem(h)
    return sum((ex.d(f, c) * y for c, y in zip(ex.coords, Y) if y), ex.K.zero)


def murray_sastry(f1, f2, coords, ex: _Exact) -> dict:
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


# --- transformations -----------------------------------------------------------------------------


def _zero_set(f: sp.Expr, coords) -> str:
    text = f"{sp.sstr(f)} = 0"
    syms = sorted(f.free_symbols & set(coords), key=str)
    if len(syms) == 1 and f.has(sp.sin, sp.cos, sp.tan):
        try:
            sols = sp.solveset(f, syms[0], sp.Interval.Lopen(-sp.pi, sp.pi))
            if isinstance(sols, sp.FiniteSet) and sols:
                text += f" ({syms[0]} = {', '.join(sp.sstr(s) for s in sorted(sols, key=lambda s: float(s)))} in (-pi, pi])"
        except Exception:  # solveset may give up on a factor; the factor itself is the answer
            pass
    return text


def verify_transform(system: DriftlessSystem, coordinates: Sequence, feedback: Sequence,
                     inputs: Sequence[sp.Symbol], source: str = "given", h1=None, h2=None) -> Transform:
    """Check exactly that ``x = φ(z)``, ``(v, w) = β(z, u)`` turn the system into the (2,n) chained form.

    As claim E1 does for (8): ``dφ/dt`` along ``z' = g1 u1 + g2 u2`` minus ``X1(φ) v + X2(φ) w``,
    every component an exact rational function of the half-angle tangents
    (:func:`~liealg.feedback.transformation_residual`); ``(v, w)`` linear in ``u``; the Jacobian
    and the feedback matrix generically invertible; their singular set factored.

    Examples
    --------
    >>> from liealg import models
    >>> (v, w), u = models.car_chained_feedback()
    >>> t = verify_transform(models.car(), models.car_chained_coordinates(), (v, w), u)
    >>> t.exact, t.singular
    (True, ('cos(phi) = 0 (phi = -pi/2, pi/2 in (-pi, pi])', 'cos(theta) = 0 (theta = -pi/2, pi/2 in (-pi, pi])'))
    """
    coords = system.coords
    n = system.dimension
    phi = sp.Matrix(list(coordinates))
    if phi.shape[0] != n:
        raise ValueError(f"the transformation has {phi.shape[0]} coordinates but the system has {n}")
    v, w = (sp.sympify(e) for e in feedback)
    u1, u2 = inputs
    target = chained(n).fields if n >= 2 else ()
    residual = tuple(transformation_residual(system, phi, target, (v, w), (u1, u2)))
    angles = sorted(angle_coordinates(system) | {a for a in coords for e in list(phi) + [v, w]
                                                  if any(t.has(a) for t in e.atoms(sp.sin, sp.cos, sp.tan, sp.cot, sp.sec, sp.csc))},
                    key=str)
    ex = _Exact(coords + (u1, u2), angles)
    if any(r != 0 for r in residual):
        # half_angle_rational can leave sines of combined angles (e.g. sin(3 (a - b))) unexpanded, so a
        # nonzero component is decided again by direct evaluation in QQ(z, t), which expands them
        zdot = sum((u * g for u, g in zip((u1, u2), system.fields)), sp.zeros(n, 1))
        xdot = jacobian(phi, coords) * zdot
        on_x = dict(zip(chained(n).coords, phi))
        rhs = sum((sp.Matrix(X).xreplace(on_x) * b for X, b in zip(target, (v, w))), sp.zeros(n, 1))
        residual = tuple(ex.K.to_sympy(ex.elem(xdot[i] - rhs[i])) for i in range(n))
    linear = all(ex.is_zero(e - sp.diff(e, u1) * u1 - sp.diff(e, u2) * u2) for e in (v, w))
    J = jacobian(phi, coords)
    detJ = _simple(J.det())
    G = sp.Matrix([[sp.diff(v, u1), sp.diff(v, u2)], [sp.diff(w, u1), sp.diff(w, u2)]])
    detG = _simple(G.det())
    detJ = sp.Integer(0) if ex.is_zero(detJ) else detJ
    detG = sp.Integer(0) if ex.is_zero(detG) else detG
    factors = []
    if detJ != 0 and detG != 0:
        factors = singular_factors(list(phi) + [sp.diff(v, u1), sp.diff(v, u2), sp.diff(w, u1), sp.diff(w, u2),
                                                1 / detJ, 1 / detG], coords)
    return Transform(tuple(phi), (v, w), (u1, u2), residual, linear, detJ, detG,
                     tuple(_zero_set(f, coords) for f in factors), tuple(factors), source, h1, h2)


_MAX_FAMILY = 80
"""Largest family of candidate functions for ``h2`` (monomials of degree <= 4 in few coordinates)."""


def _family(system: DriftlessSystem, degree: int) -> list:
    """Candidate functions for ``h2``: coordinates, sines and cosines of angles, or monomials."""
    coords = system.coords
    angles = sorted(angle_coordinates(system), key=str)
    if degree == 1:
        out = list(coords)
        for a in angles:
            out += [sp.cos(a), sp.sin(a)]
        return out
    plain = [c for c in coords if c not in angles]
    out = []
    for d in range(1, degree + 1):
        for combo in itertools.combinations_with_replacement(plain, d):
            out.append(sp.Mul(*combo))
    return out + [f for a in angles for f in (sp.cos(a), sp.sin(a))]


def _annihilated(ex: _Exact, fields, family, coords) -> list:
    """A basis (reduced echelon form over QQ) of the combinations ``Σ c_m ψ_m`` with ``L_Y h = 0`` for all ``Y``."""
    return _annihilated_terms([[ex.elem(lie_derivative(psi, Y, coords)) for psi in family] for Y in fields], family)


def _annihilated_terms(conditions, family) -> list:
    """Same, from the values ``L_Y ψ_m`` in ``K`` (one list per field ``Y``)."""
    equations = []
    for terms in conditions:
        common = None
        for t in terms:
            if t:
                common = t.denom if common is None else common.lcm(t.denom)
        if common is None:
            continue
        monomials: dict = {}
        for m, t in enumerate(terms):
            if not t:
                continue
            num = t.numer * common.exquo(t.denom)
            for monom, coeff in num.terms():
                monomials.setdefault(monom, [0] * len(family))[m] = sp.Rational(int(coeff.numerator), int(coeff.denominator))
        equations.extend(monomials.values())
    if not equations:
        null = [sp.eye(len(family))[:, m] for m in range(len(family))]
    else:
        null = sp.Matrix(equations).nullspace()
    if not null:
        return []
    R, _ = sp.Matrix.hstack(*null).T.rref()
    out = []
    for r in range(R.rows):
        if any(R.row(r)):
            out.append(sp.Add(*(c * psi for c, psi in zip(R.row(r), family))))
    return out


def _characteristic(ex: _Exact, basis):
    """The Cauchy characteristic ``{Y ∈ D : [Y, D] ⊂ D}`` of ``D = span(basis)`` (tuples over ``K``), generically.

    For ``Y = Σ c_j B_j`` the condition is ``Σ_j c_j [B_j, B_k] ∈ D`` for every ``k`` (the terms
    ``(B_k c_j) B_j`` lie in ``D``): linear in ``c`` over ``K``.  Returns the characteristic's basis
    as tuples over ``K``.
    """
    K, r, n = ex.K, len(basis), len(basis[0])
    B = DomainMatrix([list(b) for b in basis], (r, n), K)
    annihilators = [list(w) for w in B.nullspace().to_Matrix().tolist()] if r < n else []
    annihilators = [[K.from_sympy(e) for e in w] for w in annihilators]
    rows = []
    for k in range(r):
        brackets = [_kbracket(ex, basis[j], basis[k]) for j in range(r)]
        for w in annihilators:
            rows.append([sum((wi * bi for wi, bi in zip(w, brackets[j])), K.zero) for j in range(r)])
    if not rows or not any(any(row) for row in rows):
        return [tuple(b) for b in basis]
    null = DomainMatrix(rows, (len(rows), r), K).nullspace().to_Matrix().tolist()
    out = []
    for c in null:
        c = [K.from_sympy(e) for e in c]
        out.append(tuple(sum((cj * b[i] for cj, b in zip(c, basis)), K.zero) for i in range(n)))
    return out


def _h1_candidates(system: DriftlessSystem, ex: _Exact, limit: int = 30) -> list:
    """Candidates for ``h1``.  For ``n >= 4``, ``dh1`` must annihilate the Cauchy characteristic of
    ``Δ^(n-3)`` (intrinsic; ``span{e2, ..., e_(n-2)}`` in chained form, which ``dx1`` annihilates), so
    the candidates are the combinations of coordinates, sines and cosines that do: the coordinates
    among them first, then the others, then sums and differences of two.  For ``n = 3`` every
    ``h1`` with ``dh1`` nonzero on ``Δ`` works: the coordinates, sines and cosines."""
    coords, n = system.coords, system.dimension
    family = _family(system, 1)
    if n < 4:
        return family
    derived = derived_flag(system)
    if derived.dims != tuple(range(2, n + 1)):
        return family
    basis = [_kvec(ex, b) for b in derived.basis[: n - 1]]  # adapted: the first n - 1 span Δ^(n-3)
    char = _characteristic(ex, basis)
    A = _annihilated_terms([[_klie(ex, psi, Y) for psi in family] for Y in char], family)
    out = [a for a in A if a in coords] + [a for a in A if a not in coords]
    for a, b in itertools.combinations(A, 2):
        for h in (a + b, a - b):
            if len(out) >= limit:
                return out
            out.append(h)
    return out


def _normalised(g1, g2, h1, coords, ex):
    a = lie_derivative(h1, g1, coords)
    b = lie_derivative(h1, g2, coords)
    if not ex.is_zero(a):
        f1 = _tidy_vector(sp.Matrix(g1) / a)
        f2 = _tidy_vector(sp.Matrix(g2) - b * f1)
        return f1, f2
    if not ex.is_zero(b):
        return _tidy_vector(sp.Matrix(g2) / b), _tidy_vector(sp.Matrix(g1))
    return None


def construct_transform(system: DriftlessSystem, point: Mapping | None = None, seed: int = 0):
    """Murray and Sastry's construction with ``h1`` among simple functions and ``h2`` solved for linearly.

    Returns ``(transform, note, normalised)``: the first exact transformation found (preferring one
    that is regular at ``point`` when a point is given), a note saying how it was found or why none
    was, and the normalised fields ``(f1, f2, h1)`` it rests on (``None`` when none).
    """
    coords = system.coords
    n = system.dimension
    g1, g2 = (_tidy_vector(g) for g in system.fields)
    u1, u2 = _input_symbols(coords)
    if n == 2:
        v = g1[0] * u1 + g2[0] * u2
        w = g1[1] * u1 + g2[1] * u2
        t = verify_transform(system, coords, (v, w), (u1, u2), "constructed")
        if t.exact:
            return t, "n = 2: x = z and (v, w) = [g1 g2] u", None
        return None, "n = 2: the fields do not span the plane", None
    ex = _Exact(coords, angle_coordinates(system), seed)
    fallback, tried = None, []
    for h1 in _h1_candidates(system, ex):
        pair = _normalised(g1, g2, h1, coords, ex)
        if pair is None:
            continue
        f1, f2 = pair
        ms = murray_sastry(f1, f2, coords, ex)
        if ms["dims"][n - 2] != n - 1 or ms["full"] != n:
            tried.append(f"h1 = {h1}: span{{f2, ..., ad^{n - 2} f2}} has dimension {ms['dims'][n - 2]}")
            continue
        found = False
        for degree in (1, 3, 4):
            family = _family(system, degree)
            if len(family) > _MAX_FAMILY:
                break
            conditions = [[_klie(ex, psi, Y) for psi in family] for Y in ms["ad"][: n - 2]]
            for h2 in _annihilated_terms(conditions, family):
                if ex.rank([sp.Matrix([[sp.diff(h, c) for c in coords]]).T for h in (h1, h2)]) < 2:
                    continue
                if not _klie(ex, h2, ms["ad"][n - 2]):
                    continue
                chain = [h2]
                for _ in range(n - 2):
                    chain.append(_simple(lie_derivative(chain[-1], f1, coords)))
                x = [h1] + list(reversed(chain))
                v = _simple(lie_derivative(h1, g1, coords)) * u1 + _simple(lie_derivative(h1, g2, coords)) * u2
                w = _simple(lie_derivative(x[1], g1, coords)) * u1 + _simple(lie_derivative(x[1], g2, coords)) * u2
                t = verify_transform(system, x, (v, w), (u1, u2), "constructed", h1, h2)
                if not t.exact:
                    continue
                found = True
                note = f"Murray-Sastry construction with h1 = {h1}, h2 = {h2}"
                if point is None or t.singular_at(point) is False:
                    return t, note, (f1, f2, h1)
                fallback = fallback or (t, note + " (singular at the point; no candidate regular there)", (f1, f2, h1))
                break
            if found:
                break
        if not found:
            tried.append(f"h1 = {h1}: no h2 among coordinates, sines, cosines and monomials of degree <= 4")
    if fallback:
        return fallback
    return None, "no h1, h2 found among the candidate functions (" + "; ".join(tried[:4]) + (", ..." if len(tried) > 4 else "") + ")", None


def _input_symbols(coords):
    names = {c.name for c in coords}
    if "u1" in names or "u2" in names:
        raise ValueError("the inputs are called u1, u2: rename the coordinates u1, u2")
    return sp.symbols("u1 u2", real=True)


# --- the test ------------------------------------------------------------------------------------


def _sample_on(f: sp.Expr, ex: _Exact, rng):
    """An exact point with ``f = 0``: one variable (a coordinate or a half-angle tangent) a rational
    root, the others random rationals; angles are ``2 atan(t)``.  ``None`` if no rational root turns up."""
    num = ex.elem(f).numer.as_expr()
    angle_of = dict(zip(ex.tsyms, ex.angles))
    syms = sorted(num.free_symbols, key=lambda g: (g not in angle_of, str(g)))
    for _ in range(3):
        for var in syms:
            others = {g: sp.Rational(rng.randint(-9, 9), rng.randint(1, 5)) for g in ex.gens if g != var}
            roots = [r for r in sp.Poly(num.subs({g: v for g, v in others.items() if g in syms}), var).ground_roots()
                     if r.is_Rational]
            if not roots:
                continue
            values = dict(others)
            values[var] = roots[0]
            point = {}
            for c in ex.coords:
                if c in ex.angles:
                    t = values[ex.tsyms[ex.angles.index(c)]]
                    point[c] = 2 * sp.atan(t) if t else sp.Integer(0)
                else:
                    point[c] = values[c]
            return point
    return None


def _lie_regular_at(system, point, n):
    dims = filtration_at(system, point).dims
    return tuple(dims[: n - 1]) == tuple(range(2, n + 1)), dims


def _candidate_factors(basis, coords) -> list:
    det = sp.Matrix.hstack(*basis).det()
    num, _ = sp.fraction(sp.together(_to_sin_cos(sp.trigsimp(sp.cancel(det)))))
    num = sp.trigsimp(num)
    if not num.free_symbols:
        return []
    out = []
    for f, _ in sp.factor_list(num)[1]:
        if f.free_symbols & set(coords):
            out.append(f)
    return out


def _singular_set(system, lie: Flag, derived: Flag, seed: int):
    """Verified zero sets where a flag drops, and the fields' poles.

    Off the zero set of ``det`` of a flag's adapted basis the flag is regular (the first ``i + 2``
    vectors are independent there); each irreducible factor of that determinant is tested at an
    exact point of its zero set, and kept only where the flag really drops.
    """
    coords, n = system.coords, system.dimension
    ex = _Exact(coords, angle_coordinates(system), seed)
    rng = random.Random(seed + 7)
    singular, notes = [], []
    for f in singular_factors([e for g in system.fields for e in g], coords):
        singular.append(f"{_zero_set(f, coords)} (fields undefined)")
    target = tuple(range(2, n + 1))
    for flag, label in ((lie, "Lie flag"), (derived, "derived flag")):
        for f in _candidate_factors(flag.basis, coords):
            where = _zero_set(f, coords)
            pt = _sample_on(f, ex, rng)
            if pt is None:
                singular.append(f"{where} (candidate: det of the {label}'s basis vanishes; no exact point found to check)")
                continue
            shown = ", ".join(f"{k}={v}" for k, v in _names(pt).items())
            try:
                if label == "Lie flag":
                    dims = tuple(filtration_at(system, pt).dims)
                    regular = dims[: n - 1] == target
                else:
                    dims = derived_flag_at(system, pt, derived).dims
                    regular = dims == target
            except ValueError:
                notes.append(f"{where}: the sample point {shown} is outside the fields' domain ({label} not checked)")
                continue
            if regular:
                notes.append(f"{where}: the {label} is regular at {shown} (a factor of this basis only): dropped")
            else:
                singular.append(f"{where} ({label} drops: dims {dims} at {shown})")
    return tuple(singular), tuple(notes)


def chained_form(system: DriftlessSystem, point: Mapping | None = None, transform=None, seed: int = 0,
                 construct: bool = True) -> ChainedReport:
    """Whether a 2-input system is feedback-equivalent to the (2,n) chained form, generically and at ``point``.

    Parameters
    ----------
    system : DriftlessSystem
        Exactly two fields; polynomial, rational or trigonometric (as :mod:`~liealg.rational_chart` takes).
    point : mapping, optional
        Coordinate -> exact value; coordinates left out take random rational values (noted).
    transform : tuple, optional
        ``(coordinates, (v, w), (u1, u2))`` to verify instead of constructing one.
    construct : bool
        Whether to search for a transformation when none is given.

    Examples
    --------
    >>> import sympy as sp
    >>> x, y, p, q, z = sp.symbols("x y p q z")
    >>> hc = DriftlessSystem((x, y, p, q, z), (sp.Matrix([1, p, q, 0, q**2]), sp.Matrix([0, 0, 0, 1, 0])))
    >>> r = chained_form(hc)
    >>> r.convertible, r.reason
    (False, 'the derived flag has growth (2, 3, 5), not (2, 3, 4, 5)')
    """
    if system.inputs != 2:
        raise ValueError(f"chained form needs exactly 2 fields, got {system.inputs}")
    n = system.dimension
    coords = system.coords
    target = tuple(range(2, n + 1))
    want = f"({', '.join(map(str, target))})"
    try:
        rational_chart(system)
    except NotRational as exc:
        return ChainedReport(n, None, f"undecided: the fields are not rational or trigonometric over QQ ({exc})",
                             (), (), None, None, _names(point), construction="no transformation constructed: undecided")
    ex = _Exact(coords, angle_coordinates(system), seed)
    conditions, notes = [], []
    rank = ex.rank([_tidy_vector(g) for g in system.fields])
    conditions.append(Condition("rank of span{g1, g2} is 2", rank == 2, "generic", (), f"rank {rank}"))
    derived = derived_flag(system, seed)
    lie = lie_flag(system, seed)
    conditions.append(Condition(f"derived flag growth {want}", derived.dims == target, "generic", (),
                                f"dims {derived.dims}"))
    conditions.append(Condition(f"Lie flag growth {want}", lie.dims == target, "generic", (), f"dims {lie.dims}"))
    if n == 1:
        reason = "rank of span{g1, g2} is at most 1 on R^1"
        convertible = False
    elif rank < 2:
        convertible, reason = False, f"the fields span a distribution of rank {rank}, not 2"
    elif derived.dims != target:
        convertible, reason = False, f"the derived flag has growth {derived.dims}, not {want}"
    elif lie.dims != target:
        convertible, reason = False, f"the Lie flag has growth {lie.dims}, not {want}"
    else:
        convertible = True
        reason = ("n = 2: the fields span the plane, which is the (2,2) chained form" if n == 2 else
                  f"derived flag and Lie flag both have growth {want} generically (Murray 1994)")
    singular = ()
    if convertible:
        singular, more = _singular_set(system, lie, derived, seed)
        notes.extend(more)
        for i, label in ((1, "derived flag"), (2, "Lie flag")):
            fails = tuple(s.split(" (")[0] for s in singular if f"({label} drops" in s or "fields undefined" in s)
            conditions[i] = Condition(conditions[i].name, True, "generic", fails, conditions[i].detail)
    # Murray-Sastry, for the fields as given
    if n >= 3 and rank == 2:
        ms = murray_sastry(system.fields[0], system.fields[1], coords, ex)
        conditions.extend(_ms_conditions(ms, n, "fields as given"))
    # at the point
    convertible_at = point_singular = None
    derived_at = lie_at = None
    full_point = None
    first_point = len(conditions)
    if point is not None:
        full_point, more = _complete_point(system, point, seed)
        notes.extend(more)
        shown = "at the point " + ", ".join(f"{k}={v}" for k, v in _names(point).items())
        undefined = any(sp.sympify(e).subs(full_point).has(sp.zoo, sp.oo, sp.nan) for g in system.fields for e in g)
        if undefined:
            conditions.append(Condition("fields defined", False, shown, (), "a component has a pole at the point"))
            convertible_at, point_singular = False, True
        else:
            fa = filtration_at(system, full_point, seed=seed)
            lie_at = Flag(tuple(fa.dims), tuple(w for w, _ in fa.brackets), (), _names(point), fa.stopped)
            lie_dims = tuple(fa.dims[: max(n - 1, 1)])
            lie_ok = lie_dims == target and fa.dims[0] == 2
            derived_at = derived_flag_at(system, full_point, derived)
            derived_ok = derived_at.dims == target
            conditions.append(Condition("rank of span{g1, g2} is 2", fa.dims[0] == 2, shown, (), f"rank {fa.dims[0]}"))
            conditions.append(Condition(f"derived flag growth {want}", derived_ok, shown, (),
                                        f"dims {derived_at.dims}" + (" (drops here)" if derived_at.stopped == "drops at the point" else "")))
            conditions.append(Condition(f"Lie flag growth {want}", lie_ok, shown, (), f"dims {tuple(fa.dims)}"))
            convertible_at = bool(convertible) and lie_ok and derived_ok if convertible is not None else None
            point_singular = bool(convertible) and not (lie_ok and derived_ok)
    # the transformation
    t, construction = None, ""
    if transform is not None:
        coordinates, feedback, inputs = transform
        t = verify_transform(system, coordinates, feedback, inputs, "given")
        construction = "given: " + ("verified exactly" if t.exact else "NOT a transformation to chained form")
    elif construct and convertible:
        t, construction, normalised = construct_transform(system, full_point, seed)
        if t is None:
            construction = "no transformation constructed: " + construction
        elif normalised is not None:
            f1, f2, h1 = normalised
            ms = murray_sastry(f1, f2, coords, ex)
            after = _ms_conditions(ms, n, f"after the feedback found, h1 = {h1}", "f")
            conditions[first_point:first_point] = after
    elif construct:
        construction = ("no transformation constructed: the conditions fail" if convertible is False
                        else "no transformation constructed: undecided")
    if t is not None and t.singular:
        singular = tuple(singular) + tuple(f"{s} (transformation singular)" for s in t.singular
                                           if f"{s} (fields undefined)" not in singular)
    t_at = t.singular_at(full_point) if (t is not None and full_point is not None) else None
    return ChainedReport(n, convertible, reason, tuple(conditions), tuple(singular), derived, lie, _names(point),
                         convertible_at, point_singular, derived_at, lie_at, t, t_at, construction, tuple(notes))


def _ms_conditions(ms, n, label, f="g"):
    dims_ok = all(d == k + 1 for k, d in enumerate(ms["dims"])) and ms["full"] == n
    out = [Condition(f"Murray-Sastry ({label}): dim span{{{f}2, ..., ad_{f}1^k {f}2}} = k + 1 (k <= {n - 2}), "
                     f"and with {f}1 spans R^{n}",
                     dims_ok, "generic", (), f"dims {tuple(ms['dims'])}, with {f}1: {ms['full']}")]
    for k in range(n - 1):
        inv = ms["involutive"][k]
        detail = "dimension not k + 1" if inv is None else (
            f"{ms['failing'][k].replace('f2', f + '2')} leaves the span" if inv is False else "")
        role = " (h2 annihilates it)" if k == n - 3 else (" (h1 annihilates it)" if k == n - 2 else "")
        out.append(Condition(f"Murray-Sastry ({label}): span{{{f}2, ..., ad_{f}1^{k} {f}2}} involutive{role}",
                             inv, "generic", (), detail))
    return out


def _complete_point(system, point, seed):
    rng = random.Random(seed + 1)
    full, notes = dict(point), []
    used = set().union(*(e.free_symbols for g in system.fields for e in g))
    for c in system.coords:
        if c not in full:
            if c in used:
                full[c] = sp.Rational(rng.randint(-97, 97), rng.randint(1, 31))
                notes.append(f"{c} not given: it took the random value {full[c]} (seed {seed + 1})")
            else:
                full[c] = sp.Integer(0)
    return full, notes
