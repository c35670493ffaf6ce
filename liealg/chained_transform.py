"""A change of coordinates and inputs to the (2,n) chained form: verified exactly, or constructed.

:func:`verify_transform` checks a given ``x = φ(z)``, ``(v, w) = β(z) u`` as claim E1 does for (8);
:func:`construct_transform` builds one by Murray and Sastry's method (``h1`` among simple
functions, ``h2`` solved for linearly; see :mod:`liealg.chained_form` for the theorem and the
search) and verifies it the same way.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Mapping, Sequence

import sympy as sp
from sympy.polys.matrices import DomainMatrix

from .feedback import singular_factors, transformation_residual
from .fields import DriftlessSystem, jacobian, lie_derivative
from .flags import _kbracket, _klie, _kvec, derived_flag, murray_sastry
from .function_field import ExactFunctions, _simple, _tidy_vector
from .models import chained
from .rational_chart import angle_coordinates

__all__ = ["Transform", "verify_transform", "construct_transform"]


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
    ex = ExactFunctions(coords + (u1, u2), angles)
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


def _annihilated(ex: ExactFunctions, fields, family, coords) -> list:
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


def _characteristic(ex: ExactFunctions, basis):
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


def _h1_candidates(system: DriftlessSystem, ex: ExactFunctions, limit: int = 30) -> list:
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
    ex = ExactFunctions(coords, angle_coordinates(system), seed)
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
