"""A change of coordinates and inputs to the (2,n) chained form: verified exactly, or constructed.

:func:`verify_transform` checks a given ``x = φ(z)``, ``(v, w) = β(z) u`` as claim E1 does for (8);
:func:`construct_transform` builds one by Murray and Sastry's method (``h1`` and ``h2`` first
integrals found by linear algebra in finite families of functions; see :mod:`liealg.chained_form`
for the theorem) and verifies it the same way.  All the work is exact, in the field of functions of
:mod:`liealg.function_field`; expressions are made readable only for the result.
"""
from __future__ import annotations

import itertools
import random
import time
from dataclasses import dataclass
from dataclasses import field as _field
from typing import Mapping, Sequence

import flint
import sympy as sp

from .fields import DriftlessSystem
from .flags import murray_sastry
from .function_field import FunctionField, NotInField, angle_symbols

__all__ = ["Transform", "verify_transform", "construct_transform", "input_symbols", "Candidate"]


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
    """``dφ/dt - X1(φ) v - X2(φ) w`` along the system, exact (all 0 iff exact)."""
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
    function_field: FunctionField | None = _field(default=None, compare=False, repr=False)
    """The exact field the checks ran in (its elements: :attr:`exact_parts`)."""
    exact_parts: dict = _field(default_factory=dict, compare=False, repr=False)
    """The map, the feedback matrix and the two determinants as elements of :attr:`field`."""

    @property
    def exact(self) -> bool:
        """The transformation maps the system onto the chained form identically, with a
        generically invertible Jacobian and feedback."""
        return (all(r == 0 for r in self.residual) and self.linear_in_inputs
                and self.det_jacobian != 0 and self.det_feedback != 0)

    def singular_at(self, point: Mapping) -> bool | None:
        """Whether ``point`` lies where the transformation is singular (exact), ``None`` if undecided."""
        if not self.exact_parts or self.function_field is None:
            return None
        return not regular_at(self, point)[0]


def regular_at(t: Transform, point: Mapping) -> tuple:
    """``(regular, reason)``: whether the map and the feedback are defined and invertible at ``point``."""
    F, parts = t.function_field, t.exact_parts
    full = {c: point.get(c, 0) for c in F.coords}
    for k, e in enumerate(parts["phi"], 1):
        if F.value_at(e, full) is None:
            return False, f"x{k} is undefined there"
    for e in parts["G"]:
        if F.value_at(e, full) is None:
            return False, "the feedback is undefined there"
    if F.value_at(parts["detJ"], full) in (None, 0):
        return False, "det dx/dz = 0 there"
    if F.value_at(parts["detG"], full) in (None, 0):
        return False, "det d(v,w)/du = 0 there"
    return True, "regular"


def input_symbols(coords: Sequence[sp.Symbol]) -> tuple:
    """The input symbols ``(u1, u2)``, or the first free pair of ``(u_1, u_2)``, ``(mu1, mu2)``, ...
    when a coordinate already has one of these names (a coordinate is never mistaken for an input)."""
    names = {c.name for c in coords}
    for a, b in (("u1", "u2"), ("u_1", "u_2"), ("mu1", "mu2"), ("input1", "input2")):
        if a not in names and b not in names:
            return sp.symbols(f"{a} {b}", real=True)
    k = 1
    while f"in{k}_1" in names or f"in{k}_2" in names:
        k += 1
    return sp.symbols(f"in{k}_1 in{k}_2", real=True)


def _det(M: list, K):
    """Determinant over ``K`` by Gaussian elimination (``M`` square, entries in ``K``)."""
    M = [list(r) for r in M]
    n = len(M)
    det = K.one
    for k in range(n):
        piv = next((i for i in range(k, n) if M[i][k]), None)
        if piv is None:
            return K.zero
        if piv != k:
            M[k], M[piv] = M[piv], M[k]
            det = -det
        det = det * M[k][k]
        inv = M[k][k].inverse()
        for i in range(k + 1, n):
            if M[i][k]:
                f = M[i][k] * inv
                M[i] = [a - f * b if b else a for a, b in zip(M[i], M[k])]
    return det


def _transform_field(system: DriftlessSystem, exprs: Sequence, inputs: Sequence) -> FunctionField:
    """One field for the system's fields and the transformation's expressions (every angle also as a variable)."""
    coords = system.coords
    allx = [e for g in system.fields for e in g] + list(exprs)
    angles = angle_symbols(allx, coords)
    return FunctionField(coords, angles, tuple(inputs), outside=angles)


