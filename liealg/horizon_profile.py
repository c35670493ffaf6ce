"""The horizon profile of any driftless system: for Nc = 1, 2, ... held moves, rank and reachability.

The question of Proposition 1 asked of a user's system ``z' = sum_i u_i Z_i(z)``: with ``Nc`` held
moves of ``Te = 1`` from a point ``z0``, what is the generic rank of the endpoint map
``s : R^{m Nc} -> R^n``, and which targets does it reach?  Each answer carries its strength:

- ranks: ``exact`` (exact rank of the exact Jacobian at rational controls, polynomial flows),
  ``validated`` (a minor whose ball excludes 0, enclosed flows), ``numerical`` (singular values,
  the margin ``sigma_r / sigma_{r+1}`` stated).  A rank at a point is a lower bound of the generic
  rank; ``min(n, m Nc)`` is an upper bound; for polynomial flows a deficient rank is certified as
  the rank over ``QQ(u)``;
- targets reached: exact rational moves (polynomial flows, when fixing the moves of some inputs
  makes the remaining equations affine), a Krawczyk certificate that an exact solution lies
  within a stated radius of the printed moves (polynomial and enclosed flows), or the residual
  (numerical flows);
- targets not reached: a reduced Groebner basis ``{1}`` of ``(s - target)`` over ``QQ`` (polynomial
  flows), or ``reached = None`` and the search that was made.

For the (2,n) chained system given as fields (at the origin), rows come from
:func:`liealg.reachability.horizon_row`, so the profile is that of ``verify horizon --n``.
"""
from __future__ import annotations

import random
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Sequence

import numpy as np
import sympy as sp

from .fields import DriftlessSystem, bracket
from .flows import ClosedFormFlow, NotEnclosable, PolynomialFlow, held_flow

__all__ = [
    "ProfileSettings",
    "TargetResult",
    "ProfileRow",
    "Profile",
    "as_chained",
    "top_layer_directions",
    "default_targets",
    "krawczyk",
    "profile_row",
    "horizon_profile",
    "estimate_seconds",
]

STRENGTH_ORDER = {"exact": 0, "validated": 1, "numerical": 2}


@dataclass(frozen=True)
class ProfileSettings:
    """How hard each row searches."""

    seed: int = 0
    """Seed of every random point and start."""
    rank_points: int = 3
    """Random control sequences at which the Jacobian rank is evaluated (the maximum is kept)."""
    starts: int = 12
    """Seeded starts of the Gauss-Newton search for a witness."""
    groebner_seconds: float = 20.0
    """Time limit of one Groebner basis (in a child process)."""
    tolerance: float = 1e-11
    """Residual (max-norm) under which a numerical solve counts as converged."""
    numerical_starts: int = 6
    """Starts for numerical flows (each evaluation integrates the variational equations)."""
    homotopies: int = 6
    search_seconds: float = 60.0
    """Wall-time cap of the witness search for one target in one row (stated in the coverage)."""
    """Target homotopies ``s(U0) -> target`` tried when the direct starts fail (3 for numerical flows, none when
    the rank is below ``n``: the image is then a null set and a homotopy has no path to follow)."""


@dataclass
class TargetResult:
    """Whether one target is reached with ``Nc`` moves, and the evidence."""

    target: list
    """The target state, as strings."""
    reached: bool | None
    """``True``, ``False``, or ``None`` (undecided: see ``coverage``)."""
    certificate: dict | None = None
    """``{"kind", "strength", ...}``: why ``reached`` holds."""
    witness: dict | None = None
    """``{"u": [[one string per input] per move], "strength", ...}`` when reached."""
    coverage: str | None = None
    """What the search covered when undecided."""

    def to_json(self) -> dict:
        out = {"target": self.target, "reached": self.reached, "certificate": self.certificate, "witness": self.witness}
        if self.coverage is not None:
            out["coverage"] = self.coverage
        return out

    @property
    def strength(self) -> str | None:
        src = self.witness if self.reached else self.certificate
        return None if src is None else src.get("strength")


@dataclass
class ProfileRow:
    """One control horizon."""

    nc: int
    """Number of held moves."""
    jacobian_rank: int
    """Generic rank of ``ds/du`` (certified or a lower bound: see ``rank``)."""
    rank_kind: str
    """``exact``, ``validated`` or ``numerical``."""
    rank: dict
    """The rank evidence: bound, points, minors or singular values."""
    targets: list
    """One :class:`TargetResult` per target."""
    onto: bool | None = None
    """Whether ``s`` is onto (known for the chained system only)."""
    seconds: float = 0.0
    """Wall time of the row."""
    notes: list = field(default_factory=list)
    """Remarks."""

    def to_json(self) -> dict:
        return {"nc": self.nc, "jacobian_rank": self.jacobian_rank, "rank_kind": self.rank_kind, "rank": self.rank,
                "upper_bound": self.rank.get("upper_bound"), "onto": self.onto,
                "targets": [t.to_json() for t in self.targets], "seconds": round(self.seconds, 4), "notes": self.notes}


@dataclass
class Profile:
    """The horizon profile of a system."""

    rows: list
    flow_kind: str
    """``exact``, ``validated`` or ``numerical``: the strongest flows available."""
    flow_reason: str
    targets: list
    """The targets (as strings) and where each came from."""
    minimal_nc: dict
    """``{"full_rank", "all_targets", "all_targets_numerical"}``."""
    growth: tuple | None
    degree: int | None
    chained_n: int | None = None
    notes: list = field(default_factory=list)


