"""Pure rotations of the car (7) with three held moves, for every angle: a parametric Krawczyk cover.

A rotation by ``Δθ`` about the rear axle is the motion from ``(0, 0, 0, 0)`` to ``(0, 0, Δθ, 0)``.
With three held moves ``(u1_k, u2_k)`` of ``Te = 1`` and exact steering rates ``u2 = (b1, b2, -(b1 +
b2))`` the final steering angle is exactly 0, the heading ``θ = Σ u1_k G_k`` is linear in the
speeds, and the position is ``xc + i yc = Σ u1_k e^{iΘ_k} ∫_0^1 e^{i u1_k g_k(t)} dt``
(:mod:`liealg.car.validated`).  Scaling the speeds by the angle, ``u1 = ε â`` with ``ε = Δθ``, the
heading equation becomes ``Σ â_k G_k = 1`` (it gives ``â_3``) and, with the total heading inside
move ``k`` equal to ``ε φ_k(t)``, ``φ_k = Θ̂_k + â_k g_k(t)``,

    xc/ε = Σ â_k ∫ cos(ε φ_k) dt,    yc/ε² = Σ â_k ∫ φ_k sinc(ε φ_k) dt,

two equations in ``(â_1, â_2)`` that are analytic in ``ε`` *including* ``ε = 0``.  A root at ``ε > 0``
is a rotation by ``ε``.  A parametric Krawczyk test on a box ``X`` and an interval ``E`` of ``ε``,

    K = m - Y [F(m, ε0) + F_ε(m, E)(E - ε0)] + (I - Y F_â(X, E)) (X - m)   (centred in ε; F(m, E) when 0 ∈ E),

with every term enclosed by ball arithmetic (``acb.integral``), proves, when ``K ⊂ int X``, that for
*every* ``ε`` in ``E`` there is exactly one root in ``X`` (inclusion monotonicity: ``K(X; ε) ⊂ K``).
:func:`cover` chains such tests over an interval of angles, each box centred on a floating-point
continuation of the root (which only proposes the boxes).  Negative angles follow from the exact
reflection symmetry (``u2 -> -u2``), ``Δθ = 0`` from the zero controls.

Finding the boxes (continuation, halving refused intervals) costs about 2.4 tests per box; testing
given boxes costs one.  So :func:`every_rotation` first tests again (:func:`replay`) the boxes of a recorded
cover (:data:`RECORDED`, package data written by ``benchmarks/bench_rotation_cover.py --write``):
each recorded box is only a proposal, tested again here exactly as :func:`cover` tests it, and the
intervals must abut from ``lo`` to ``hi``; a family whose recorded boxes do not all pass (other
code, other rates) is covered afresh by :func:`cover`.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from importlib import resources
from typing import Any

import numpy as np
from flint import acb, arb, ctx

from .validated import g_factory, heading_integral_arb, to_arb

__all__ = [
    "Family",
    "FAMILIES",
    "SPLIT",
    "rescaled_float",
    "branch",
    "krawczyk_rotation",
    "cover",
    "CoverResult",
    "every_rotation",
    "replay",
    "recorded_boxes",
    "RECORDED",
    "steering_inside",
]

#: Working precision (bits) of the cover: the enclosures need a few correct digits, not many.
PREC = 64
#: Relative and absolute tolerance of the integrals (enclosures stay rigorous; a looser target is faster).
TOL = 1e-10
#: Gauss-Legendre nodes of the floating-point model that proposes the boxes.
_TQ, _WQ = np.polynomial.legendre.leggauss(48)
_TQ, _WQ = (_TQ + 1) / 2, _WQ / 2


@dataclass(frozen=True)
class Family:
    """Exact steering rates ``u2 = (b1, b2, -(b1+b2))`` and a root ``â`` of the rescaled system at angle ``at``."""

    rates: tuple
    """``(b1, b2)`` as exact decimal strings (the third rate is ``-(b1 + b2)``)."""
    at: float
    """The angle where :attr:`root` is a root (floating point; the search that found it proves nothing)."""
    root: tuple
    """``(â_1, â_2)`` at :attr:`at` (floating point)."""

    def u2(self) -> tuple:
        b1, b2 = (Fraction(b) for b in self.rates)
        return b1, b2, -(b1 + b2)


#: The families of the cover of [0, π]: exact rates, and a root proposed by a floating-point search over
#: rates (continuation of the roots from ε = 0 and from ε = π; any proposal will do, the tests decide).
FAMILIES = (
    Family(("-0.353875", "-0.368114"), 0.0, (1.6241464546, -3.1088788482)),
    Family(("-0.5", "1.3"), math.pi, (-3.596, -3.893)),
)
#: Where each family is used: ``[0, 1]`` and ``[1, π]``, the last end the float just above π.
SPLIT = (0.0, 1.0, math.nextafter(math.pi, math.inf))


# ------------------------------------------------------------------------------------------------
# floating point: the model that proposes boxes
# ------------------------------------------------------------------------------------------------


def _setup(u2s):
    bs = [float(b) for b in u2s]
    phis = [0.0, bs[0], bs[0] + bs[1]]
    g = [-np.log(np.cos(phis[k] + bs[k] * _TQ) / math.cos(phis[k])) / bs[k] for k in range(3)]
    G = [float(-math.log(math.cos(phis[k] + bs[k]) / math.cos(phis[k])) / bs[k]) for k in range(3)]
    return g, G


def rescaled_float(ah, eps: float, setup) -> np.ndarray:
    """The rescaled system ``(xc/ε, yc/ε²)`` at ``â = (â_1, â_2)`` in floating point (``setup = _setup(u2s)``)."""
    g, G = setup
    a1, a2 = ah
    a = [a1, a2, (1 - a1 * G[0] - a2 * G[1]) / G[2]]
    Th = [0.0, a1 * G[0], a1 * G[0] + a2 * G[1]]
    f1 = f2 = 0.0
    for k in range(3):
        ph = Th[k] + a[k] * g[k]
        f1 += a[k] * float(np.dot(_WQ, np.cos(eps * ph)))
        f2 += a[k] * float(np.dot(_WQ, ph * np.sinc(eps * ph / math.pi)))
    return np.array([f1, f2])


def _jac_float(ah, eps, setup, h=1e-7):
    return np.column_stack(
        [(rescaled_float(ah + h * e, eps, setup) - rescaled_float(ah - h * e, eps, setup)) / (2 * h) for e in np.eye(2)]
    )


def _newton(x, eps, setup, iterations=12):
    for _ in range(iterations):
        f = rescaled_float(x, eps, setup)
        if np.max(np.abs(f)) < 1e-13:
            return x
        x = x - np.linalg.solve(_jac_float(x, eps, setup), f)
    return x if np.max(np.abs(rescaled_float(x, eps, setup))) < 1e-10 else None


def branch(family: Family, eps: float, guess=None):
    """The floating-point root of the family at angle ``eps`` by continuation from ``family.at`` (or ``guess``)."""
    setup = _setup(family.u2())
    x = np.array(family.root if guess is None else guess, dtype=float)
    start = family.at if guess is None else eps
    steps = max(1, int(abs(eps - start) / 0.01))
    for e in np.linspace(start, eps, steps + 1)[1:]:
        x = _newton(x, e, setup)
        if x is None:
            return None
    return x


# ------------------------------------------------------------------------------------------------
# ball arithmetic: the enclosures
# ------------------------------------------------------------------------------------------------


def _integrals(a1: arb, a2: arb, eps: arb, u2s, what: Sequence[str], l=1):
    """Per move ``k``: the heading integrals ``G``, the speeds ``â`` and the requested integrals over ``[0, 1]``
    (``C = ∫cos(εφ)``, ``S = ∫φ sinc(εφ)``, ``Cg = ∫cos(εφ) g``, ``Sg = ∫φ sinc(εφ) g``, ``PC = ∫φ cos(εφ)``,
    ``PS = ∫φ sin(εφ)``), enclosures valid for every value in the balls."""
    bs = [Fraction(b) for b in u2s]
    phis = [Fraction(0), bs[0], bs[0] + bs[1]]
    G = [heading_integral_arb(phis[k], bs[k], l) for k in range(3)]
    a = [a1, a2, (1 - a1 * G[0] - a2 * G[1]) / G[2]]
    Th = [arb(0), a1 * G[0], a1 * G[0] + a2 * G[1]]
    E = acb(eps)
    out = []
    for k in range(3):
        gk = g_factory(phis[k], bs[k], l)
        A, T = acb(a[k]), acb(Th[k])

        def phi(t, an, A=A, T=T, gk=gk):
            return T + A * gk(t, an)

        fs: dict[str, Any] = {
            "C": lambda t, an, phi=phi: (E * phi(t, an)).cos(),
            "S": lambda t, an, phi=phi: phi(t, an) * (E * phi(t, an)).sinc(),
            "Cg": lambda t, an, phi=phi, gk=gk: (E * phi(t, an)).cos() * gk(t, an),
            "Sg": lambda t, an, phi=phi, gk=gk: phi(t, an) * (E * phi(t, an)).sinc() * gk(t, an),
            "PC": lambda t, an, phi=phi: phi(t, an) * (E * phi(t, an)).cos(),
            "PS": lambda t, an, phi=phi: phi(t, an) * (E * phi(t, an)).sin(),
        }
        vals = {}
        for w in what:
            v = acb.integral(fs[w], 0, 1, rel_tol=TOL, abs_tol=TOL)
            if not v.is_finite():
                raise ValueError("non-finite enclosure of a rotation integral")
            vals[w] = v.real
        out.append(vals)
    return G, a, out


def _F(a1, a2, eps, u2s):
    _, a, I = _integrals(a1, a2, eps, u2s, ("C", "S"))
    return [sum((a[k] * I[k]["C"] for k in range(3)), arb(0)), sum((a[k] * I[k]["S"] for k in range(3)), arb(0))]


def _F_eps(a1, a2, eps, u2s):
    """∂F/∂ε (``eps`` a ball not containing 0)."""
    _, a, I = _integrals(a1, a2, eps, u2s, ("S", "PC", "PS"))
    return [
        -sum((a[k] * I[k]["PS"] for k in range(3)), arb(0)),
        sum((a[k] * (I[k]["PC"] - I[k]["S"]) for k in range(3)), arb(0)) / eps,
    ]


def _F_a(a1, a2, eps, u2s):
    """∂F/∂(â_1, â_2) (``â_3`` eliminated)."""
    G, a, I = _integrals(a1, a2, eps, u2s, ("C", "S", "Cg", "Sg"))
    da = [(arb(1), arb(0)), (arb(0), arb(1)), (-G[0] / G[2], -G[1] / G[2])]
    # ∂φ_k/∂â_j = c + d g_k(t)
    cd = [
        [(arb(0), arb(1)), (arb(0), arb(0))],
        [(G[0], arb(0)), (arb(0), arb(1))],
        [(G[0], -G[0] / G[2]), (G[1], -G[1] / G[2])],
    ]
    J = [[arb(0), arb(0)], [arb(0), arb(0)]]
    for k in range(3):
        for j in range(2):
            c, d = cd[k][j]
            J[0][j] += da[k][j] * I[k]["C"] - eps * eps * a[k] * (c * I[k]["S"] + d * I[k]["Sg"])
            J[1][j] += da[k][j] * I[k]["S"] + a[k] * (c * I[k]["C"] + d * I[k]["Cg"])
    return J


def _angles(lo: float, hi: float) -> arb:
    """A ball containing every angle of ``[lo, hi]`` (floats, exactly)."""
    return arb(lo).union(arb(hi))


def _F_over(mid, lo: float, hi: float, u2s) -> list:
    """An enclosure of ``F(mid, ε)`` for every ``ε`` in ``[lo, hi]`` (centred in ε when ``lo > 0``: mean value
    theorem about the midpoint)."""
    with ctx.workprec(PREC):
        m = [arb(mid[0]), arb(mid[1])]
        E = _angles(lo, hi)
        if lo > 0:
            e0 = arb((lo + hi) / 2)  # any point of E
            F0 = _F(m[0], m[1], e0, u2s)
            Fe = _F_eps(m[0], m[1], E, u2s)
            return [F0[p] + Fe[p] * (E - e0) for p in range(2)]
        return _F(m[0], m[1], E, u2s)


def krawczyk_rotation(mid: Sequence[float], rad: Sequence[float], lo: float, hi: float, u2s, Y, Fm=None) -> tuple:
    """One parametric Krawczyk test: ``(proved, K, X)`` on the box ``mid ± rad`` for every angle ``ε`` in
    ``[lo, hi]`` (``Y``: any 2x2 float matrix, an approximate inverse of the Jacobian; ``Fm``:
    :func:`_F_over` of the same centre and angles, if already computed).

    Examples
    --------
    Family A near a quarter turn, and the same box for angles where its root has moved away:

    >>> fam = FAMILIES[0]
    >>> r = branch(fam, 0.8)
    >>> Y = np.linalg.inv(_jac_float(r, 0.8, _setup(fam.u2())))
    >>> krawczyk_rotation(r, (1e-3, 1e-3), 0.799, 0.801, fam.u2(), Y)[0]
    True
    >>> krawczyk_rotation(r, (1e-3, 1e-3), 0.899, 0.901, fam.u2(), Y)[0]
    False
    """
    if Fm is None:
        Fm = _F_over(mid, lo, hi, u2s)
    with ctx.workprec(PREC):
        m = [arb(mid[0]), arb(mid[1])]
        X = [arb(mid[0], rad[0]), arb(mid[1], rad[1])]
        E = _angles(lo, hi)
        JX = _F_a(X[0], X[1], E, u2s)
        Yb = [[arb(float(Y[p][q])) for q in range(2)] for p in range(2)]
        YF = [Yb[p][0] * Fm[0] + Yb[p][1] * Fm[1] for p in range(2)]
        M = [
            [(arb(1) if p == q else arb(0)) - (Yb[p][0] * JX[0][q] + Yb[p][1] * JX[1][q]) for q in range(2)]
            for p in range(2)
        ]
        D = [X[q] - m[q] for q in range(2)]
        K = [m[p] - YF[p] + M[p][0] * D[0] + M[p][1] * D[1] for p in range(2)]
        return all(X[p].contains_interior(K[p]) for p in range(2)), K, X


@dataclass
class CoverResult:
    """What :func:`cover` proved."""

    family: Family
    lo: float
    hi: float
    covered_to: float
    """The cover is proved on ``[lo, covered_to]`` (``covered_to == hi``: the whole interval)."""
    boxes: list = field(default_factory=list)
    """``(ε_lo, ε_hi, â_1 mid, â_2 mid, rad_1, rad_2)`` of each proved box, in order."""
    tests: int = 0
    seconds: float = 0.0
    source: str = "computed"
    """``"computed"`` (found by :func:`cover`) or ``"recorded"`` (the boxes of :data:`RECORDED`, each tested again)."""

    @property
    def complete(self) -> bool:
        return self.covered_to >= self.hi

    def to_json(self) -> dict:
        return {
            "rates": list(self.family.rates) + [str(self.family.u2()[2])],
            "interval": [self.lo, self.hi],
            "covered_to": self.covered_to,
            "complete": self.complete,
            "boxes": len(self.boxes),
            "tests": self.tests,
            "seconds": round(self.seconds, 2),
            "source": self.source,
            "largest_box_radius": max((max(b[4], b[5]) for b in self.boxes), default=None),
            "first_box": self.boxes[0] if self.boxes else None,
            "last_box": self.boxes[-1] if self.boxes else None,
        }


def cover(
    family: Family,
    lo: float,
    hi: float,
    width: float = 0.01,
    max_width: float = 0.05,
    min_width: float = 1e-5,
    deadline: float | None = None,
    grow: float = 1.15,
) -> CoverResult:
    """Chain parametric Krawczyk tests over the angles ``[lo, hi]`` along the family's root branch.

    Each interval of angles is proposed with the floating-point root at its ends and middle; its box
    is centred at the middle root, with half-widths 1.5 times the root's excursion over the interval
    (doubled once when the test's ``K`` sticks out).  A refused interval is halved.  ``lo`` and ``hi``
    are floats; the cover's intervals are exact binary floats that abut exactly (each starts where the
    previous one ended), so their union is ``[lo, covered_to]``.  Stops early at ``deadline``
    (``time.perf_counter()`` value).
    """
    start = time.perf_counter()
    res = CoverResult(family, lo, hi, lo)
    setup = _setup(family.u2())
    u2s = family.u2()
    x = branch(family, lo)
    if x is None:
        return res
    a, w = lo, width
    while a < hi:
        if deadline is not None and time.perf_counter() > deadline:
            break
        b = min(hi, a + w)
        mid = (a + b) / 2
        r0 = branch(family, mid, x)
        rb = branch(family, b, r0) if r0 is not None else None
        ra = x  # the root at a: the previous interval's end
        ok = False
        if r0 is not None and ra is not None and rb is not None:
            rad = [1.5 * max(abs(ra[i] - r0[i]), abs(rb[i] - r0[i])) + 1e-12 for i in range(2)]
            Y = np.linalg.inv(_jac_float(r0, mid, setup))
            Fm = _F_over(r0, a, b, u2s)
            for _ in range(2):
                res.tests += 1
                ok, K, X = krawczyk_rotation(r0, rad, a, b, u2s, Y, Fm)
                if ok:
                    break
                need = [float(abs(K[p] - arb(r0[p])).upper()) for p in range(2)]
                if not all(math.isfinite(v) for v in need):
                    break
                rad = [max(2 * need[p], 2 * rad[p]) for p in range(2)]
        if ok:
            res.boxes.append((a, b, float(r0[0]), float(r0[1]), rad[0], rad[1]))
            res.covered_to = b
            a, x, w = b, rb, min(w * grow, max_width)
        else:
            w /= 2
            if w < min_width:
                break
    res.seconds = time.perf_counter() - start
    return res


def steering_inside(family: Family) -> bool:
    """Whether the steering angle stays in ``(-π/2, π/2)`` on the three moves (it is linear on each move, so its
    ends decide: ``0, b1, b1 + b2, 0``; exact rationals against a ball of π)."""
    b1, b2, _ = family.u2()
    with ctx.workprec(PREC):
        return all(abs(to_arb(p)) < arb.pi() / 2 for p in (Fraction(0), b1, b1 + b2))


#: The package data file of the recorded cover (:func:`recorded_boxes`).
RECORDED = "rotation_cover.json"


def recorded_boxes() -> dict:
    """The recorded cover: ``{(rates, lo, hi): boxes}`` from :data:`RECORDED` (empty when the file is absent
    or unreadable: every family is then covered afresh).  Boxes are ``(ε_lo, ε_hi, â_1, â_2, rad_1, rad_2)``."""
    try:
        text = resources.files(__package__).joinpath(RECORDED).read_text(encoding="utf-8")
        data = json.loads(text)
        return {
            (tuple(f["rates"]), float(f["interval"][0]), float(f["interval"][1])): [
                tuple(float(v) for v in b) for b in f["boxes"]
            ]
            for f in data["families"]
        }
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def replay(family: Family, lo: float, hi: float, boxes: Sequence, deadline: float | None = None) -> CoverResult:
    """Test given boxes as :func:`cover` tests its own: the intervals must abut exactly from ``lo`` (each box
    starts where the previous one ended) and each must pass its parametric Krawczyk test; the cover is proved
    on ``[lo, covered_to]``, up to the first box that does not.

    Examples
    --------
    A cover found on a short interval, replayed; the same boxes with a gap are refused at the gap:

    >>> fam = FAMILIES[0]
    >>> found = cover(fam, 0.0, 0.05)
    >>> again = replay(fam, 0.0, 0.05, found.boxes)
    >>> again.complete, again.source, again.tests == len(found.boxes)
    (True, 'recorded', True)
    >>> replay(fam, 0.0, 0.05, found.boxes[1:]).covered_to
    0.0
    """
    start = time.perf_counter()
    res = CoverResult(family, lo, hi, lo, source="recorded")
    setup = _setup(family.u2())
    u2s = family.u2()
    for a, b, m1, m2, r1, r2 in boxes:
        if deadline is not None and time.perf_counter() > deadline:
            break
        if a != res.covered_to or not a < b <= hi:
            break
        mid = np.array([m1, m2])
        Y = np.linalg.inv(_jac_float(mid, (a + b) / 2, setup))
        res.tests += 1
        ok, _, _ = krawczyk_rotation((m1, m2), (r1, r2), a, b, u2s, Y)
        if not ok:
            break
        res.boxes.append((a, b, m1, m2, r1, r2))
        res.covered_to = b
    res.seconds = time.perf_counter() - start
    return res


def every_rotation(deadline: float | None = None, recorded: dict | None = None) -> list[CoverResult]:
    """The cover of every angle in ``[0, π]`` (:data:`FAMILIES` on the pieces of :data:`SPLIT`), one
    :class:`CoverResult` per family; complete when each is (negative angles: the reflection symmetry).

    Each family first replays its boxes of ``recorded`` (default :func:`recorded_boxes`; ``{}``: none);
    one whose replay is not complete is covered afresh by :func:`cover`."""
    recorded = recorded_boxes() if recorded is None else recorded
    out = []
    for family, lo, hi in zip(FAMILIES, SPLIT, SPLIT[1:]):
        boxes = recorded.get((family.rates, lo, hi))
        if boxes:
            res = replay(family, lo, hi, boxes, deadline=deadline)
            if res.complete:
                out.append(res)
                continue
        root = branch(family, family.at)  # polish the proposal at its own angle
        fam = Family(family.rates, family.at, tuple(root)) if root is not None else family
        out.append(cover(fam, lo, hi, deadline=deadline))
    return out
