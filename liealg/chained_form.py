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
(intrinsic: ``span{e2, ..., e_(n-2)}`` in chained form).  :func:`~liealg.chained_transform.construct_transform` tries ``h1``
among the combinations of coordinates, sines and cosines that do (coordinates first, then sums and
differences of two: this finds the trailer's position ``x - cos θ1`` for the 1-trailer system), then
solves *linearly* for ``h2`` in a finite family of functions
(coordinates, sines and cosines; then monomials of degree <= 3, then 4, in the non-angle coordinates,
while there are at most 80 of them);
every candidate is verified exactly like a user's transformation (:func:`~liealg.chained_transform.verify_transform`,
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

The pieces: :mod:`liealg.function_field` (exact zero tests and generic ranks),
:mod:`liealg.flags` (the two flags and the Murray-Sastry distributions) and
:mod:`liealg.chained_transform` (verifying and constructing the transformation); this module
holds the test and its report, and its public names are importable from here as before.

Examples
--------
>>> from liealg.models import unicycle
>>> report = chained_form(unicycle())
>>> report.convertible, [str(c) for c in report.transform.coordinates]
(True, ['x', 'tan(theta)', 'y'])
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import Mapping

import sympy as sp

from .feedback import singular_factors
from .fields import DriftlessSystem
from .filtration import filtration_at
from .flags import Flag, _names, derived_flag, derived_flag_at, lie_flag, murray_sastry
from .function_field import ExactFunctions, _tidy_vector
from .chained_transform import Transform, _zero_set, construct_transform, verify_transform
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
    """The point as given (``{coordinate: exact value}``, sympy), or ``None``."""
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


# --- the test ------------------------------------------------------------------------------------


def _sample_on(f: sp.Expr, ex: ExactFunctions, rng):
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
    ex = ExactFunctions(coords, angle_coordinates(system), seed)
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
                             (), (), None, None, _as_given(point), construction="no transformation constructed: undecided")
    ex = ExactFunctions(coords, angle_coordinates(system), seed)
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
            lie_at = Flag(tuple(fa.dims), tuple(w for w, _ in fa.brackets), (), dict(point), fa.stopped)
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
    return ChainedReport(n, convertible, reason, tuple(conditions), tuple(singular), derived, lie, _as_given(point),
                         convertible_at, point_singular, derived_at, lie_at, t, t_at, construction, tuple(notes))


def _as_given(point):
    return dict(point) if point is not None else None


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