# ---------------------------------------------------------------------------------------------
# recognising the chained system, the top layer of the filtration, the targets
# ---------------------------------------------------------------------------------------------


def as_chained(system: DriftlessSystem) -> int | None:
    """``n`` when the fields are exactly those of the (2,n) chained system (6) in the given coordinates.

    Examples
    --------
    >>> from liealg.models import chained
    >>> as_chained(chained(5))
    5
    """
    from .models import chained

    n = system.dimension
    if system.inputs != 2 or n < 2:
        return None
    ref = chained(n)
    sub = dict(zip(ref.coords, system.coords))
    for Z, R in zip(system.fields, ref.fields):
        if any(sp.expand(a - b.subs(sub)) != 0 for a, b in zip(Z, R)):
            return None
    return n


def _parse_word(word: str, fields: Sequence, coords) -> sp.Matrix:
    if word.startswith("Z"):
        return fields[int(word[1:]) - 1]
    inner = word[1:-1]
    head, rest = inner.split(",", 1)
    return bracket(fields[int(head[1:]) - 1], _parse_word(rest, fields, coords), coords)


def top_layer_directions(system: DriftlessSystem, point: dict, seed: int = 0):
    """Directions of the top layer ``g_p(z0)`` minus ``g_{p-1}(z0)`` and the filtration at the point.

    The directions are a basis of the orthogonal complement of ``g_{p-1}(z0)`` in ``g_p(z0)``
    (exact), each scaled so that its largest component is 1 (a coordinate axis ``e_k`` when
    the complement is one).  Returns ``(directions, filtration)``.

    Examples
    --------
    >>> from liealg.models import car
    >>> sysc = car()
    >>> dirs, filt = top_layer_directions(sysc, {c: 0 for c in sysc.coords})
    >>> dirs, filt.growth
    ([[0, 1, 0, 0]], (2, 3, 4))
    """
    from .filtration import filtration_at

    filt = filtration_at(system, point, seed=seed)
    dims = list(filt.dims)
    top = max((k for k in range(1, len(dims)) if dims[k] > dims[k - 1]), default=0)
    level = top + 1  # 1-based level of the last increase
    coords = system.coords
    subs = {c: point[c] for c in coords}
    lower, upper = [], []
    for word, lv in filt.brackets:
        vec = [sp.nsimplify(sp.simplify(e.subs(subs))) for e in _parse_word(word, system.fields, coords)]
        if lv < level:
            lower.append(vec)
        if lv <= level:
            upper.append(vec)
    n = len(coords)
    L = sp.Matrix(lower) if lower else sp.zeros(0, n)
    U = sp.Matrix(upper)
    # complement of span(L) inside span(U): vectors of span(U) orthogonal to span(L)
    basis_u = U.T.columnspace()
    if L.rows:
        perp = L.nullspace()  # vectors orthogonal to every row of L
        P = sp.Matrix.hstack(*perp) if perp else sp.zeros(n, 0)
    else:
        P = sp.eye(n)
    Bu = sp.Matrix.hstack(*basis_u)
    # x in span(Bu) with x orthogonal to L: Bu c, L Bu c = 0
    if L.rows:
        coeffs = (L * Bu).nullspace()
    else:
        coeffs = [sp.eye(Bu.cols)[:, i] for i in range(Bu.cols)]
    dirs = []
    for c in coeffs:
        v = Bu * c
        v = [sp.nsimplify(sp.simplify(e)) for e in v]
        big = max(v, key=lambda e: abs(float(e)))
        dirs.append([sp.nsimplify(sp.simplify(e / big)) for e in v])
    del P
    return dirs, filt


def default_targets(system: DriftlessSystem, point: dict, seed: int = 0):
    """The targets ``z0 + d`` for each top-layer direction ``d`` (see :func:`top_layer_directions`)."""
    dirs, filt = top_layer_directions(system, point, seed)
    z0 = [point[c] for c in system.coords]
    return [[sp.nsimplify(a + b) for a, b in zip(z0, d)] for d in dirs], filt


# ---------------------------------------------------------------------------------------------
# numbers as strings
# ---------------------------------------------------------------------------------------------


def _dec(x: float) -> str:
    return repr(float(x))


def _exact_str(x) -> str:
    return str(Fraction(x)) if isinstance(x, (int, Fraction)) else str(x)


def _random_controls(rng: random.Random, nc: int, m: int, scale: float = 0.5):
    return [[scale * (2 * rng.random() - 1) for _ in range(m)] for _ in range(nc)]


# ---------------------------------------------------------------------------------------------
# ranks
# ---------------------------------------------------------------------------------------------