def verify_transform(system: DriftlessSystem, coordinates: Sequence, feedback: Sequence,
                     inputs: Sequence[sp.Symbol], source: str = "given", h1=None, h2=None,
                     F: FunctionField | None = None, parts: dict | None = None) -> Transform:
    """Check exactly that ``x = φ(z)``, ``(v, w) = β(z, u)`` turn the system into the (2,n) chained form.

    As claim E1 does for (8): ``dφ/dt`` along ``z' = g1 u1 + g2 u2`` minus ``X1(φ) v + X2(φ) w``
    (``X1 = (1, 0, x2, ..., x_(n-1))``, ``X2 = e2``), every component an exact element of the field of
    functions (:mod:`liealg.function_field`); ``(v, w)`` linear in ``u``; the Jacobian and the
    feedback matrix generically invertible; where either is singular, factored.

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
    phi_e = [sp.sympify(e) for e in coordinates]
    if len(phi_e) != n:
        raise ValueError(f"the transformation has {len(phi_e)} coordinates but the system has {n}")
    v_e, w_e = (sp.sympify(e) for e in feedback)
    u1, u2 = inputs
    if parts is None:
        F = F or _transform_field(system, phi_e + [v_e, w_e], (u1, u2))
        phi = [F.elem(e) for e in phi_e]
        v, w = F.elem(v_e), F.elem(w_e)
    else:
        phi, v, w = parts["phi"], parts["v"], parts["w"]
    K = F.K
    g = [F.vector(gi) for gi in system.fields]
    U1, U2 = F.elem(u1), F.elem(u2)
    zdot = tuple(U1 * a + U2 * b for a, b in zip(*g))
    rhs = [v, w] + [phi[k - 1] * v for k in range(2, n)]
    residual = [F.lie(p, zdot) - r for p, r in zip(phi, rhs)]
    dv = (F.d(v, u1), F.d(v, u2))
    dw = (F.d(w, u1), F.d(w, u2))
    linear = (v - dv[0] * U1 - dv[1] * U2 == K.zero) and (w - dw[0] * U1 - dw[1] * U2 == K.zero) and \
        not any(F.d(e, u) for e in dv + dw for u in (u1, u2))
    J = [[F.d(p, c) for c in coords] for p in phi]
    detJ = _det(J, K)
    G = [dv[0], dv[1], dw[0], dw[1]]
    detG = dv[0] * dw[1] - dv[1] * dw[0]
    exact_parts = {"phi": phi, "v": v, "w": w, "G": G, "detJ": detJ, "detG": detG}
    show = F.to_trig
    residual_e = tuple(sp.Integer(0) if not r else show(r) for r in residual)
    detJ_e = sp.Integer(0) if not detJ else show(detJ)
    detG_e = sp.Integer(0) if not detG else show(detG)
    factors = []
    if detJ and detG:
        found: dict = {}
        for e in list(phi) + [x for x in G if x]:
            for q in F.factors(e)[2]:
                found.setdefault(sp.sstr(q), q)
        for e in (detJ, detG):
            for q in F.factors(e)[1]:
                found.setdefault(sp.sstr(q), q)
        factors = [found[k] for k in sorted(found)]
    shown_phi = tuple(phi_e) if source == "given" else tuple(show(p) for p in phi)
    shown_fb = (v_e, w_e) if source == "given" else (show(v), show(w))
    return Transform(shown_phi, shown_fb, (u1, u2), residual_e, linear, detJ_e, detG_e,
                     tuple(_zero_set(f, coords) for f in factors), tuple(factors), source, h1, h2, F, exact_parts)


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


# --- construction ------------------------------------------------------------------------------------


_MAX_FAMILY = 80
"""Largest family of candidate functions (monomials of low degree in few coordinates)."""


@dataclass(frozen=True)
class Candidate:
    """One ``(h1, h2)`` pair tried by :func:`construct_transform`, and what came of it."""

    h1: str
    h2: str | None
    outcome: str
    """``"regular at the point"``, ``"exact, singular at the point: <why>"``, ``"no h2 in the families"``, ..."""


def _families(system: DriftlessSystem, angles: Sequence) -> list:
    """Candidate functions for first integrals, by increasing size: coordinates, sines and cosines of
    the angles; then monomials of degree <= 2, 3, 4 in the other coordinates (while at most 80)."""
    coords = system.coords
    trig = [f for a in angles for f in (sp.cos(a), sp.sin(a))]
    out = [list(coords) + trig]
    plain = [c for c in coords if c not in angles]
    for degree in (2, 3, 4):
        fam = [sp.Mul(*combo) for d in range(1, degree + 1)
               for combo in itertools.combinations_with_replacement(plain, d)] + list(angles) + trig
        if len(fam) > _MAX_FAMILY or len(fam) == len(out[-1]):
            break
        out.append(fam)
    return out


def _nullspace_qq(rows: list, ncols: int) -> list:
    """A basis of ``{c in QQ^ncols : rows · c = 0}`` (reduced echelon form), from FLINT's ``fmpq_mat``."""
    if not rows:
        return [[flint.fmpq(int(i == j)) for j in range(ncols)] for i in range(ncols)]
    M = flint.fmpq_mat(len(rows), ncols, [x for r in rows for x in r])
    R, rank = M.rref()
    pivots = []
    for i in range(rank):
        pivots.append(next(j for j in range(ncols) if R[i, j] != 0))
    free = [j for j in range(ncols) if j not in pivots]
    basis = []
    for f in free:
        c = [flint.fmpq(0)] * ncols
        c[f] = flint.fmpq(1)
        for i, p in enumerate(pivots):
            c[p] = -R[i, f]
        basis.append(c)
    return basis


