"""A change of coordinates and inputs to the (2,n) chained form: verified exactly, or constructed.

:func:`verify_transform` checks a given ``x = φ(z)``, ``(v, w) = β(z) u`` as claim E1 does for (8);
:func:`construct_transform` builds one by Murray and Sastry's method (``h1`` and ``h2`` first
integrals found by linear algebra in finite families of functions; see :mod:`liealg.chained_form.equivalence`
for the theorem) and verifies it the same way.  All the work is exact, in the field of functions of
:mod:`liealg.lie.function_field`; expressions are made readable only for the result.
"""

from __future__ import annotations

import itertools
import random
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from dataclasses import field as _field

import flint
import sympy as sp

from ..lie.fields import DriftlessSystem
from ..lie.function_field import FunctionField, angle_symbols

__all__ = [
    "Transform",
    "verify_transform",
    "construct_transform",
    "input_symbols",
    "Candidate",
    "DISPLAY_TERMS",
    "regular_at",
    "zero_set_text",
]

#: Largest part of a transformation (terms of numerator and denominator in the half-angle chart) made
#: readable; a larger one (the x2 of three trailers has about 10,000 terms) stays exact but unexpanded.
DISPLAY_TERMS = 3000


@dataclass(frozen=True)
class Transform:
    """A change of coordinates ``x = φ(z)`` and feedback ``(v, w) = β(z) u``, checked exactly."""

    coordinates: tuple
    """``φ(z)``, the new coordinates ``x1, ..., xn`` as readable sympy expressions of ``z``; an entry too
    large to read (more than :data:`DISPLAY_TERMS` terms) is ``None``: it is exact in :meth:`chart_forms`
    and :meth:`evaluate` (for a constructed one, ``x_k = L_f1 x_(k+1)``)."""
    feedback: tuple
    """``(v, w)`` as sympy expressions of ``z`` and the original inputs (``None`` when too large, as above)."""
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

    def chart_forms(self) -> dict:
        """Every part exactly, as text in the half-angle chart: ``{"variables": {name: meaning}, "x1": [numerator,
        denominator], ..., "v": [...], "w": [...]}`` (FLINT's printing; ``t_a`` stands for ``tan(a/2)``)."""
        F, parts = self.function_field, self.exact_parts
        if F is None or not parts:
            return {}
        names = F.K.ctx.names()
        meaning = {}
        for name, sym in zip(names, F.chart_symbols):
            a = next((a for a, t in F.tsyms.items() if t == sym), None)
            meaning[name] = f"tan({a}/2)" if a is not None else str(sym)
        out = {"variables": meaning}
        for k, e in enumerate(parts["phi"], 1):
            out[f"x{k}"] = [str(e.num), str(e.den)]
        out["v"] = [str(parts["v"].num), str(parts["v"].den)]
        out["w"] = [str(parts["w"].num), str(parts["w"].den)]
        return out

    def evaluate(self, z, u=(0.0, 0.0)) -> tuple:
        """``(x, (v, w), G)`` at a point ``z`` (floats, in the coordinates' order) and inputs ``u``, in floating
        point from the exact parts (every entry, however large; ``G = d(v, w)/du``)."""
        import math

        import numpy as np

        F, parts = self.function_field, self.exact_parts
        vals = []
        for sym in F.chart_symbols:
            a = next((a for a, t in F.tsyms.items() if t == sym), None)
            if a is not None:
                vals.append(math.tan(float(z[F.coords.index(a)]) / 2))
            elif sym in F.coords:
                vals.append(float(z[F.coords.index(sym)]))
            else:
                vals.append(float(u[list(self.inputs).index(sym)]) if sym in self.inputs else 0.0)
        y = np.array(vals)
        ev = _FloatEvaluator.of(self)
        x = np.array([ev(e, y) for e in parts["phi"]])
        vw = np.array([ev(parts["v"], y), ev(parts["w"], y)])
        G = np.array([ev(e, y) for e in parts["G"]]).reshape(2, 2)
        return x, vw, G

    @property
    def exact(self) -> bool:
        """The transformation maps the system onto the chained form identically, with a
        generically invertible Jacobian and feedback."""
        return (
            all(r == 0 for r in self.residual)
            and self.linear_in_inputs
            and self.det_jacobian != 0
            and self.det_feedback != 0
        )

    def singular_at(self, point: Mapping) -> bool | None:
        """Whether ``point`` lies where the transformation is singular (exact), ``None`` if undecided."""
        if not self.exact_parts or self.function_field is None:
            return None
        return not regular_at(self, point)[0]