def _rank_exact(flow: PolynomialFlow, nc: int, rng: random.Random, settings: ProfileSettings) -> dict:
    from .reachability import exact_rank

    n, m = flow.n, flow.m
    upper = min(n, m * nc)
    best, best_point = -1, None
    for _ in range(settings.rank_points):
        U = [[Fraction(rng.randint(-40, 40), rng.randint(1, 9)) for _ in range(m)] for _ in range(nc)]
        _, J = flow.evaluate_exact(U)
        r = exact_rank(J)
        if r > best:
            best, best_point = r, U
        if best == upper:
            break
    out = {"rank": best, "upper_bound": upper, "strength": "exact",
           "point": [[str(c) for c in u] for u in best_point], "certified": best == upper,
           "method": "exact rank of ds/du at rational controls (a lower bound of the generic rank) and min(n, m Nc)"}
    if best < upper:
        from sympy.polys.matrices import DomainMatrix

        R, _ = flow.polys(nc)
        Jp = flow.jacobian_polys(nc)
        K = R.to_domain().get_field()
        M = DomainMatrix([[K.convert(e) for e in row] for row in Jp], (n, m * nc), K)
        generic = M.rank()
        out.update({"certified": generic == best, "rank_over_QQ(u)": generic,
                    "method": out["method"] + "; the rank over QQ(u) (fraction-free elimination) is the generic rank"})
        out["rank"] = generic
    return out


def _minor_rank_ball(J, Jf: np.ndarray) -> tuple[int, list, list, str]:
    """Largest ``r`` with an ``r x r`` minor (chosen by pivoted QR of the midpoints) whose ball excludes 0."""
    from flint import arb_mat
    from scipy.linalg import qr

    n, k = Jf.shape
    _, _, cols = qr(Jf, pivoting=True)
    _, _, rows = qr(Jf.T, pivoting=True)
    for r in range(min(n, k), 0, -1):
        for rr, cc in ((sorted(rows[:r]), sorted(cols[:r])),):
            M = arb_mat([[J[i, j] for j in cc] for i in rr])
            d = M.det()
            if not d.contains(0):
                return r, [int(i) for i in rr], [int(j) for j in cc], d.str(5, radius=True)
    return 0, [], [], ""


def _singular_margin(Jf: np.ndarray, rel: float = 1e-8):
    sv = np.linalg.svd(Jf, compute_uv=False)
    if sv.size == 0 or sv[0] == 0:
        return 0, sv, None
    r = int(np.sum(sv > rel * sv[0]))
    margin = None if r >= sv.size else (float(sv[r - 1] / sv[r]) if sv[r] > 0 else float("inf"))
    return r, sv, margin


def _evaluate_safely(flow, rng, nc, m, scale=0.5, tries=6):
    for _ in range(tries):
        U = _random_controls(rng, nc, m, scale)
        got = flow.evaluate(U)
        if got is not None and np.all(np.isfinite(got[1])):
            return U, got
        scale /= 2
    return None, None


def _rank_ball_or_numerical(flow, nc: int, rng: random.Random, settings: ProfileSettings) -> tuple[str, dict]:
    n, m = flow.n, flow.m
    upper = min(n, m * nc)
    best = {"rank": -1}
    for _ in range(settings.rank_points):
        U, got = _evaluate_safely(flow, rng, nc, m)
        if U is None:
            continue
        Jf = got[1]
        rnum, sv, margin = _singular_margin(Jf)
        entry = {"rank": rnum, "numerical_rank": rnum, "singular_values": [float(f"{s:.6g}") for s in sv],
                 "margin": margin, "point": [[_dec(c) for c in u] for u in U]}
        if flow.kind == "validated":
            from flint import arb

            try:
                Ub = [[arb(_dec(c)) for c in u] for u in U]
                _, J = flow.evaluate_ball(Ub)
                r, rows, cols, det = _minor_rank_ball(J, Jf)
                entry.update({"rank": r, "minor": {"rows": rows, "columns": cols, "det": det}})
            except NotEnclosable as exc:
                entry.update({"rank": 0, "enclosure_failed": str(exc)})
        if entry["rank"] > best["rank"]:
            best = entry
        if best["rank"] == upper:
            break
    if best["rank"] < 0:
        return "numerical", {"rank": 0, "upper_bound": upper, "strength": "numerical", "certified": False,
                             "method": "no random control sequence stayed in the domain of the fields"}
    best["upper_bound"] = upper
    if flow.kind == "validated" and best["rank"] > 0:
        best["strength"] = "validated"
        best["certified"] = best["rank"] == upper
        best["method"] = ("ball arithmetic: an r x r minor of ds/du whose enclosure excludes 0 at one control sequence "
                          "proves generic rank >= r; min(n, m Nc) bounds it above; max over "
                          f"{settings.rank_points} seeded points")
        if best["numerical_rank"] > best["rank"]:
            best["note"] = "the singular values suggest a larger rank than the balls proved"
        return "validated", best
    best["strength"] = "numerical"
    best["certified"] = False
    best["method"] = (f"singular values of ds/du (variational equations), rank = #(sigma > 1e-8 sigma_1), max over "
                      f"{settings.rank_points} seeded points; margin = sigma_r / sigma_(r+1)")
    return "numerical", best


# ---------------------------------------------------------------------------------------------
# witnesses
# ---------------------------------------------------------------------------------------------