class FieldValues:
    """Values of a list of vector fields (tuples over ``K``) at exact random points, computed once and kept,
    so that the searches in families of growing size reuse them."""

    def __init__(self, F: FunctionField, fields: Sequence[tuple]):
        self.F, self.fields = F, list(fields)
        self.points: list = []
        self.values: list = []

    def ensure(self, count: int) -> None:
        while len(self.points) < count:
            pt = self.F.random_point()
            vals = [[y.evaluate(pt) if y else flint.fmpq(0) for y in Y] for Y in self.fields]
            if any(v is None for r in vals for v in r):
                continue
            self.points.append(pt)
            self.values.append(vals)


def first_integrals(F: FunctionField, distribution, family: Sequence, rng: random.Random | None = None) -> list:
    """Rational combinations ``h = Σ c_m ψ_m`` of the family with ``L_Y h = 0`` for every ``Y`` (exactly).

    Candidates come from the values of ``L_Y ψ_m = Σ_j Y_j ∂_j ψ_m`` at exact random points (a
    nullspace over ``QQ``); each is then checked as an identity in the field (a candidate that fails,
    from unlucky points, is dropped after more points).  ``distribution`` is a list of fields or a
    :class:`FieldValues` of them (reused across calls).  Returns ``(sympy expression, element)`` pairs
    spanning the solutions found, each with a leading plus sign on its first coordinate.
    """
    values = distribution if isinstance(distribution, FieldValues) else FieldValues(F, distribution)
    psi = [F.elem(p) for p in family]
    dpsi = [[F.d(p, c) for c in F.coords] for p in psi]
    m, n = len(family), len(F.coords)
    good: list = []
    want = m + 4
    for _ in range(3):
        values.ensure(want)
        rows = []
        for pt, Yv in zip(values.points[:want], values.values[:want]):
            dv = [[d.evaluate(pt) if d else flint.fmpq(0) for d in row] for row in dpsi]
            if any(v is None for r in dv for v in r):
                continue
            for Y in Yv:
                rows.append([sum((Y[j] * dv[k][j] for j in range(n) if Y[j] != 0 and dv[k][j] != 0), flint.fmpq(0))
                             for k in range(m)])
        basis = _nullspace_qq(rows, m)
        good = []
        for c in basis:
            h = sum((ck * x for ck, x in zip(c, psi) if ck), F.K.zero)
            if all(not F.lie(h, Y) for Y in values.fields):
                good.append((c, h))
        if len(good) == len(basis):
            break
        want += 4
    out = []
    for c, val in good:
        expr = sp.Add(*(sp.Rational(int(ck.p), int(ck.q)) * p for ck, p in zip(c, family) if ck))
        if _leading_negative(expr, F.coords):
            expr, val = -expr, -val
        out.append((expr, val))
    return out