class _FloatEvaluator:
    """Floating-point evaluation of the exact parts of a :class:`Transform` (vectorised over terms, cached)."""

    _cache: dict = {}

    @classmethod
    def of(cls, t):
        key = id(t.exact_parts)
        hit = cls._cache.get(key)
        if hit is None or hit[0] is not t.exact_parts:
            if len(cls._cache) > 16:
                cls._cache.clear()
            hit = (t.exact_parts, cls())
            cls._cache[key] = hit
        return hit[1]

    def __init__(self):
        self._polys: dict = {}

    def _poly(self, p):
        import numpy as np

        key = str(p) if len(p) < 64 else (len(p), str(p.leading_coefficient()), id(p))
        if key not in self._polys:
            d = p.to_dict()
            E = np.array([list(m) for m in d], dtype=float) if d else np.zeros((0, 1))
            c = np.array([float(v) for v in d.values()])
            self._polys[key] = (E, c, p)
        return self._polys[key]

    def __call__(self, e, y):
        import numpy as np

        def value(p):
            E, c, _ = self._poly(p)
            if not len(c):
                return 0.0
            return float(np.prod(y[: E.shape[1]] ** E, axis=1) @ c)

        return value(e.num) / value(e.den)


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
    """Determinant over ``K`` by Gaussian elimination, the smallest nonzero entry as pivot at each step (so
    that the large rows of a transformation, such as its ``x2``, are reduced last and least)."""
    M = [list(r) for r in M]
    n = len(M)
    rows, cols = list(range(n)), list(range(n))
    det = K.one
    for _ in range(n):
        best = None
        for i in rows:
            for j in cols:
                e = M[i][j]
                if e and (best is None or e.size() < best[0]):
                    best = (e.size(), i, j)
        if best is None:
            return K.zero
        _, i, j = best
        # sign of the permutation: the pivot's position among the remaining rows and columns
        if (rows.index(i) + cols.index(j)) % 2:
            det = -det
        det = det * M[i][j]
        inv = M[i][j].inverse()
        rows.remove(i)
        cols.remove(j)
        for r in rows:
            if M[r][j]:
                f = M[r][j] * inv
                for c in cols:
                    if M[i][c]:
                        M[r][c] = M[r][c] - f * M[i][c]
    return det


def _transform_field(system: DriftlessSystem, exprs: Sequence, inputs: Sequence) -> FunctionField:
    """One field for the system's fields and the transformation's expressions (every angle also as a variable)."""
    coords = system.coords
    allx = [e for g in system.fields for e in g] + list(exprs)
    angles = angle_symbols(allx, coords)
    return FunctionField(coords, angles, tuple(inputs), outside=angles)