def _gauss_newton(flow, target: np.ndarray, U0: np.ndarray, iters: int | None = None, tol: float = 1e-13,
                  clip: float | None = None, deadline: float | None = None):
    """Min-norm Gauss-Newton with backtracking on ``s(u) = target``; returns ``(u, residual)``.

    ``iters`` defaults to 40 (20 for numerical flows, whose evaluations integrate ODEs)."""
    cheap = flow.kind != "numerical"
    if iters is None:
        iters = 40 if cheap else 20
    lam_min = 1e-3 if cheap else 0.04
    nc, m = U0.shape
    x = U0.ravel().copy()
    got = flow.evaluate(x.reshape(nc, m))
    if got is None:
        return None, np.inf
    z, J = got
    res = np.max(np.abs(z - target))
    history = []
    for it in range(iters):
        if res < tol or (deadline is not None and time.perf_counter() > deadline):
            break
        history.append(res)
        if it >= (8 if cheap else 5) and res > 0.5 * history[-(6 if cheap else 4)]:
            break  # stagnating: not converging to a solution
        step = np.linalg.lstsq(J, target - z, rcond=None)[0]
        big = np.max(np.abs(step))
        if clip is not None and big > clip:  # a trust region: stay near the start (small moves)
            step = step * (clip / big)
        lam = 1.0
        improved = False
        while lam > lam_min:
            xn = x + lam * step
            g = flow.evaluate(xn.reshape(nc, m))
            if g is not None:
                rn = np.max(np.abs(g[0] - target))
                if np.isfinite(rn) and rn < res:
                    x, (z, J), res, improved = xn, g, rn, True
                    break
            lam /= 2
        if not improved:
            break
    return x.reshape(nc, m), res


def _search(flow, target, nc: int, rng: random.Random, settings: ProfileSettings, extra_starts=(), deficient=False):
    target = np.array([float(c) for c in target])
    best_u, best_res = None, np.inf
    tried = 0
    stop = time.perf_counter() + settings.search_seconds
    starts = list(extra_starts)
    count = settings.numerical_starts if flow.kind == "numerical" else settings.starts
    if deficient:
        count = min(count, 4)
    for k in range(count):
        scale = (0.5, 1.0, 2.0)[k % 3]
        starts.append(np.array(_random_controls(rng, nc, flow.m, scale)))
    passes = [(U0, 1.0) for U0 in starts] if flow.kind != "numerical" else []  # small steps first: small moves
    passes += [(U0, None) for U0 in starts]
    runs = "steps capped at 1, then free" if flow.kind != "numerical" else "free steps"
    for U0, clip in passes:
        tried += 1
        U, res = _gauss_newton(flow, target, np.asarray(U0, float), clip=clip, deadline=stop)
        if U is not None and res < best_res:
            best_u, best_res = U, res
        if time.perf_counter() > stop:
            return best_u, best_res, (f"{tried} Gauss-Newton runs from {len(starts)} seeded starts (uniform in [-s, s]^(m Nc), s = 0.5, 1, 2; {runs}),"
                                      f" stopped by the {settings.search_seconds:g} s search cap")
        if best_res < settings.tolerance:
            return best_u, best_res, f"{tried} Gauss-Newton runs from {len(starts)} seeded starts (uniform in [-s, s]^(m Nc), s = 0.5, 1, 2; {runs})"
    # Newton homotopy: from s(U0) (reached by U0) to the target, in steps
    homotopies = 0
    limit = 0 if deficient else 3 if flow.kind == "numerical" else settings.homotopies
    for U0 in starts[len(extra_starts):][:limit]:
        got = flow.evaluate(U0)
        if got is None:
            continue
        homotopies += 1
        U, res = _continuation(flow, U0, got[0], target, steps=8 if flow.kind == "numerical" else 12, deadline=stop)
        if U is not None:
            U, res = _gauss_newton(flow, target, U, deadline=stop)
            if res < best_res:
                best_u, best_res = U, res
        if best_res < settings.tolerance or time.perf_counter() > stop:
            break
    return best_u, best_res, (f"{tried} Gauss-Newton runs from {len(starts)} seeded starts (uniform in [-s, s]^(m Nc), s = 0.5, 1, 2; {runs}) and target homotopies "
                              f"s(U0) -> target from {homotopies} of them")


def _continuation(flow, U: np.ndarray, source: Sequence, target: Sequence, steps: int = 10,
                  deadline: float | None = None):
    """Follow solutions of ``s(u) = (1 - l) source + l target`` from a solution ``U`` for ``source``."""
    a = np.array([float(c) for c in source])
    b = np.array([float(c) for c in target])
    X = np.asarray(U, float)
    for k in range(1, steps + 1):
        lam = k / steps
        X, res = _gauss_newton(flow, (1 - lam) * a + lam * b, X, iters=12, tol=1e-9, deadline=deadline)
        if X is None or res > 1e-6:
            return None, np.inf
    return X, res