def _leading_negative(expr: sp.Expr, coords) -> bool:
    """Whether the coefficient of the first coordinate appearing linearly in ``expr`` is negative (else: sympy's sign)."""
    terms = sp.Add.make_args(expr)
    for c in coords:
        for t in terms:
            k, rest = t.as_coeff_Mul()
            if rest == c:
                return k < 0
    return expr.could_extract_minus_sign()


def _characteristic(F: FunctionField, basis: list) -> list:
    """The Cauchy characteristic ``{Y ∈ D : [Y, D] ⊂ D}`` of ``D = span(basis)``, generically.

    For ``Y = Σ c_j B_j`` the condition is ``Σ_j c_j [B_j, B_k] ∈ D`` for every ``k`` (the terms
    ``(B_k c_j) B_j`` lie in ``D``): linear in ``c`` over ``K``, solved with annihilators of ``D``.
    """
    r, n = len(basis), len(basis[0])
    if r >= n:
        return list(basis)
    # annihilators of D: solutions w of w · B_j = 0, found as the kernel over K by elimination
    ann = _kernel(F, [list(b) for b in basis], n)
    brackets = [[F.bracket(basis[j], basis[k]) for j in range(r)] for k in range(r)]
    rows = []
    for k in range(r):
        for w in ann:
            rows.append([sum((wi * bi for wi, bi in zip(w, brackets[k][j]) if wi and bi), F.K.zero) for j in range(r)])
    if not any(any(row) for row in rows):
        return list(basis)
    null = _kernel(F, rows, r)
    out = []
    for c in null:
        out.append(tuple(sum((cj * b[i] for cj, b in zip(c, basis) if cj and b[i]), F.K.zero) for i in range(n)))
    return out


def _kernel(F: FunctionField, rows: list, ncols: int) -> list:
    """A basis over ``K`` of ``{c : rows · c = 0}`` (Gaussian elimination over ``K``)."""
    K = F.K
    M = [list(r) for r in rows if any(r)]
    pivots = []
    r = 0
    for col in range(ncols):
        piv = next((i for i in range(r, len(M)) if M[i][col]), None)
        if piv is None:
            continue
        M[r], M[piv] = M[piv], M[r]
        inv = M[r][col].inverse()
        M[r] = [x * inv if x else x for x in M[r]]
        for i in range(len(M)):
            if i != r and M[i][col]:
                f = M[i][col]
                M[i] = [a - f * b if b else a for a, b in zip(M[i], M[r])]
        pivots.append(col)
        r += 1
        if r == len(M):
            break
    free = [j for j in range(ncols) if j not in pivots]
    basis = []
    for fcol in free:
        c = [K.zero] * ncols
        c[fcol] = K.one
        for i, p in enumerate(pivots):
            c[p] = -M[i][fcol]
        basis.append(tuple(c))
    return basis


def _ordered(cands: list, key) -> list:
    """Candidates (with sums and differences of two) in order: ``key`` first, then fewest terms."""
    more = list(cands)
    for (a, va), (b, vb) in itertools.combinations(cands, 2):
        more.append((a + b, va + vb))
        more.append((a - b, va - vb))
    seen, out = set(), []
    for e, val in more:
        if not val or e in seen:
            continue
        seen.add(e)
        out.append((e, val))
    return sorted(out, key=lambda ev: (key(ev), len(sp.Add.make_args(ev[0])), sp.count_ops(ev[0])))


