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
form of Tilbury, Murray and Sastry 1995 and Bushnell, Tilbury and Sastry 1995).  ``Δ`` is feedback-equivalent to the
(2,n) chained form on a neighbourhood of ``p`` if and only if, near ``p``,
``dim Δ^(i) = dim E_i = i + 2`` for ``i = 0, ..., n - 2``.

So the generic verdict is: the three conditions ``rank Δ = 2``, derived flag of growth
``(2, 3, ..., n)`` and Lie flag of growth ``(2, 3, ..., n)`` hold at a generic point (exact ranks
over the field of functions); the equivalence then holds near every point off the *singular set*,
where one of the flags drops.  At a point ``p`` it holds iff the Lie flag at ``p`` has growth
``(2, ..., n)`` (then, since ``E_i(p) ⊂ Δ^(i)(p)`` and the generic dimension bounds every point,
the derived flag is regular at ``p`` too).  A Goursat point (derived flag regular) where the Lie
flag drops, such as the trailer system with a trailer perpendicular to the one before, is *not*
a point where a chained form exists.

**Singular set.** Off the points where the Lie flag drops, the system is convertible near every point
(and there the derived flag is regular too).  :mod:`liealg.chained_form.singularities` computes that set intrinsically:
its hypersurfaces, each decided exactly (or, for a factor of higher degree in every variable,
probabilistically with a stated bound), and its lower-dimensional rest as common zeros of minors.  A
transformation's own singularities (where its Jacobian or feedback is not invertible) are reported apart.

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
(intrinsic: ``span{e2, ..., e_(n-2)}`` in chained form).  :func:`~liealg.chained_form.transform.construct_transform`
tries ``h1`` among the combinations of coordinates, sines and cosines that do (coordinates first, then sums and
differences of two: this finds the trailer's position ``x - cos θ1`` for the 1-trailer system), then
solves *linearly* for ``h2`` in a finite family of functions
(coordinates, sines and cosines; then monomials of degree <= 2, 3, 4 in the non-angle coordinates,
while there are at most 80 of them); with a point, the first candidate regular at the point is kept
(without one, the origin is preferred); every candidate is verified exactly like a user's
transformation (:func:`~liealg.chained_form.transform.verify_transform`, the method of claim E1).  When the
families hold no ``h2`` it says so: the system may still be convertible (the verdict is the theorem's).

Exactness: every rank and zero test is exact in the field ``QQ(z, t)`` (each angle through its half-angle
tangent ``t``; python-flint polynomials, :mod:`liealg.lie.function_field`); independence is decided by
fraction-free elimination, with no random point in the decision.

References
----------
R. M. Murray, S. S. Sastry, "Nonholonomic motion planning: steering using sinusoids", IEEE TAC 38(5), 1993.
R. M. Murray, "Nilpotent bases for a class of nonintegrable distributions with applications to trajectory
generation for nonholonomic systems", Math. Control Signals Systems 7, 1994.
D. Tilbury, R. M. Murray, S. S. Sastry, "Trajectory generation for the N-trailer problem using Goursat
normal form", IEEE TAC 40(5), 1995.
L. Bushnell, D. Tilbury, S. S. Sastry, "Steering three-input nonholonomic systems: the fire truck example",
IJRR 14(4), 1995 (Goursat and extended Goursat normal forms).

The pieces: :mod:`liealg.lie.function_field` (exact zero tests and generic ranks),
:mod:`liealg.chained_form.singularities`,
:mod:`liealg.lie.flags` (the two flags and the Murray-Sastry distributions) and
:mod:`liealg.chained_form.transform` (verifying and constructing the transformation); this module
holds the test and its report, and its public names are importable from here as before.

Examples
--------
>>> from liealg.models import unicycle
>>> report = chained_form(unicycle())
>>> report.convertible, [str(c) for c in report.transform.coordinates]
(True, ['x', 'tan(theta)', 'y'])
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import sympy as sp

from ..lie.fields import DriftlessSystem
from ..lie.filtration import filtration_at
from ..lie.flags import Flag, derived_flag, derived_flag_at, lie_flag, murray_sastry, system_field
from ..lie.function_field import NotInField
from .singularities import SingularSet, singular_set
from .transform import Transform, construct_transform, regular_at, verify_transform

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
    """Zero sets (strings) where the fields are undefined or the Lie flag drops (the system's own
    singular set, :attr:`singular_set`), then those of the transformation, marked ``(transformation singular)``."""
    derived: Flag | None
    """The generic derived flag."""
    lie: Flag | None
    """The generic Lie flag (Definition 1's filtration)."""
    point: dict | None = None
    """The point (``{coordinate: exact value}``, every coordinate), or ``None``."""
    convertible_at_point: bool | None = None
    """At the point: a chained form exists on a neighbourhood of it."""
    point_singular: bool | None = None
    """Whether the point is singular (a flag drops there, or the fields are undefined)."""
    derived_at: Flag | None = None
    """The derived flag at the point."""
    lie_at: Flag | None = None
    """The Lie flag at the point (from :func:`~liealg.lie.filtration.filtration_at`)."""
    transform: Transform | None = None
    """The transformation given or constructed (checked exactly), or ``None``."""
    transform_singular_at_point: bool | None = None
    """Whether the transformation is singular at the point (``None``: no point or no transformation)."""
    construction: str = ""
    """How the transformation was obtained, or why none was constructed."""
    notes: tuple = field(default_factory=tuple)
    """Remarks: coordinates completed with 0, how the singular set was decided, cross-checks."""
    singular_set: SingularSet | None = None
    """The system's singular set with the check behind each part (:mod:`liealg.chained_form.singularities`)."""
    tried: tuple = ()
    """The :class:`~liealg.chained_form.transform.Candidate` s the construction tried, in order."""


# --- the test ------------------------------------------------------------------------------------


def _names(point):
    """A point with its names and values as strings (for the messages of the test)."""
    return {str(k): str(v) for k, v in point.items()} if point is not None else None


def _point_text(point) -> str:
    return ", ".join(f"{k}={v}" for k, v in _names(point).items())


def _singular_strings(S: SingularSet) -> tuple:
    out = [f"{p} (fields undefined)" for p in S.poles]
    for c in S.components:
        where = f" at {_point_text(c.point)}" if c.point else ""
        dims = f": dims {c.lie_dims}{where}" if c.lie_dims else ""
        strength = "" if c.strength == "exact" else f"; {c.strength}, error probability <= {c.bound:.2g}"
        out.append(f"{c.zero_set} (Lie flag drops{dims}{strength})")
        if c.derived_dims is not None and c.point is not None and c.derived_dims != tuple(range(2, len(c.point) + 1)):
            out.append(f"{c.zero_set} (derived flag drops: dims {c.derived_dims}{where})")
    for r in S.residual:
        if r.empty or not r.polynomials:
            continue
        shown = ", ".join(_short(p) for p in r.polynomials[:4]) + (", ..." if len(r.polynomials) > 4 else "")
        exact = "" if r.exact else "; contained in this set"
        out.append(f"{shown} all = 0 (E_{r.level} may drop there: codimension >= 2{exact})")
    return tuple(out)


def _short(e, width: int = 80) -> str:
    text = sp.sstr(e)
    if len(text) <= width:
        return text
    return f"{text[:width]}... [{len(text)} characters]"


def _pole_factors(system, F) -> list:
    """Readable factors of the fields' denominators (where a field is undefined), with their zero sets."""
    from .transform import zero_set_text

    seen, out = set(), []
    for g in system.fields:
        for e in g:
            x = F.elem(e)
            if not x or x.den.is_constant():
                continue
            _, _, den = F.factors(x)
            for f in den:
                z = zero_set_text(f, system.coords)
                if z not in seen:
                    seen.add(z)
                    out.append(z)
    return out


def chained_form(
    system: DriftlessSystem,
    point: Mapping | None = None,
    transform=None,
    seed: int = 0,
    construct: bool = True,
    deadline: float | None = None,
) -> ChainedReport:
    """Whether a 2-input system is feedback-equivalent to the (2,n) chained form, generically and at ``point``.

    Parameters
    ----------
    system : DriftlessSystem
        Exactly two fields; polynomial, rational or trigonometric (sines and cosines of integer
        combinations of coordinates).
    point : mapping, optional
        Coordinate -> exact value; a coordinate left out is 0 (said in :attr:`ChainedReport.notes`).
    transform : tuple, optional
        ``(coordinates, (v, w), (u1, u2))`` to verify instead of constructing one.
    construct : bool
        Whether to search for a transformation when none is given.
    deadline : float, optional
        ``time.perf_counter()`` value after which the construction tries no new candidate.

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
    notes: list = []
    full_point = None
    if point is not None:
        full_point = {c: sp.sympify(point.get(c, 0)) for c in coords}
        missing = [str(c) for c in coords if c not in point]
        if missing:
            notes.append(f"coordinates not given are 0: {', '.join(missing)}")
    try:
        F = system_field(system, seed)
        G = [F.vector(g) for g in system.fields]
    except NotInField as exc:
        return ChainedReport(
            n,
            None,
            f"undecided: the fields are not rational or trigonometric over QQ ({exc})",
            (),
            (),
            None,
            None,
            full_point,
            construction="no transformation constructed: undecided",
            notes=tuple(notes),
        )
    conditions = []
    rank = F.rank_rows(G)
    conditions.append(Condition("rank of span{g1, g2} is 2", rank == 2, "generic", (), f"rank {rank}"))
    derived = derived_flag(system, seed, F)
    lie = lie_flag(system, seed, F)
    conditions.append(
        Condition(f"derived flag growth {want}", derived.dims == target, "generic", (), f"dims {derived.dims}")
    )
    conditions.append(Condition(f"Lie flag growth {want}", lie.dims == target, "generic", (), f"dims {lie.dims}"))
    if n == 1:
        convertible, reason = False, "rank of span{g1, g2} is at most 1 on R^1"
    elif rank < 2:
        convertible, reason = False, f"the fields span a distribution of rank {rank}, not 2"
    elif derived.dims != target:
        convertible, reason = False, f"the derived flag has growth {derived.dims}, not {want}"
    elif lie.dims != target:
        convertible, reason = False, f"the Lie flag has growth {lie.dims}, not {want}"
    else:
        convertible = True
        reason = (
            "n = 2: the fields span the plane, which is the (2,2) chained form"
            if n == 2
            else f"derived flag and Lie flag both have growth {want} generically (Murray 1994)"
        )
    poles = _pole_factors(system, F)
    S = None
    singular: tuple = tuple(f"{p} (fields undefined)" for p in poles)
    if convertible:
        S = singular_set(system, F, seed, poles, derived)
        singular = _singular_strings(S)
        for c in S.regular:
            notes.append(f"{c.zero_set}: the Lie flag is regular on it ({c.how}): not singular")
        fails = tuple(x.split(" (")[0] for x in singular)
        conditions[2] = Condition(conditions[2].name, True, "generic", fails, conditions[2].detail)
        dfails = tuple(x.split(" (")[0] for x in singular if "derived flag drops" in x or "fields undefined" in x)
        conditions[1] = Condition(conditions[1].name, True, "generic", dfails, conditions[1].detail)
    if n >= 3 and rank == 2:
        ms = murray_sastry(G[0], G[1], F)
        conditions.extend(_ms_conditions(ms, n, "fields as given"))
    # at the point
    convertible_at = point_singular = None
    derived_at = lie_at = None
    first_point = len(conditions)
    if full_point is not None:
        shown = "at the point " + _point_text(point)
        undefined = any(F.value_at(x, full_point) is None for g in G for x in g if x)
        if undefined:
            conditions.append(Condition("fields defined", False, shown, (), "a component has a pole at the point"))
            convertible_at, point_singular = False, True
        else:
            fa = filtration_at(system, full_point, seed=seed)
            lie_at = Flag(tuple(fa.dims), tuple(w for w, _ in fa.brackets), (), dict(full_point), fa.stopped)
            lie_ok = tuple(fa.dims[: max(n - 1, 1)]) == target and fa.dims[0] == 2
            derived_at = derived_flag_at(system, full_point, derived)
            derived_ok = derived_at.dims == target
            conditions.append(Condition("rank of span{g1, g2} is 2", fa.dims[0] == 2, shown, (), f"rank {fa.dims[0]}"))
            conditions.append(
                Condition(
                    f"derived flag growth {want}",
                    derived_ok,
                    shown,
                    (),
                    f"dims {derived_at.dims}" + (" (drops here)" if derived_at.stopped == "drops at the point" else ""),
                )
            )
            conditions.append(Condition(f"Lie flag growth {want}", lie_ok, shown, (), f"dims {tuple(fa.dims)}"))
            convertible_at = bool(convertible) and lie_ok and derived_ok if convertible is not None else None
            point_singular = bool(convertible) and not (lie_ok and derived_ok)
    # the transformation
    t, construction, tried = None, "", ()
    if transform is not None:
        coordinates, feedback, inputs = transform
        t = verify_transform(system, coordinates, feedback, inputs, "given")
        construction = "given: " + ("verified exactly" if t.exact else "NOT a transformation to chained form")
    elif construct and convertible:
        tried_list: list = []
        t, construction, normalised = construct_transform(system, full_point, seed, deadline, tried=tried_list)
        tried = tuple(tried_list)
        if t is None:
            construction = "no transformation constructed: " + construction
        elif normalised is not None:
            conditions[first_point:first_point] = _ms_implied(n, f"after the feedback found, h1 = {t.h1}")
    elif construct:
        construction = (
            "no transformation constructed: the conditions fail"
            if convertible is False
            else "no transformation constructed: undecided"
        )
    if t is not None and t.singular:
        singular = tuple(singular) + tuple(
            f"{x} (transformation singular)" for x in t.singular if f"{x} (fields undefined)" not in singular
        )
    t_at = None
    if t is not None and full_point is not None and t.exact_parts:
        t_at = not regular_at(t, full_point)[0]
    return ChainedReport(
        n,
        convertible,
        reason,
        tuple(conditions),
        tuple(singular),
        derived,
        lie,
        full_point,
        convertible_at,
        point_singular,
        derived_at,
        lie_at,
        t,
        t_at,
        construction,
        tuple(notes),
        S,
        tried,
    )


def _ms_implied(n, label, f="f"):
    """The Murray-Sastry conditions for the normalised fields of a constructed (exactly verified)
    transformation: each ``ad_f1^k f2`` was independent of the lower ones at an exact point (a proof), and
    each ``span{f2, ..., ad^k f2}`` is involutive because ``x1`` and ``x_(k+3), ..., x_n`` are ``n - k - 1``
    independent first integrals of it (in the chained coordinates it is ``span{e2, ..., e_(k+2)}``), the
    two largest ones checked directly (``h1``, ``h2`` verified as first integrals)."""
    out = [
        Condition(
            f"Murray-Sastry ({label}): dim span{{{f}2, ..., ad_{f}1^k {f}2}} = k + 1 (k <= {n - 2}), "
            f"and with {f}1 spans R^{n}",
            True,
            "generic",
            (),
            f"dims {tuple(range(1, n))}, with {f}1: {n} (independent at an exact point)",
        )
    ]
    for k in range(n - 1):
        role = " (h2 annihilates it)" if k == n - 3 else (" (h1 annihilates it)" if k == n - 2 else "")
        how = (
            "h1, h2 checked exactly as first integrals"
            if k == n - 3
            else "h1 checked exactly as a first integral"
            if k == n - 2
            else f"x1, x{k + 3}..x{n} of the exact transformation are first integrals"
        )
        out.append(
            Condition(
                f"Murray-Sastry ({label}): span{{{f}2, ..., ad_{f}1^{k} {f}2}} involutive{role}",
                True,
                "generic",
                (),
                how,
            )
        )
    return out


def _ms_conditions(ms, n, label, f="g"):
    dims_ok = all(d == k + 1 for k, d in enumerate(ms["dims"])) and ms["full"] == n
    out = [
        Condition(
            f"Murray-Sastry ({label}): dim span{{{f}2, ..., ad_{f}1^k {f}2}} = k + 1 (k <= {n - 2}), "
            f"and with {f}1 spans R^{n}",
            dims_ok,
            "generic",
            (),
            f"dims {tuple(ms['dims'])}, with {f}1: {ms['full']}",
        )
    ]
    for k in range(n - 1):
        inv = ms["involutive"][k]
        detail = (
            "dimension not k + 1"
            if inv is None
            else (f"{ms['failing'][k].replace('f2', f + '2')} leaves the span" if inv is False else "")
        )
        role = " (h2 annihilates it)" if k == n - 3 else (" (h1 annihilates it)" if k == n - 2 else "")
        out.append(
            Condition(
                f"Murray-Sastry ({label}): span{{{f}2, ..., ad_{f}1^{k} {f}2}} involutive{role}",
                inv,
                "generic",
                (),
                detail,
            )
        )
    return out