def krawczyk(flow, target: Sequence, U: np.ndarray, radii=(1e-12, 1e-10, 1e-8, 1e-6)) -> dict | None:
    """An existence certificate (Krawczyk) near the approximate solution ``U`` of ``s(u) = target``.

    ``n`` free controls (columns of a pivoted QR of the Jacobian) are kept; the others are fixed
    exactly at the printed decimal values.  The free controls are polished by Newton, printed as
    decimals ``x~``, and with ``X = x~ + [-r, r]^n`` and ``C ~ J_S(x~)^{-1}`` the Krawczyk operator
    ``K = x~ - C F(x~) + (I - C J_S(X)) (X - x~)`` is enclosed in ball arithmetic; ``K`` inside
    ``X`` proves that ``X`` holds exactly one solution.  Returns the certificate and the witness
    strings, or ``None``.
    """
    from flint import arb, arb_mat
    from scipy.linalg import qr

    nc, m = U.shape
    n = flow.n
    got = flow.evaluate(U)
    if got is None:
        return None
    _, J = got
    if np.linalg.matrix_rank(J) < n:
        return None
    _, _, piv = qr(J, pivoting=True)
    free = sorted(int(c) for c in piv[:n])
    x = U.ravel().astype(float).copy()
    fixed_str = {c: _dec(float(f"{x[c]:.15g}")) for c in range(nc * m) if c not in free}
    for c, s in fixed_str.items():
        x[c] = float(s)
    tgt = np.array([float(sp.N(c, 30)) for c in target])
    for _ in range(8):  # Newton on the square system
        g = flow.evaluate(x.reshape(nc, m))
        if g is None:
            return None
        z, Jf = g
        step = np.linalg.solve(Jf[:, free], tgt - z)
        x[free] += step
        if np.max(np.abs(step)) < 1e-15 * max(1.0, np.max(np.abs(x))):
            break
    g = flow.evaluate(x.reshape(nc, m))
    if g is None:
        return None
    C = np.linalg.inv(g[1][:, free])
    Cb = arb_mat([[arb(float(c)) for c in row] for row in C])
    strings = {c: _dec(x[c]) for c in free}
    strings.update(fixed_str)
    target_b = [_ball_of(c) for c in target]

    def controls(radius):
        balls = []
        for c in range(nc * m):
            b = arb(strings[c])
            if radius and c in free:
                b = arb(b.mid(), radius)
            balls.append(b)
        return [balls[j * m : (j + 1) * m] for j in range(nc)]

    try:
        zc, _ = flow.evaluate_ball(controls(0))
    except NotEnclosable:
        return None
    F = arb_mat([[zc[i] - target_b[i]] for i in range(n)])
    CF = Cb * F
    for r in radii:
        try:
            _, JX = flow.evaluate_ball(controls(arb(r)))
        except NotEnclosable:
            continue
        JS = arb_mat([[JX[i, c] for c in free] for i in range(n)])
        Mx = arb_mat([[(1 if i == j else 0) for j in range(n)] for i in range(n)]) - Cb * JS
        delta = arb_mat([[arb(0, r)] for _ in range(n)])
        K = Mx * delta - CF  # K - x~
        if all((K[i, 0].abs_upper() < r) for i in range(n)):
            resid = max(float(abs(zc[i] - target_b[i]).abs_upper()) for i in range(n))
            u = [[strings[j * m + i] for i in range(m)] for j in range(nc)]
            cert = {"kind": "krawczyk", "strength": "validated", "radius": r,
                    "free": [[c // m + 1, c % m + 1] for c in free],
                    "statement": f"with the other moves exactly as printed, exactly one solution of s(u) = target has its "
                                 f"free controls (move, input) within {r:g} (max-norm) of the printed values "
                                 "(Krawczyk operator enclosed in ball arithmetic)",
                    "enclosed_residual_at_printed_moves": f"{resid:.3g}"}
            return {"certificate": cert, "witness": {"u": u, "strength": "validated", "radius": r}}
    return None


def _ball_of(value):
    from .flows import _arb_of

    return _arb_of(value)


def _tdeg(p) -> int:
    return max((sum(mon) for mon in p.monoms()), default=0) if p else 0


def _exact_affine_witness(flow: PolynomialFlow, target: Sequence, nc: int, rng: random.Random, tries: int = 3):
    """Exact rational moves: fix the moves of some inputs so that the rest of ``s = target`` is affine.

    For each proper subset ``I`` of the inputs: the equations involving only the moves of ``I``
    must be linear in them (solved with random rational free values); the others, after
    substitution, must be affine in the remaining moves (solved exactly).  Verified by exact
    evaluation.  Returns ``(U, inputs_fixed)`` or ``None``.
    """
    from itertools import combinations

    from .polyring import row_echelon_fraction
    from .reachability import solve_exact

    m = flow.m
    R, s = flow.polys(nc)
    gens = R.gens[:-1]
    tgt = [Fraction(int(sp.Rational(c).p), int(sp.Rational(c).q)) for c in target]
    eqs = [p - R(sp.QQ(t.numerator, t.denominator)) for p, t in zip(s, tgt)]
    index = {g: k for k, g in enumerate(gens)}

    def used(p):
        return {k for k in range(len(gens)) if p.degree(gens[k]) > 0}

    subsets = [()] + [c for r in range(1, m) for c in combinations(range(m), r)]
    for inputs in subsets:
        F = [j * m + i for j in range(nc) for i in inputs]
        Fset = set(F)
        only_f = [p for p in eqs if used(p) <= Fset]
        if any(_tdeg(p) > 1 for p in only_f if p):
            continue
        rest = [p for p in eqs if not used(p) <= Fset]
        for _ in range(tries if F else 1):
            values = {}
            if F:
                # linear system in F: random values for non-pivot columns
                rows = [[Fraction(0)] * (len(F) + 1) for _ in only_f]
                for r, p in enumerate(only_f):
                    for monom, coeff in p.terms():
                        c = Fraction(int(coeff.numerator), int(coeff.denominator))
                        ks = [k for k, e in enumerate(monom) if e]
                        if not ks:
                            rows[r][-1] -= c
                        else:
                            rows[r][F.index(ks[0])] += c
                red, piv = row_echelon_fraction(rows) if rows else ([], [])
                if len(F) in piv:
                    break  # inconsistent
                vals = [None] * len(F)
                for col in range(len(F)):
                    if col not in piv:
                        vals[col] = Fraction(rng.randint(-9, 9) or 1, rng.randint(1, 4))
                for r in reversed(range(len(piv))):
                    col = piv[r]
                    vals[col] = red[r][-1] - sum(red[r][c] * vals[c] for c in range(len(F)) if c != col and red[r][c])
                values = {F[k]: vals[k] for k in range(len(F))}
            point = [None] * len(gens)
            for k, v in values.items():
                point[k] = v
            free = [k for k in range(len(gens)) if k not in Fset]
            A, b, ok, special = [], [], True, []
            for p in rest:
                q = p
                for k, v in values.items():
                    q = q.subs(gens[k], sp.QQ(v.numerator, v.denominator))
                if _tdeg(q) > 1:
                    special.append(p)
                    if len(special) > 1 or not values:
                        ok = False
                        break
                    continue
                row = [Fraction(0)] * len(free)
                const = Fraction(0)
                for monom, coeff in q.terms():
                    c = Fraction(int(coeff.numerator), int(coeff.denominator))
                    ks = [k for k, e in enumerate(monom) if e]
                    if not ks:
                        const += c
                    else:
                        row[free.index(ks[0])] += c
                A.append(row)
                b.append(-const)
            if not ok:
                break
            sol = solve_exact(A, b) if A else [Fraction(0)] * len(free)
            if sol is None:
                continue
            if special:
                # one equation is not affine: move along the solutions of the affine ones, then dilate the
                # fixed moves so that it holds (exact when it is homogeneous of degree 1 in them; checked below)
                from .qq import nullspace

                null = nullspace(A, len(free)) if A else [[Fraction(int(i == j)) for j in range(len(free))]
                                                                  for i in range(len(free))]
                if not null:
                    continue
                coef = [Fraction(rng.randint(-5, 5) or 1, rng.randint(1, 3)) for _ in null]
                sol = [x + sum(c * v[i] for c, v in zip(coef, null)) for i, x in enumerate(sol)]
                k_eq = eqs.index(special[0])
                full = dict(values)
                full.update(zip(free, sol))
                args = [sp.QQ(full[k].numerator, full[k].denominator) for k in range(len(gens))] + [sp.QQ(0)]
                val = s[k_eq](*args)
                if val == 0 or tgt[k_eq] == 0:
                    continue
                kappa = tgt[k_eq] / Fraction(int(val.numerator), int(val.denominator))
                for k in values:
                    point[k] = values[k] * kappa
            for k, v in zip(free, sol):
                point[k] = v
            U = [[point[j * m + i] for i in range(m)] for j in range(nc)]
            z, _ = flow.evaluate_exact(U)
            if z == tgt:
                return U, inputs
            for k, v in values.items():
                point[k] = v
    return None


_JOB: tuple | None = None


def _groebner_job(queue) -> None:
    from sympy.polys.groebnertools import groebner

    R, s, tgt = _JOB
    gens = [g for g in (p - R(t) for p, t in zip(s, tgt)) if g]
    basis = groebner(gens, R, method="buchberger")
    queue.put([str(g.as_expr()) for g in basis])


def _groebner_with_timeout(flow: PolynomialFlow, nc: int, target: Sequence, seconds: float):
    """Reduced Groebner basis (grevlex) of ``(s - target)`` over ``QQ`` in the control ring.

    Computed in a forked child process stopped after ``seconds``; ``None`` when it did not finish.
    """
    import multiprocessing as mp
    import queue as queue_mod

    from sympy import QQ
    from sympy.polys.orderings import grevlex
    from sympy.polys.rings import ring

    global _JOB
    R0, s0 = flow.polys(nc)
    names = [str(g) for g in R0.gens[:-1]]
    R, *_ = ring(",".join(names), QQ, grevlex)
    s = [R.from_dict({mon[:-1]: c for mon, c in p.terms()}) if p else R.zero for p in s0]
    tgt = [QQ(int(sp.Rational(c).p), int(sp.Rational(c).q)) for c in target]
    _JOB = (R, s, tgt)
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    proc = ctx.Process(target=_groebner_job, args=(q,), daemon=True)
    proc.start()
    try:
        return q.get(timeout=seconds)
    except queue_mod.Empty:
        return None
    finally:
        if proc.is_alive():
            proc.terminate()
        proc.join(1)
        _JOB = None


def _target_exact(flow, target, nc, rng, settings, rank) -> TargetResult:
    strs = [str(c) for c in target]
    rational = all(sp.sympify(c).is_Rational for c in target)
    if rational:
        hit = _exact_affine_witness(flow, target, nc, rng)
        if hit is not None:
            U, inputs = hit
            how = ("fixed the moves of input(s) " + ", ".join(str(i + 1) for i in inputs) + " (random rationals on the linear "
                   "equations they alone enter), solved the remaining affine equations exactly (and, when one equation "
                   "is not affine, dilated the fixed moves to satisfy it)") if inputs else \
                "s - target is affine in the controls: solved exactly"
            return TargetResult(strs, True,
                                certificate={"kind": "exact-witness", "strength": "exact", "method": how,
                                             "replayed": "s(u) == target exactly (rational arithmetic)"},
                                witness={"u": [[_exact_str(c) for c in u] for u in U], "strength": "exact"})
    # rank < n: Sard, not a certificate for one target; try the numerical search + Krawczyk
    U, res, tried = _search(flow, target, nc, rng, settings, deficient=rank["rank"] < flow.n)
    if U is not None and res < 1e-8:
        cert = krawczyk(flow, target, U)
        if cert is not None:
            return TargetResult(strs, True, certificate=cert["certificate"], witness=cert["witness"])
    gb = None
    if rational:
        gb = _groebner_with_timeout(flow, nc, target, settings.groebner_seconds)
        if gb == ["1"]:
            return TargetResult(strs, False, certificate={
                "kind": "groebner", "strength": "exact", "ideal": "(s_k(u) - target_k, k = 1..n) in QQ[u]",
                "groebner_basis": gb, "method": "sympy buchberger, grevlex",
                "statement": "the basis is {1}: no complex, hence no real, control sequence of Nc moves reaches the target"})
    if U is not None and res < settings.tolerance:
        return TargetResult(strs, True, certificate={"kind": "residual", "strength": "numerical", "residual": f"{res:.3g}"},
                            witness={"u": [[_dec(c) for c in u] for u in U], "strength": "numerical", "residual": f"{res:.3g}"})
    gb_text = ("the Groebner basis is not {1} (complex solutions exist)" if gb else
               f"no Groebner basis within {settings.groebner_seconds:g} s" if rational else "the target is not rational")
    return TargetResult(strs, None, coverage=(f"no exact affine witness; {tried}, best residual {res:.3g}; {gb_text}"))


def _target_search(flow, target, nc, rng, settings, rank) -> TargetResult:
    strs = [str(c) for c in target]
    U, res, tried = _search(flow, target, nc, rng, settings, deficient=rank["rank"] < flow.n)
    if U is not None and res < 1e-8 and flow.kind == "validated":
        cert = krawczyk(flow, target, U)
        if cert is not None:
            return TargetResult(strs, True, certificate=cert["certificate"], witness=cert["witness"])
    if U is not None and res < settings.tolerance:
        where = "Krawczyk test failed; " if flow.kind == "validated" else ""
        return TargetResult(strs, True,
                            certificate={"kind": "residual", "strength": "numerical", "residual": f"{res:.3g}",
                                         "method": where + "Gauss-Newton on the flow, residual max |s(u) - target|"},
                            witness={"u": [[_dec(c) for c in u] for u in U], "strength": "numerical",
                                     "residual": f"{res:.3g}"})
    return TargetResult(strs, None, coverage=f"{tried}, best residual {res:.3g}; no certificate of unreachability for these flows")


# ---------------------------------------------------------------------------------------------
# rows and the profile
# ---------------------------------------------------------------------------------------------


def _chained_row(n: int, nc: int, rng: random.Random, flow, targets, settings, trng) -> ProfileRow:
    from .reachability import horizon_row

    hr = horizon_row(n, nc, rng)
    results = []
    en = [0] * (n - 1) + [1]
    for target in targets:
        if [sp.sympify(c) for c in target] == en:
            cert = dict(hr.certificate)
            cert["strength"] = "exact" if hr.hardest_reachable is not None else None
            if hr.hardest_reachable:
                wit = {"u": [[v, w] for v, w in zip(hr.witness["v"], hr.witness["w"])], "strength": "exact",
                       "replayed": hr.witness["replayed"]}
                results.append(TargetResult([str(c) for c in target], True, certificate=cert, witness=wit))
            else:
                results.append(TargetResult([str(c) for c in target], hr.hardest_reachable, certificate=cert,
                                            coverage=None if hr.hardest_reachable is not None else "undecided"))
        else:
            results.append(_target_exact(flow, target, nc, trng, settings, {"rank": hr.jacobian_rank}))
    rank = dict(hr.jacobian)
    rank.update({"strength": "exact", "source": "liealg.reachability.horizon_row (as verify horizon --n)"})
    return ProfileRow(nc, hr.jacobian_rank, "exact", rank, results, onto=hr.surjective, notes=list(hr.notes))


def _continue_from_reached(flow, targets, results, settings) -> None:
    """For undecided targets, continue from the witnesses of reached targets of the same row."""
    for k, res in enumerate(results):
        if res.reached is not None:
            continue
        for j, other in enumerate(results):
            if other.reached is not True or other.witness is None:
                continue
            U0 = np.array([[float(sp.Rational(c)) if "/" in c else float(c) for c in u] for u in other.witness["u"]])
            U, r = _continuation(flow, U0, targets[j], targets[k])
            if U is None:
                continue
            U, r = _gauss_newton(flow, np.array([float(c) for c in targets[k]]), U)
            if r >= settings.tolerance and r >= 1e-8:
                continue
            cert = krawczyk(flow, targets[k], U) if flow.kind != "numerical" else None
            strs = [str(c) for c in targets[k]]
            how = f"continuation in the target from the witness of target {j + 1}"
            if cert is not None:
                cert["certificate"]["found_by"] = how
                results[k] = TargetResult(strs, True, certificate=cert["certificate"], witness=cert["witness"])
                break
            if r < settings.tolerance:
                results[k] = TargetResult(strs, True,
                                          certificate={"kind": "residual", "strength": "numerical", "residual": f"{r:.3g}",
                                                       "method": how + "; Gauss-Newton"},
                                          witness={"u": [[_dec(c) for c in u] for u in U], "strength": "numerical",
                                                   "residual": f"{r:.3g}"})
                break


def profile_row(flow, nc: int, targets: list, settings: ProfileSettings, chained_n: int | None = None,
                chained_rng: random.Random | None = None) -> ProfileRow:
    """The row of ``nc`` moves: rank and one :class:`TargetResult` per target."""
    start = time.perf_counter()
    rng = random.Random(f"{settings.seed}:profile:{nc}")
    if chained_n is not None:
        row = _chained_row(chained_n, nc, chained_rng, flow, targets, settings, rng)
    else:
        if flow.kind == "exact":
            rank = _rank_exact(flow, nc, rng, settings)
            kind = "exact"
        else:
            kind, rank = _rank_ball_or_numerical(flow, nc, rng, settings)
        results = []
        for target in targets:
            if flow.kind == "exact":
                results.append(_target_exact(flow, target, nc, rng, settings, rank))
            else:
                results.append(_target_search(flow, target, nc, rng, settings, rank))
        _continue_from_reached(flow, targets, results, settings)
        notes = []
        if rank["rank"] < flow.n and rank.get("certified"):
            notes.append("rank < n: the image of s has measure zero (Sard); not every target is reached")
        row = ProfileRow(nc, rank["rank"], kind, rank, results, notes=notes)
        if rank["rank"] < flow.n and rank.get("certified"):
            row.onto = False
    row.seconds = time.perf_counter() - start
    return row


def estimate_seconds(flow_kind: str, n: int, m: int, nc_max: int, chained_n: int | None = None) -> float:
    """A rough upper estimate of :func:`horizon_profile` (2 cores) for budgets."""
    if chained_n is not None:
        from .reachability import estimate_seconds as chained_estimate

        return chained_estimate(chained_n, nc_max) + 0.5 * nc_max
    # measured on the examples (2 shared cores): exact rows < 2 s, the car's rows 1-8 s, the trailers' rows
    # 2-100 s (each witness search is capped by ProfileSettings.search_seconds)
    per = {"exact": 0.3, "validated": 3.0, "numerical": 6.0}[flow_kind]
    return sum(per * nc * (n / 4.0) for nc in range(1, nc_max + 1)) + 1.0


def _certified(res: TargetResult) -> bool:
    return res.reached is True and res.strength in ("exact", "validated")


def horizon_profile(system: DriftlessSystem, point: dict, extra_targets: Sequence = (), nc_max: int | None = None,
                    settings: ProfileSettings = ProfileSettings(), use_default_targets: bool = True,
                    progress=None, deadline: float | None = None) -> Profile:
    """Rows ``Nc = 1..nc_max`` (stopping once every target is reached) of a system from ``point``.

    ``point`` maps every coordinate to an exact sympy number; ``extra_targets`` are full states.
    The default targets are ``z0 + d`` for the top-layer directions ``d`` of the filtration at the
    point (:func:`top_layer_directions`).  With ``nc_max`` given, every row up to it is computed;
    for the (2,n) chained system at the origin the default is ``n + 1`` rows, as ``verify horizon --n``.
    """
    notes = []
    z0 = [point[c] for c in system.coords]
    growth = degree = None
    targets = []
    try:
        defaults, filt = default_targets(system, point, settings.seed)
        growth, degree = filt.growth, filt.degree
    except Exception as exc:  # e.g. a point with no rational chart
        defaults = []
        notes.append(f"no filtration at the point ({exc})")
    if use_default_targets:
        targets += [list(t) for t in defaults]
    for t in extra_targets:
        if list(t) not in targets:
            targets.append(list(t))
    chained_n = as_chained(system) if all(sp.sympify(c) == 0 for c in z0) else None
    flow, reason = held_flow(system, z0)
    if chained_n is not None:
        reason = f"the (2,{chained_n}) chained system (6) at the origin: rows of verify horizon --n {chained_n}; " + reason
    stop_when_reached = nc_max is None and chained_n is None
    if nc_max is None and chained_n is not None:
        nc_max = chained_n + 1  # the rows of verify horizon --n: Nc = 1..n+1
    limit = nc_max if nc_max is not None else 2 * system.dimension
    rows = []
    chained_rng = random.Random(f"{settings.seed}:horizon:{chained_n}") if chained_n else None
    for nc in range(1, limit + 1):
        if deadline is not None and time.perf_counter() > deadline:
            notes.append(f"stopped before Nc = {nc}: over the time budget")
            break
        if progress is not None:
            progress(f"Nc = {nc}")
        row = profile_row(flow, nc, targets, settings, chained_n, chained_rng)
        rows.append(row)
        if stop_when_reached and targets and all(
                _certified(r) or (flow.kind == "numerical" and r.reached) for r in row.targets):
            break
    full = next((r.nc for r in rows if r.jacobian_rank == system.dimension and r.rank.get("strength") != "numerical"), None)
    full_num = next((r.nc for r in rows if r.jacobian_rank == system.dimension), None)
    all_t = next((r.nc for r in rows if targets and all(_certified(t) for t in r.targets)), None)
    all_num = next((r.nc for r in rows if targets and all(t.reached for t in r.targets)), None)
    minimal = {"full_rank": full, "all_targets": all_t, "full_rank_numerical": full_num,
               "all_targets_numerical": all_num}
    return Profile(rows, flow.kind, reason, [[str(c) for c in t] for t in targets], minimal, growth, degree,
                   chained_n, notes)