def construct_transform(system: DriftlessSystem, point: Mapping | None = None, seed: int = 0,
                        deadline: float | None = None, max_candidates: int = 40, tried: list | None = None):
    """Murray and Sastry's construction, with ``h1`` and ``h2`` found as first integrals in finite families.

    ``h1`` must annihilate the Cauchy characteristic of ``Δ^(n-3)`` (``n >= 4``); ``h2`` the
    distribution ``span{f2, ..., ad_f1^(n-3) f2}`` of the normalised fields ``f1 = g1 / L_g1 h1``,
    ``f2 = g2 - (L_g2 h1) f1``, with ``L_(ad_f1^(n-2) f2) h2 ≠ 0``.  Both are solved for *linearly*
    among the combinations of a family of simple functions (:func:`first_integrals`); then
    ``x = (h1, L_f1^(n-2) h2, ..., L_f1 h2, h2)``, ``v = L_g h1 · u``, ``w = L_g x2 · u`` and the
    result is verified exactly (:func:`verify_transform`).

    With ``point`` (all coordinates), the first candidate whose transformation is regular at the point
    is returned; without one, the first exact one, preferring candidates regular at the origin.

    Parameters
    ----------
    deadline : float, optional
        ``time.perf_counter()`` value after which no new candidate is tried (the report says so).
    max_candidates : int
        Largest number of ``h1`` candidates tried.
    tried : list, optional
        Receives the :class:`Candidate` s tried, in order.

    Returns
    -------
    tuple
        ``(transform, note, normalised)``: the transformation or ``None``; how it was found or why none
        was; ``(f1, f2, h1)`` (tuples over the field) or ``None``.
    """
    coords = system.coords
    n = system.dimension
    u1, u2 = input_symbols(coords)
    ref = {c: sp.sympify((point or {}).get(c, 0)) for c in coords}
    tried = [] if tried is None else tried
    if n == 2:
        g1, g2 = system.fields
        v = g1[0] * u1 + g2[0] * u2
        w = g1[1] * u1 + g2[1] * u2
        t = verify_transform(system, coords, (v, w), (u1, u2), "constructed")
        if t.exact:
            return t, "n = 2: x = z and (v, w) = [g1 g2] u", None
        return None, "n = 2: the fields do not span the plane", None
    angles = angle_symbols([e for g in system.fields for e in g], coords)
    F = FunctionField(coords, angles, (u1, u2), seed=seed, outside=angles)
    rng = random.Random(seed)
    G1, G2 = (F.vector(g) for g in system.fields)
    families = _families(system, angles)

    def at_ref(val):
        return F.value_at(val, ref)

    # h1: first integrals of the Cauchy characteristic of Δ^(n-3) (n >= 4), or any function (n = 3)
    if n >= 4:
        from .flags import derived_flag

        derived = derived_flag(system, seed, F)
        if derived.dims != tuple(range(2, n + 1)):
            return None, f"the derived flag has growth {derived.dims}, not {tuple(range(2, n + 1))}: no chained form", None
        char = _characteristic(F, list(derived.vectors[: n - 1]))
    else:
        char = []
    fallback = None
    count = 0
    char_values = FieldValues(F, char)
    for family in families:
        h1s = first_integrals(F, char_values, family, rng) if char else [(p, F.elem(p)) for p in family]

        def regular_normalisation(ev):
            # regular at the point first; then the simplest normalisation L_g h1 (it divides g1 in f1,
            # so every later bracket carries it: for the trailers, the last trailer's position gives a
            # product of cosines, where a sum with other first integrals gives a longer sum)
            a, b = F.lie(ev[1], G1), F.lie(ev[1], G2)
            va, vb = at_ref(a), at_ref(b)
            rank = 0 if (va not in (None, 0)) else (1 if (vb not in (None, 0)) else 2)
            main = a if a else b
            return (rank, main.size() if main else 10**9)

        for h1, H1 in _ordered(h1s, regular_normalisation):
            if count >= max_candidates or (deadline is not None and time.perf_counter() > deadline):
                note = ("stopped at the budget" if deadline is not None and time.perf_counter() > deadline
                        else f"stopped after {max_candidates} candidates for h1")
                return fallback if fallback else (None, note, None)
            count += 1
            got = _with_h1(system, F, G1, G2, h1, H1, families, rng, point, (u1, u2), tried)
            if got is None:
                continue
            t, note, normalised, regular = got
            if regular:
                return t, note, normalised
            fallback = fallback or (t, note, normalised)
            if point is None and count >= 8:  # none regular at the origin among the first candidates
                return fallback
    if fallback:
        return fallback
    if not tried:
        sizes = ", ".join(str(len(f)) for f in families)
        return None, ("no h1 among the candidate functions: no combination of the families tried (coordinates, "
                      "sines and cosines of the angles, monomials of low degree; " + sizes + " functions) is a first "
                      "integral of the Cauchy characteristic of the derived flag's member Δ^(n-3); first integrals of "
                      "a generic distribution seldom have a closed form (the verdict above does not depend on it)"), None
    why = "; ".join(f"h1 = {c.h1}: {c.outcome}" for c in tried[:4]) + (", ..." if len(tried) > 4 else "")
    return None, f"no h1, h2 found among the candidate functions ({why})", None