def verify_transform(
    system: DriftlessSystem,
    coordinates: Sequence,
    feedback: Sequence,
    inputs: Sequence[sp.Symbol],
    source: str = "given",
    h1=None,
    h2=None,
    F: FunctionField | None = None,
    parts: dict | None = None,
) -> Transform:
    """Check exactly that ``x = φ(z)``, ``(v, w) = β(z, u)`` turn the system into the (2,n) chained form.

    As claim E1 does for (8): ``dφ/dt`` along ``z' = g1 u1 + g2 u2`` minus ``X1(φ) v + X2(φ) w``
    (``X1 = (1, 0, x2, ..., x_(n-1))``, ``X2 = e2``), every component an exact element of the field of
    functions (:mod:`liealg.lie.function_field`); ``(v, w)`` linear in ``u``; the Jacobian and the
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
    checked = _check(system, F, phi, v, w, (u1, u2))
    residual, linear, G, detJ, detG = (checked[k] for k in ("residual", "linear", "G", "detJ", "detG"))
    exact_parts = {"phi": phi, "v": v, "w": w, "G": G, "detJ": detJ, "detG": detG}
    show = F.to_trig
    residual_e = tuple(sp.Integer(0) if not r else show(r) for r in residual)
    detJ_e = sp.Integer(0) if not detJ else show(detJ)
    detG_e = sp.Integer(0) if not detG else show(detG)
    factors = []
    if detJ and detG:
        found: dict = {}
        for e in list(phi) + [x for x in G if x]:
            for q in F.denominator_factors(e):
                found.setdefault(sp.sstr(q), q)
        for e in (detJ, detG):
            for q in F.denominator_factors(e.inverse()):
                found.setdefault(sp.sstr(q), q)
        factors = [found[k] for k in sorted(found)]

    def readable(p):
        return show(p) if p.size() <= DISPLAY_TERMS else None

    shown_phi = tuple(phi_e) if source == "given" else tuple(readable(p) for p in phi)
    shown_fb = (v_e, w_e) if source == "given" else (readable(v), readable(w))
    return Transform(
        shown_phi,
        shown_fb,
        (u1, u2),
        residual_e,
        linear,
        detJ_e,
        detG_e,
        tuple(zero_set_text(f, coords) for f in factors),
        tuple(factors),
        source,
        h1,
        h2,
        F,
        exact_parts,
    )


def _check(system, F: FunctionField, phi, v, w, inputs, stop_early: bool = False) -> dict:
    """The exact checks of a transformation in ``F``: the residual ``dφ/dt - X1(φ) v - X2(φ) w`` along the system,
    linearity of ``(v, w)`` in ``u``, the feedback matrix ``G`` and the two determinants.  With ``stop_early``,
    ``None`` as soon as one fails (the construction drops such a candidate without computing the rest)."""
    n = system.dimension
    coords = system.coords
    u1, u2 = inputs
    K = F.K
    g = [F.vector(gi) for gi in system.fields]
    U1, U2 = F.elem(u1), F.elem(u2)
    zdot = tuple(U1 * a + U2 * b for a, b in zip(*g))
    rhs = [v, w] + [phi[k - 1] * v for k in range(2, n)]
    residual = []
    for p, r in zip(phi, rhs):
        residual.append(F.lie(p, zdot) - r)
        if stop_early and residual[-1]:
            return None
    dv = (F.d(v, u1), F.d(v, u2))
    dw = (F.d(w, u1), F.d(w, u2))
    linear = (
        (v - dv[0] * U1 - dv[1] * U2 == K.zero)
        and (w - dw[0] * U1 - dw[1] * U2 == K.zero)
        and not any(F.d(e, u) for e in dv + dw for u in (u1, u2))
    )
    if stop_early and not linear:
        return None
    G = [dv[0], dv[1], dw[0], dw[1]]
    detG = dv[0] * dw[1] - dv[1] * dw[0]
    if stop_early and not detG:
        return None
    J = [[F.d(p, c) for c in coords] for p in phi]
    detJ = _det(J, K)
    if stop_early and not detJ:
        return None
    return {"residual": residual, "linear": linear, "G": G, "detJ": detJ, "detG": detG}


def zero_set_text(f: sp.Expr, coords) -> str:
    """``"f = 0"``, with the solutions in ``(-pi, pi]`` when ``f`` is trigonometric in one coordinate.

    Examples
    --------
    >>> import sympy as sp
    >>> th = sp.Symbol("theta")
    >>> zero_set_text(sp.cos(th), (th,))
    'cos(theta) = 0 (theta = -pi/2, pi/2 in (-pi, pi])'
    """
    text = f"{sp.sstr(f)} = 0"
    syms = sorted(f.free_symbols & set(coords), key=str)
    if len(syms) == 1 and f.has(sp.sin, sp.cos, sp.tan):
        try:
            sols = sp.solveset(f, syms[0], sp.Interval.Lopen(-sp.pi, sp.pi))
            if isinstance(sols, sp.FiniteSet) and sols:
                text += (
                    f" ({syms[0]} = {', '.join(sp.sstr(s) for s in sorted(sols, key=lambda s: float(s)))} in (-pi, pi])"
                )
        except Exception:  # solveset may give up on a factor; the factor itself is the answer
            pass
    return text


# --- construction ------------------------------------------------------------------------------------


_MAX_FAMILY = 300
"""Largest family of candidate functions (monomials of low degree in few coordinates; degree 6 in 4 of them is
210, which a polynomial change of coordinates of degree 3 in the chained ones needs for its h2)."""


@dataclass(frozen=True)
class Candidate:
    """One ``(h1, h2)`` pair tried by :func:`construct_transform`, and what came of it."""

    h1: str
    h2: str | None
    outcome: str
    """``"regular at the point"``, ``"exact, singular at the point: <why>"``, ``"no h2 in the families"``, ..."""


def _families(system: DriftlessSystem, angles: Sequence) -> list:
    """Candidate functions for first integrals, by increasing size: coordinates, sines and cosines of
    the angles; then monomials of degree <= 2, 3, ..., 6 in the other coordinates (while at most 300)."""
    coords = system.coords
    trig = [f for a in angles for f in (sp.cos(a), sp.sin(a))]
    out = [list(coords) + trig]
    plain = [c for c in coords if c not in angles]
    for degree in (2, 3, 4, 5, 6):
        fam = (
            [
                sp.Mul(*combo)
                for d in range(1, degree + 1)
                for combo in itertools.combinations_with_replacement(plain, d)
            ]
            + list(angles)
            + trig
        )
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


def first_integrals(
    F: FunctionField, distribution, family: Sequence, rng: random.Random | None = None, check: bool = True
) -> list:
    """Rational combinations ``h = Σ c_m ψ_m`` of the family with ``L_Y h = 0`` for every ``Y`` of a distribution.

    Candidates come from the values of ``L_Y ψ_m = Σ_j Y_j ∂_j ψ_m`` at exact random points (a
    nullspace over ``QQ``).  ``distribution`` is a list of fields, a :class:`FieldValues` of them (reused
    across calls), or a :class:`PointwiseDistribution` (a basis of its values at each point).  With
    ``check``, each candidate is then checked as an identity in the field (a candidate that fails, from
    unlucky points, is dropped after more points); without, the caller checks what it builds from them
    (:func:`construct_transform` verifies the whole transformation exactly).  Returns ``(sympy expression,
    element)`` pairs spanning the solutions found, each with a plus sign on its first coordinate.
    """
    if isinstance(distribution, PointwiseDistribution):
        values = distribution
    else:
        values = distribution if isinstance(distribution, FieldValues) else FieldValues(F, distribution)
        values = PointwiseDistribution(values, None)
    psi = [F.elem(p) for p in family]
    dpsi = [[F.d(p, c) for c in F.coords] for p in psi]
    m, n = len(family), len(F.coords)
    good: list = []
    per_point = max(1, values.rank_hint())

    def rows_at(count, skip=0):
        out = []
        for pt, Yv in itertools.islice(values.at(count), skip, None):
            dv = [[d.evaluate(pt) if d else flint.fmpq(0) for d in row] for row in dpsi]
            if any(v is None for r in dv for v in r):
                continue
            for Y in Yv:
                out.append(
                    [
                        sum((Y[j] * dv[k][j] for j in range(n) if Y[j] != 0 and dv[k][j] != 0), flint.fmpq(0))
                        for k in range(m)
                    ]
                )
        return out

    want = (m + 4 + per_point - 1) // per_point + 1
    for _ in range(4):
        rows = rows_at(want)
        while len(rows) < m + 4 and want < 4 * (m + 4):
            want += 2
            rows = rows_at(want)
        basis = _nullspace_qq(rows, m)
        # three fresh points more: a candidate that is a first integral only at the points used fails there
        extra = rows_at(want + 3, skip=want)
        basis = [c for c in basis if all(sum((ck * x for ck, x in zip(c, r) if ck), flint.fmpq(0)) == 0 for r in extra)]
        good = []
        for c in basis:
            h = sum((ck * x for ck, x in zip(c, psi) if ck), F.K.zero)
            if not check or all(not F.lie(h, Y) for Y in values.fields()):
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


class PointwiseDistribution:
    """A distribution known by a basis of its values at exact random points.

    Built on the :class:`FieldValues` of fields ``B`` spanning a larger distribution and an optional
    function ``h``: the distribution is ``span(B) ∩ ker dh`` (at each point, ``B_i - (dh(B_i)/dh(B_j)) B_j``
    for a ``j`` with ``dh(B_j) ≠ 0``), or ``span(B)`` itself without ``h``.
    """

    def __init__(self, values: FieldValues, h=None):
        self.values, self.h = values, h
        F = values.F
        self._dh = None if h is None else [F.d(h, c) for c in F.coords]

    def rank_hint(self) -> int:
        return len(self.values.fields) - (0 if self.h is None else 1)

    def fields(self) -> list:
        if self.h is not None:
            raise ValueError("a distribution cut by ker dh is known at points only")
        return self.values.fields

    def at(self, count: int):
        """``(point, basis of the values there)`` for ``count`` points (drawn as needed)."""
        self.values.ensure(count)
        for pt, Bv in zip(self.values.points[:count], self.values.values[:count]):
            if self._dh is None:
                yield pt, Bv
                continue
            dh = [d.evaluate(pt) if d else flint.fmpq(0) for d in self._dh]
            if any(x is None for x in dh):
                continue
            s = [sum((a * b for a, b in zip(dh, B)), flint.fmpq(0)) for B in Bv]
            j = next((i for i, x in enumerate(s) if x != 0), None)
            if j is None:
                continue  # dh vanishes on span(B) here: not a generic point for this h
            yield pt, [[a - (s[i] / s[j]) * b for a, b in zip(Bv[i], Bv[j])] for i in range(len(Bv)) if i != j]


def _leading_negative(expr: sp.Expr, coords) -> bool:
    """Whether the coefficient of the first coordinate linear in ``expr`` is negative (else: sympy's sign)."""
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


def construct_transform(
    system: DriftlessSystem,
    point: Mapping | None = None,
    seed: int = 0,
    deadline: float | None = None,
    max_candidates: int = 40,
    tried: list | None = None,
):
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

    # Δ^(n-3): its basis is where h2 lives (D_(n-3) = Δ^(n-3) ∩ ker dh1, below); for n >= 4, h1 is a first
    # integral of its Cauchy characteristic, for n = 3 any function with dh1 nonzero on Δ
    from ..lie.flags import derived_flag

    derived = derived_flag(system, seed, F)
    if derived.dims != tuple(range(2, n + 1)):
        return None, f"the derived flag has growth {derived.dims}, not {tuple(range(2, n + 1))}: no chained form", None
    base = FieldValues(F, list(derived.vectors[: n - 1]))
    char = _characteristic(F, list(derived.vectors[: n - 1])) if n >= 4 else []
    fallback = None
    count = 0
    char_values = FieldValues(F, char)
    for family in families:
        h1s = first_integrals(F, char_values, family, rng) if char else [(p, F.elem(p)) for p in family]

        def regular_normalisation(ev):
            # regular at the point first, then the simplest normalisation L_g h1 (f1 = g1 / L_g1 h1)
            a, b = F.lie(ev[1], G1), F.lie(ev[1], G2)
            va, vb = at_ref(a), at_ref(b)
            rank = 0 if (va not in (None, 0)) else (1 if (vb not in (None, 0)) else 2)
            main = a if a else b
            return (rank, main.size() if main else 10**9)

        for h1, H1 in _ordered(h1s, regular_normalisation):
            if count >= max_candidates or (deadline is not None and time.perf_counter() > deadline):
                note = (
                    "stopped at the budget"
                    if deadline is not None and time.perf_counter() > deadline
                    else f"stopped after {max_candidates} candidates for h1"
                )
                return fallback if fallback else (None, note, None)
            count += 1
            got = _with_h1(system, F, G1, G2, h1, H1, base, families, rng, point, (u1, u2), tried, deadline)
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
        return (
            None,
            (
                "no h1 among the candidate functions: no combination of the families tried (coordinates, "
                "sines and cosines of the angles, monomials of low degree; " + sizes + " functions) is a first "
                "integral of the Cauchy characteristic of the derived flag's member Δ^(n-3); first integrals of "
                "a generic distribution seldom have a closed form (the verdict above does not depend on it)"
            ),
            None,
        )
    why = "; ".join(f"h1 = {c.h1}: {c.outcome}" for c in tried[:4]) + (", ..." if len(tried) > 4 else "")
    return None, f"no h1, h2 found among the candidate functions ({why})", None


def _lie_at(F: FunctionField, h, Y: tuple, point: Mapping):
    """``L_Y h`` at a point of the coordinates, from the values of ``Y`` and ``dh`` there (exact)."""
    cp = F.chart_point(point)
    if cp is None:
        return F.value_at(F.lie(h, Y), point)
    total = flint.fmpq(0)
    for c, y in zip(F.coords, Y):
        if not y:
            continue
        d = F.d(h, c)
        if not d:
            continue
        a, b = y.evaluate(cp), d.evaluate(cp)
        if a is None or b is None:
            return F.value_at(F.lie(h, Y), point)
        total += a * b
    return sp.Rational(int(total.p), int(total.q))


def _lie_nonzero(F: FunctionField, h, Y: tuple) -> bool:
    """Whether ``L_Y h`` is not identically zero: nonzero at an exact random point proves it, else decided exactly."""
    for _ in range(3):
        pt = F.random_point()
        vals = [(y.evaluate(pt), F.d(h, c).evaluate(pt)) for c, y in zip(F.coords, Y) if y and F.d(h, c)]
        if any(a is None or b is None for a, b in vals):
            continue
        if sum((a * b for a, b in vals), flint.fmpq(0)) != 0:
            return True
        break
    return bool(F.lie(h, Y))


def _with_h1(system, F, G1, G2, h1, H1, base, families, rng, point, inputs, tried, deadline=None):
    """The construction for one ``h1``: ``None`` if it gives no exact transformation, else
    ``(transform, note, normalised, regular_at_point)``.

    For a ``h1`` that works, ``span{f2, ..., ad_f1^(n-3) f2}`` is ``Δ^(n-3) ∩ ker dh1`` (in the chained
    coordinates both are ``span{e2, ..., e_(n-1)}``, and the construction's coordinates are chained ones), so
    ``h2`` is sought among the first integrals of that intersection, known at exact points from a basis of
    ``Δ^(n-3)`` (no bracket of the normalised fields is computed); the transformation built from it is then
    verified exactly, which is what makes it one.
    """
    n = system.dimension
    coords = system.coords
    u1, u2 = inputs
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
    ref = {c: sp.sympify((point or {}).get(c, 0)) for c in coords}
    dist = PointwiseDistribution(base, H1)
    best = None
    dh1 = tuple(F.d(H1, c) for c in coords)
    for family in families:
        if deadline is not None and time.perf_counter() > deadline:
            break
        h2s = first_integrals(F, dist, family, rng, check=False)
        for h2, H2 in _ordered(h2s, lambda ev: 0)[:12]:
            dh2 = tuple(F.d(H2, c) for c in coords)
            E = F.echelon()
            if not (E.add(dh1) and E.independent_at_point(dh2)):
                continue  # h2 a function of h1 (or constant)
            chain = [H2]
            for _ in range(n - 2):
                chain.append(F.lie(chain[-1], f1))
            if not chain[-1]:
                continue
            phi = [H1] + list(reversed(chain))
            v = a * F.elem(u1) + b * F.elem(u2)
            w = F.lie(phi[1], G1) * F.elem(u1) + F.lie(phi[1], G2) * F.elem(u2)
            if _check(system, F, phi, v, w, (u1, u2), stop_early=True) is None:
                tried.append(
                    Candidate(
                        str(h1),
                        str(h2),
                        "not exact: dh2 does not annihilate the distribution "
                        "(a first integral only at the points sampled)",
                    )
                )
                continue
            parts = {"phi": phi, "v": v, "w": w}
            t = verify_transform(system, [None] * n, (None, None), (u1, u2), "constructed", h1, h2, F, parts)
            note = f"Murray-Sastry construction with h1 = {h1}, h2 = {h2}"
            where = "the origin" if point is None else "the point"
            regular, why = regular_at(t, ref)
            if regular:
                tried.append(Candidate(str(h1), str(h2), f"exact, regular at {where}"))
                return t, note, (f1, f2, H1), True
            tried.append(Candidate(str(h1), str(h2), f"exact, singular at {where}: {why}"))
            best = best or (t, note + f" (singular at {where}: {why})", (f1, f2, H1), False)
        if best is not None:
            return best
    tried.append(Candidate(str(h1), None, "no h2 among the families of candidate functions"))
    return None