def _with_h1(system, F, G1, G2, h1, H1, families, rng, point, inputs, tried):
    """The construction for one ``h1``: ``None`` if it gives no exact transformation, else
    ``(transform, note, normalised, regular_at_point)``."""
    n = system.dimension
    coords = system.coords
    u1, u2 = inputs
    K = F.K
    a, b = F.lie(H1, G1), F.lie(H1, G2)
    if a:
        inv = a.inverse()
        f1 = tuple(x * inv for x in G1)
        f2 = tuple(y - b * x for x, y in zip(f1, G2))
    elif b:
        inv = b.inverse()
        f1 = tuple(x * inv for x in G2)
        f2 = tuple(G1)
    else:
        tried.append(Candidate(str(h1), None, "dh1 vanishes on the distribution"))
        return None
    # ad_f1^k f2, each new one independent at a point (a proof), and span{f2, ..., ad^k f2} involutive at
    # that point for k <= n - 3 (necessary for h2: a bracket outside the span at a point is outside it)
    ad = [tuple(f2)]
    E = F.echelon()
    E.add(ad[0])
    for k in range(1, n - 1):
        ad.append(F.bracket(f1, ad[-1]))
        if not E.independent_at_point(ad[-1]):
            tried.append(Candidate(str(h1), None, f"ad_f1^{k} f2 is not independent of the lower ones at a point"))
            return None
        E.add(ad[-1])
        if k <= n - 3:
            for i in range(k):
                if E.independent_at_point(F.bracket(ad[i], ad[k])) if len(E) < n else False:
                    tried.append(Candidate(str(h1), None, f"span{{f2, ..., ad^{k} f2}} is not involutive "
                                                          f"([ad^{i} f2, ad^{k} f2] leaves it at a point)"))
                    return None
    if not E.independent_at_point(f1):
        tried.append(Candidate(str(h1), None, f"f1 lies in span{{f2, ..., ad^{n - 2} f2}} at a point"))
        return None
    dist = ad[: n - 2]
    ref = {c: sp.sympify((point or {}).get(c, 0)) for c in coords}
    best = None
    dh1 = tuple(F.d(H1, c) for c in coords)
    dist_values = FieldValues(F, dist)
    for family in families:
        h2s = first_integrals(F, dist_values, family, rng)

        def key(ev):
            val = F.value_at(F.lie(ev[1], ad[n - 2]), ref)
            return 0 if val not in (None, 0) else 1

        for h2, H2 in _ordered(h2s, key)[:12]:
            if not F.lie(H2, ad[n - 2]):
                continue
            dh2 = tuple(F.d(H2, c) for c in coords)
            if F.rank_rows([dh1, dh2]) < 2:
                continue
            chain = [H2]
            for _ in range(n - 2):
                chain.append(F.lie(chain[-1], f1))
            phi = [H1] + list(reversed(chain))
            v = F.lie(H1, G1) * F.elem(u1) + F.lie(H1, G2) * F.elem(u2)
            w = F.lie(phi[1], G1) * F.elem(u1) + F.lie(phi[1], G2) * F.elem(u2)
            parts = {"phi": phi, "v": v, "w": w}
            t = verify_transform(system, [None] * n, (None, None), (u1, u2), "constructed", h1, h2, F, parts)
            if not t.exact:
                tried.append(Candidate(str(h1), str(h2), "not exact (a bug: the construction should be)"))
                continue
            note = f"Murray-Sastry construction with h1 = {h1}, h2 = {h2}"
            if point is None:
                regular, why = regular_at(t, ref)
                if regular:
                    tried.append(Candidate(str(h1), str(h2), "exact, regular at the origin"))
                    return t, note, (f1, f2, H1), True
                tried.append(Candidate(str(h1), str(h2), f"exact, singular at the origin: {why}"))
                best = best or (t, note + f" (singular at the origin: {why})", (f1, f2, H1), False)
                continue
            regular, why = regular_at(t, ref)
            if regular:
                tried.append(Candidate(str(h1), str(h2), "exact, regular at the point"))
                return t, note, (f1, f2, H1), True
            tried.append(Candidate(str(h1), str(h2), f"exact, singular at the point: {why}"))
            best = best or (t, note + f" (singular at the point: {why})", (f1, f2, H1), False)
        if best is not None:
            return best
    if best is None:
        tried.append(Candidate(str(h1), None, "no h2 among the families of candidate functions"))
    return best
