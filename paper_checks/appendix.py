"""Appendix (proof of Proposition 1): every formula (A.16)-(A.33), derived by the engine and compared.

The truth is never the printed formula: it is the group product of exact flows
(:mod:`liealg.chained.group`), with the eliminations of the proof done by the engine
(:mod:`liealg.chained.appendix`).  Two exact routes decide each identity:

ring
    where the expansion is small (:func:`_use_ring`: ``Nc <= RING_LIMIT`` and ``s_n`` has at most
    ``RING_TERMS`` terms in ``Q[v, w]``, i.e. ``C(n+Nc-3, Nc-1) Nc``; every ``Nc <= 6`` for ``n <= 8``,
    ``Nc <= 4`` at ``n = 12``) the objects are expanded polynomials over ``QQ`` (sympy ring) and the
    identity is decided by comparing polynomials; determinants by Bareiss (sympy ring) *and*
    Berkowitz (python-flint ``fmpq_mpoly``);
points
    for larger ``Nc`` the derived objects are computed exactly at ``POINTS`` random integer points
    (coordinates uniform in ``[-2^31, 2^31]``, from ``ctx.rng(claim id)``) and compared with the
    printed formula evaluated there; a false "holds" has probability at most ``(d/N)^K``
    (Schwartz-Zippel, ``N = 2^32 + 1`` values, ``d`` the stated degree bound, ``K`` points).

Sizes: ``Nc = 3..n`` and ``q = 0..n-Nc`` unless a claim says otherwise; ``ctx.nc_max`` extends
``Nc`` beyond ``n`` (with ``q = 0..1``) for the identities that do not depend on ``n``
(``A.22-sum``, ``A.29``'s ``P_{Nc,0} = 1``, ``P-closed-form``, ``A.31``, ``detE-factored``, ``A.33``).

Claims: ``A.16``, ``A.16-left-invariance``, ``A.17`` ... ``A.33`` (one per formula, ``A.22-sum`` for
``sum_j v_j bbar_{i,j} = 0``), ``A.32-numerator`` (Step 4's reading of the numerator of (A.32)), and
beyond the paper ``P-closed-form``, ``detE-factored``, ``detF-factored``.
"""

from __future__ import annotations

import contextvars
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from math import comb, factorial

from sympy import QQ, ring

from liealg.chained import appendix as ap
from liealg.chained.group import endpoint, exp_point, flow_by_integration, group_inverse, group_product
from liealg.exact.polyring import (
    ControlPoint,
    berkowitz_det,
    berkowitz_det_flint,
    control_ring,
    det_fraction,
    det_ring,
    to_flint,
)
from liealg.exact.polyring import evaluate as ap_eval

from .appendix_costs import MEASURED_SECONDS
from .claim import ESTIMATES, Claim, Context, NotApplicable, Part, check, sz_bound

#: Largest ``Nc`` decided by full expansion in the polynomial ring (above: exact random points).
RING_LIMIT = 6
#: Largest number of terms of ``s_n`` in ``Q[v, w]`` (``C(n+Nc-3, Nc-1) Nc``) for the ring route: the
#: derivation costs about 0.6 ms per term (1.7 s at n = 8, Nc = 6; 32 s at n = 12, Nc = 6 under load).
RING_TERMS = 3000
#: Largest number of monomials of ``P_{Nc,q}`` (``C(q+Nc-2, Nc-2)``) compared in the ring by ``P-closed-form``.
P_RING_TERMS = 300
#: Random points per size on the points route (and on the constraint set).
POINTS = 3
#: Coordinates of random points are integers in ``[-BOUND, BOUND]``.
BOUND = 2**31
_N_VALUES = 2 * BOUND + 1

REF = "Appendix, eq. "


# --------------------------------------------------------------------------- helpers


def _q(x) -> str:
    x = Fraction(x)
    return str(x.numerator) if x.denominator == 1 else f"{x.numerator}/{x.denominator}"


def ring_terms(n: int, Nc: int) -> int:
    """Terms of ``s_n`` in ``Q[v_1..v_Nc, w_1..w_Nc]``: ``C(n+Nc-3, Nc-1) Nc`` (the size of the ring route)."""
    from math import comb

    return comb(n + Nc - 3, Nc - 1) * Nc if n >= 3 else Nc


def _use_ring(n: int, Nc: int) -> bool:
    """The ring route where the expansion is small, exact random points beyond (see the module docstring)."""
    return Nc <= RING_LIMIT and ring_terms(n, Nc) <= RING_TERMS


def _sizes(ctx: Context, extend: bool = False) -> list[tuple[int, list[int]]]:
    """``[(Nc, [q...]), ...]``: ``Nc = 3..n``, ``q = 0..n-Nc``; beyond ``n`` up to nc_max with q = 0..1."""
    out = [(Nc, list(range(ctx.n - Nc + 1))) for Nc in range(3, ctx.n + 1)]
    if extend and ctx.nc_max and ctx.nc_max > ctx.n:
        out += [(Nc, [0, 1]) for Nc in range(max(3, ctx.n + 1), ctx.nc_max + 1)]
    return out


def _nc_list(ctx: Context, extend: bool = False) -> list[int]:
    return [Nc for Nc, _ in _sizes(ctx, extend)]


@lru_cache(maxsize=32)
def _derived(n: int, Nc: int):
    """Derived objects in the ring: (C, B, Bbar, sbar, D, residual)."""
    C = control_ring(Nc)
    C, B = ap.B_derived(n, Nc, C)
    C, Bbar, sbar = ap.Bbar_derived(n, Nc, C)
    D, residual = ap.lambda_change(sbar, C)
    return C, B, Bbar, sbar, D, residual


@lru_cache(maxsize=64)
def _det(n: int, Nc: int, which: str, q: int = 0):
    """Determinant of F_{Nc+q} or E (ring, Bareiss) and the same by Berkowitz on flint; returns (det, agree)."""
    C, _, _, _, D, _ = _derived(n, Nc)
    M = ap.F_matrix(D, Nc, q) if which == "F" else ap.E_matrix(D, Nc)
    if not M:
        return C.one, True
    d1 = det_ring(M)
    d2 = berkowitz_det_flint(M)
    import flint

    ctx = flint.fmpq_mpoly_ctx.get(tuple(str(g) for g in C.ring.gens), "lex")
    return d1, to_flint(d1, ctx) == d2


def _rand(rng, k: int) -> list[Fraction]:
    return [Fraction(rng.randint(-BOUND, BOUND)) for _ in range(k)]


def _generic_vbar(rng, Nc: int, bound: int = BOUND) -> list[Fraction]:
    """Random ``v_1..v_{Nc-1}`` (no factor of the proof vanishes: checked, redrawn if needed)."""
    while True:
        vb = [Fraction(rng.randint(-bound, bound)) for _ in range(Nc - 1)]
        C = ControlPoint(Nc, tuple(ap.close_chain(vb)))
        bad = [C.run(a, b) for a, b in ap.genericity_factors(Nc)] + list(C.v)
        if Nc > 3:
            bad.append(ap.Q_sum(Nc, C))
        if all(x != 0 for x in bad):
            return vb


def _point_samples(rng, n: int, Nc: int) -> list:
    """``POINTS`` random ``(vbar, D at vbar)``, drawn once per ``(rng, n, Nc)`` in the running check and shared
    by every ``q``.

    Each identity (one ``(Nc, q)``) is still decided at ``POINTS`` independent uniform points, so its
    Schwartz-Zippel bound is unchanged; only the draws are shared between the identities.  The draws
    live in the running check's own cache (:data:`_SAMPLES`, set by :func:`_run_identity`), where the
    stream is alive, so its ``id`` is not reused.
    """
    cache = _SAMPLES.get()
    if cache is None:  # called outside a check: draw, keep nothing
        cache = {}
    key = (id(rng), n, Nc)
    if key not in cache:
        out = []
        for _ in range(POINTS):
            vb = _rand(rng, Nc - 1)
            out.append((vb, ap.D_at(n, vb)))
        cache[key] = (rng, out)
    return cache[key][1]


#: The Schwartz-Zippel bounds stated by the check that is running (see :func:`_run_identity`).
_BOUNDS: contextvars.ContextVar = contextvars.ContextVar("appendix_bounds", default=None)
SAMPLE_SET = f"integers uniform in [-{BOUND}, {BOUND}]"


def _sz(d: int, k: int = POINTS, what: str = "") -> str:
    """The Schwartz-Zippel bound of ``k`` points for a degree ``d`` identity, in words; also recorded as
    numbers (:func:`paper_checks.claim.sz_bound`) for the evidence of the running check."""
    rec = sz_bound(int(d), _N_VALUES, int(k), what=what, sample_set=SAMPLE_SET)
    bounds = _BOUNDS.get()
    if bounds is not None and rec not in bounds:
        bounds.append(rec)
    return (
        f"Schwartz-Zippel: degree <= {d}, {k} independent points from {_N_VALUES} values: error <= "
        f"({d}/{_N_VALUES})^{k} = {rec['error_bound']:.1e}"
    )


def _strength(all_ok: bool, used_points) -> str:
    """``probabilistic`` when a "holds" rests on random points (Schwartz-Zippel), else ``exact``.

    A failure is exact either way: a nonzero value at an exact point is a certain counterexample.
    """
    return "probabilistic" if all_ok and used_points else "exact"


def _verdict(all_ok: bool, corrected: bool = False) -> str:
    if not all_ok:
        return "fails"
    return "corrected" if corrected else "holds"


# --------------------------------------------------------------------------- budgets

#: The measured cost of each check at n = 12 (:mod:`paper_checks.appendix_costs`, written by
#: ``benchmarks/bench_appendix_costs.py --write`` from a run, with the machine and date it ran on) times
#: :data:`COST_MARGIN`; how it grows with n is each identity's ``work`` (:func:`_work`).
COST_MARGIN = 4.0
#: Seconds per term of ``s_n`` to derive the ring objects of one ``(n, Nc)`` (measured, loaded machine).
RING_SECONDS_PER_TERM = 1e-3


def _work(n: int, family: str) -> float:
    if family == "const":
        return 1.0
    if family == "n3":
        return float(n**3)
    if family == "nc":
        return float(sum(n * n * Nc * Nc for Nc in range(3, n + 1))) * (n / 12) ** 2
    return float(sum((n - Nc + 1) * n * n * Nc * Nc for Nc in range(3, n + 1))) * (n / 12) ** 2


def estimate_seconds(claim_id: str, n: int, nc_max: int | None = None) -> float:
    """A conservative wall-time estimate of an Appendix check at this size (for the budget).

    The measured cost at n = 12 (:data:`MEASURED_SECONDS`, times :data:`COST_MARGIN`) scaled by the growth
    of its work (the identity's ``work``), plus the ring
    derivations (``RING_SECONDS_PER_TERM`` per term of ``s_n``) of the sizes on the ring route;
    ``nc_max`` beyond ``n`` adds the extended sizes.

    Examples
    --------
    >>> estimate_seconds("A.27", 12) < estimate_seconds("A.27", 16) < estimate_seconds("A.27", 20)
    True
    """
    family = IDENTITY[claim_id].work
    t12 = COST_MARGIN * max(MEASURED_SECONDS.get(claim_id, 0.0), 0.01)
    m = max(n, nc_max or 0)
    est = t12 * _work(max(m, 3), family) / _work(12, family)
    if family in ("nc", "ncq"):
        est += sum(RING_SECONDS_PER_TERM * ring_terms(n, Nc) for Nc in range(3, n + 1) if _use_ring(n, Nc))
    return 0.05 + est


#: The paper's words that make each Appendix claim one about a continuum (every control sequence of the sizes).
SCOPE_WORDS = {
    "A.16": "'the following group operation on the Lie group N = R^n': every x, y",
    "A.16-left-invariance": "'the vector fields of system (6) are left-invariant': every point and translation",
    "A.17": "'(10) can be expressed as a product': every control sequence and x0",
    "A.18": "'x(j) = ...' for the j-th control pair: every (v_j, w_j)",
    "A.22-sum": "'for all i': every row and every control sequence",
    "A.24": "'if moreover s_i = 0 for all i <= Nc-1': every point of that set",
    "A.25": "'for all q = 0..n-Nc': every point of the set s_1 = ... = s_{Nc-1} = 0",
    "A.27": "every point of the set s_1 = ... = s_{Nc-1} = 0 with det E != 0",
    "A.32": "every point of the set s_1 = ... = s_{Nc-1} = 0 with det E != 0",
    "A.33": "'for all q = 1..n-Nc', 'hence s is not surjective': every control sequence",
    "P-closed-form": "(beyond the paper) an identity in v_1..v_{Nc-1}",
    "detE-factored": "(beyond the paper) an identity in v_1..v_{Nc-1}, and one point where Q_Nc = 0",
}
#: The words for the other formulas: an equation of the proof holds for every control sequence.
SCOPE_DEFAULT = "an equation of the proof, in the controls: every control sequence of the sizes stated"


# --------------------------------------------------------------------------- (A.16)-(A.18)


def _state_ring(n: int, extra: str = ""):
    names = [f"x{k}" for k in range(1, n + 1)] + [f"y{k}" for k in range(1, n + 1)] + [f"z{k}" for k in range(1, n + 1)]
    names += ["v", "w", "t"]
    R, *g = ring(",".join(names), QQ)
    return R, g[:n], g[n : 2 * n], g[2 * n : 3 * n], g[3 * n], g[3 * n + 1], g[3 * n + 2]


def _group_product_reading_i1(x, y):
    """Group law with the other reading of A: ones at (i+1, i) for i >= 1 (x_1 also shifted)."""
    n = len(x)
    out = [x[0] + y[0]]
    powers = [1]
    for _ in range(n):
        powers.append(powers[-1] * y[0])
    for k in range(1, n):
        acc = x[k]
        for m in range(1, k + 1):
            acc = acc + powers[m] * Fraction(1, factorial(m)) * x[k - m]
        out.append(acc + y[k])
    return out


def _decide_a_16(ctx: Context) -> dict:
    """Group law (A.16): x.y = exp(A y1) x + y; its exponentials are the flows of (6)."""
    n = ctx.n
    R, x, y, z, v, w, t = _state_ring(n)
    zero = [R.zero] * n
    # the flow of (6) from x for time t, integrated term by term, versus x . e^{t(X1 v + X2 w)}(0)
    flow_ok = group_product(x, exp_point(v, w, n, t)) == flow_by_integration(x, v, w, t)
    assoc = group_product(group_product(x, y), z) == group_product(x, group_product(y, z))
    ident = group_product(x, zero) == list(x) and group_product(zero, x) == list(x)
    inv = group_product(x, group_inverse(x)) == zero and group_product(group_inverse(x), x) == zero
    alt = _group_product_reading_i1(x, exp_point(v, w, n, t)) == flow_by_integration(x, v, w, t)
    parts = [
        Part(
            "group law",
            "x.y = exp(A y_1) x + y is a group operation on R^n (associative, identity 0, inverses)",
            "holds" if assoc and ident and inv else "fails",
            "exact",
            "continuum",
            numbers={"associative": assoc, "identity": ident, "inverse": inv},
        ),
        Part(
            "underlies (6)",
            "it is the group operation that the vector fields of (6) underlie: x . e^{t(X1 v + X2 w)}(0) "
            "is the flow of (6) from x",
            "holds" if flow_ok else "fails",
            "exact",
            "continuum",
            numbers={"flow_is_group_translate": flow_ok},
        ),
    ]
    return _outcome(
        method="identities in QQ[x, y, z, v, w, t] (sympy ring): associativity, identity 0, inverse "
        "-exp(-A x_1) x, and x . exp_point(v, w, t) = flow of (6) integrated term by term",
        sizes={"n": n},
        evidence={
            "summary": f"group axioms {'hold' if assoc and ident and inv else 'FAIL'}; exponential = ODE flow: "
            f"{flow_ok}; reading a_{{i+1,i}} for i >= 1 gives the ODE flow: {alt}",
            "parts": [p.to_json() for p in parts],
            "associative": assoc,
            "identity": ident,
            "inverse": inv,
            "flow_is_group_translate": flow_ok,
            "reading_i_ge_1_matches_flow": alt,
        },
    )


def _decide_a_16_left_invariance(ctx: Context) -> dict:
    """X1, X2 are left-invariant for (A.16): dL_sigma(tau) X(tau) = X(sigma tau)."""
    n = ctx.n
    R, sig, tau, _, _, _, _ = _state_ring(n)
    prod = group_product(sig, tau)

    def X1(p):
        return [R.one, R.zero] + [p[k - 1] for k in range(2, n)]

    def X2(p):
        return [R.zero, R.one] + [R.zero] * (n - 2)

    results = {}
    for name, X in (("X1", X1), ("X2", X2)):
        Xt = X(tau)
        push = [sum((prod[i].diff(tau[j]) * Xt[j] for j in range(n)), R.zero) for i in range(n)]
        results[name] = push == X(prod)
    # right invariance, for contrast: dR_sigma(tau) X(tau) = X(tau sigma)?
    prod_r = group_product(tau, sig)
    Xt = X1(tau)
    push_r = [sum((prod_r[i].diff(tau[j]) * Xt[j] for j in range(n)), R.zero) for i in range(n)]
    right = push_r == X1(prod_r)
    parts = [
        Part(
            name,
            f"{name} is left-invariant: dL_sigma(tau) {name}(tau) = {name}(sigma tau)",
            "holds" if r else "fails",
            "exact",
            "continuum",
        )
        for name, r in results.items()
    ]
    return _outcome(
        method="Jacobian of tau -> sigma . tau in QQ[sigma, tau] applied to X(tau), compared with X(sigma . tau)",
        sizes={"n": n},
        evidence={
            "summary": f"X1 left-invariant: {results['X1']}, X2 left-invariant: {results['X2']} "
            f"(X1 right-invariant: {right})",
            **results,
            "X1_right_invariant": right,
            "parts": [p.to_json() for p in parts],
        },
    )


def _decide_a_17(ctx: Context) -> dict:
    """s(nu) = x0 e^{Y1}(0) ... e^{YNc}(0); with x0 = 0 WLOG, s = x(1) ... x(Nc)."""
    n = ctx.n
    rng = ctx.rng("A.17")
    ring_ncs = [Nc for Nc in range(1, n + 1) if Nc <= 3]
    ok = True
    names = [f"x{k}" for k in range(1, n + 1)]
    for Nc in ring_ncs:
        R, *g = ring(",".join(names + [f"v{j}" for j in range(Nc)] + [f"w{j}" for j in range(Nc)]), QQ)
        x0, vs, ws = g[:n], g[n : n + Nc], g[n + Nc :]
        state = list(x0)
        for a, b in zip(vs, ws):
            state = flow_by_integration(state, a, b)
        prod = list(x0)
        for a, b in zip(vs, ws):
            prod = group_product(prod, exp_point(a, b, n))
        zero_start = endpoint(list(vs), list(ws), n=n)
        ok &= state == prod == endpoint(list(vs), list(ws), x0=list(x0)) and group_product(list(x0), zero_start) == prod
    pts = 0
    for Nc in range(1, n + 1):
        for _ in range(POINTS):
            x0, vs, ws = _rand(rng, n), _rand(rng, Nc), _rand(rng, Nc)
            state = x0
            for a, b in zip(vs, ws):
                state = flow_by_integration(state, a, b)
            ok &= state == endpoint(vs, ws, x0=x0) == group_product(x0, endpoint(vs, ws, n=n))
            pts += 1
    return _outcome(
        status=_verdict(ok),
        strength=_strength(ok, True),
        method=f"composition of the ODE flows of (6) (integrated term by term) versus the group product: identity in "
        f"QQ[x0, v, w] for Nc = {ring_ncs}, exact at {pts} random integer points for Nc = 1..{n} "
        f"({_sz(n)}: each coordinate has degree <= n in (x0, v, w))",
        sizes={"n": n, "Nc_ring": ring_ncs, "Nc_points": list(range(1, n + 1))},
        evidence={"summary": f"flows compose to x0 . x(1) ... x(Nc) and s_x0 = x0 . s_0: {ok}", "points": pts},
    )


def _decide_a_18(ctx: Context) -> dict:
    """x(j) = (v_j, w_j, v_j w_j/2, ..., v_j^{n-2} w_j/(n-1)!)."""
    n = ctx.n
    R, v, w = ring("v,w", QQ)
    printed = [v, w] + [v ** (k - 2) * w * Fraction(1, factorial(k - 1)) for k in range(3, n + 1)]
    derived = flow_by_integration([R.zero] * n, v, w)
    ok = derived == printed == exp_point(v, w, n)
    return _outcome(
        status=_verdict(ok),
        strength="exact",
        method="flow of (6) from 0 integrated term by term in QQ[v, w], compared with the printed vector",
        sizes={"n": n},
        evidence={"summary": f"printed x(j) equals the exact flow from 0: {ok}"},
    )


# --------------------------------------------------------------------------- (A.19)-(A.23)


def _ring_or_points(ctx, claim_id, ring_test, point_test, extend=False):
    """Run ``ring_test(Nc)`` where :func:`_use_ring` and ``point_test(Nc, rng)`` beyond; collect results."""
    rng = ctx.rng(claim_id)
    ring_ok, pts_ok, ring_ncs, pts_ncs, fails = True, True, [], [], []
    for Nc in _nc_list(ctx, extend):
        ctx.progress(f"{claim_id}: Nc = {Nc}")
        if _use_ring(ctx.n, Nc):
            r = ring_test(Nc)
            ring_ncs.append(Nc)
            ring_ok &= r
        else:
            r = all(point_test(Nc, rng) for _ in range(POINTS))
            pts_ncs.append(Nc)
            pts_ok &= r
        if not r:
            fails.append(Nc)
    return ring_ok and pts_ok, ring_ncs, pts_ncs, fails


def _method(ring_ncs, pts_ncs, what, d):
    parts = []
    if ring_ncs:
        parts.append(f"{what} as polynomials over QQ (sympy ring) for Nc = {ring_ncs}")
    if pts_ncs:
        parts.append(f"exact at {POINTS} random integer points per size for Nc = {pts_ncs} ({_sz(d)})")
    return "; ".join(parts)


def _decide_a_19(ctx: Context) -> dict:
    """s = [[1^T, 0], [0, 1^T], [0, B]] nu."""
    n = ctx.n

    def ring_test(Nc):
        C, B, _, _, _, _ = _derived(n, Nc)
        s = ap.endpoint_polys(n, Nc, C)[1]
        lin = all(s[i + 2] == sum((B[i][j] * C.w[j] for j in range(Nc)), C.zero) for i in range(n - 2))
        free = all(b.diff(wj) == 0 for row in B for b in row for wj in C.w)
        return s[0] == sum(C.v, C.zero) and s[1] == sum(C.w, C.zero) and lin and free

    def point_test(Nc, rng):
        vs, ws = _rand(rng, Nc), _rand(rng, Nc)
        s = ap.endpoint_at(n, vs, ws)
        B = ap.B_at(n, vs)
        return (
            s[0] == sum(vs)
            and s[1] == sum(ws)
            and all(s[i + 2] == sum(B[i][j] * ws[j] for j in range(Nc)) for i in range(n - 2))
        )

    ok, rn, pn, fails = _ring_or_points(ctx, "A.19", ring_test, point_test)
    return _outcome(
        status=_verdict(ok),
        strength=_strength(ok, pn),
        method=_method(rn, pn, "s_1, s_2, linearity in w and B = ds/dw", n),
        sizes={"n": n, "Nc": rn + pn},
        evidence={
            "summary": f"first rows sum v and w, s_3..s_n = B(v) w: {ok}"
            + (f"; fails for Nc = {fails}" if fails else "")
        },
    )


def _decide_a_20(ctx: Context) -> dict:
    """b_{i,Nc} = v_Nc^i/(i+1)!, b_{i,j} = sum_r (sum_{q>j} v_q)^{i-r} v_j^r/((i-r)!(r+1)!)."""
    n = ctx.n

    def ring_test(Nc):
        C, B, _, _, _, _ = _derived(n, Nc)
        return B == ap.B_printed(n, Nc, C)

    def point_test(Nc, rng):
        vs = _rand(rng, Nc)
        return ap.B_at(n, vs) == ap.B_printed(n, Nc, ControlPoint(Nc, tuple(vs)))

    ok, rn, pn, fails = _ring_or_points(ctx, "A.20", ring_test, point_test)
    return _outcome(
        status=_verdict(ok),
        strength=_strength(ok, pn),
        method=_method(rn, pn, "B derived from the group product (coefficients of w) versus printed B", n - 2),
        sizes={"n": n, "Nc": rn + pn},
        evidence={"summary": f"printed B equals the derived B: {ok}" + (f"; fails for Nc = {fails}" if fails else "")},
    )


def _decide_a_21(ctx: Context) -> dict:
    """If s_1 = s_2 = 0: (s_3, ..., s_n) = Bbar(nu) wbar."""
    n = ctx.n

    def ring_test(Nc):
        C, B, Bbar, sbar, _, _ = _derived(n, Nc)
        zero12 = sbar[0] == 0 and sbar[1] == 0
        lin = all(sbar[i + 2] == sum((Bbar[i][j] * C.w[j] for j in range(Nc - 1)), C.zero) for i in range(n - 2))
        no_last = all(p.diff(C.v[-1]) == 0 and p.diff(C.w[-1]) == 0 for p in sbar)
        # Bbar is the column difference of B at v_Nc = -S_{Nc-1}
        diff = all(
            Bbar[i][j] == ap.eliminate_s1_s2(B[i][j] - B[i][Nc - 1], C) for i in range(n - 2) for j in range(Nc - 1)
        )
        return zero12 and lin and no_last and diff

    def point_test(Nc, rng):
        vb, wb = _rand(rng, Nc - 1), _rand(rng, Nc - 1)
        vs = ap.close_chain(vb)
        ws = wb + [-sum(wb)]
        s = ap.endpoint_at(n, vs, ws)
        Bb = ap.Bbar_at(n, vb)
        return (
            s[0] == 0
            and s[1] == 0
            and all(s[i + 2] == sum(Bb[i][j] * wb[j] for j in range(Nc - 1)) for i in range(n - 2))
        )

    ok, rn, pn, fails = _ring_or_points(ctx, "A.21", ring_test, point_test)
    return _outcome(
        status=_verdict(ok),
        strength=_strength(ok, pn),
        method=_method(rn, pn, "elimination by substitution in the endpoint polynomials; linearity in wbar", n),
        sizes={"n": n, "Nc": rn + pn},
        evidence={
            "summary": f"after the elimination s_1 = s_2 = 0 and s_3..s_n = Bbar wbar: {ok}"
            + (f"; fails for Nc = {fails}" if fails else "")
        },
    )


def _decide_a_22(ctx: Context) -> dict:
    """bbar_{i,j} = (-1)^{i+1}/(i+1)! [S_{Nc-1}^i - sum_q C(i+1,q) v_j^{i-q} S_{j-1}^q]."""
    n = ctx.n
    res = {}
    for sign in (-1, 1):

        def ring_test(Nc, sign=sign):
            C, _, Bbar, _, _, _ = _derived(n, Nc)
            return Bbar == ap.Bbar_printed(n, Nc, C, sign)

        def point_test(Nc, rng, sign=sign):
            vb = _rand(rng, Nc - 1)
            return ap.Bbar_at(n, vb) == ap.Bbar_printed(n, Nc, ControlPoint(Nc, tuple(ap.close_chain(vb))), sign)

        res[sign] = _ring_or_points(ctx, f"A.22{sign}", ring_test, point_test)
    ok_minus, rn, pn, fails = res[-1]
    ok_plus = res[1][0]
    cex = None
    if not ok_plus:
        for Nc in range(3, n + 1):
            vb = [Fraction(k + 1) for k in range(Nc - 1)]
            Cp = ControlPoint(Nc, tuple(ap.close_chain(vb)))
            a, b = ap.Bbar_printed(n, Nc, Cp, 1), ap.Bbar_at(n, vb)
            if a != b:
                i, j = next((i, j) for i in range(n - 2) for j in range(Nc - 1) if a[i][j] != b[i][j])
                cex = {
                    "Nc": Nc,
                    "v": [_q(x) for x in Cp.v],
                    "entry": [i + 1, j + 1],
                    "plus_reading": _q(a[i][j]),
                    "derived": _q(b[i][j]),
                }
                break
    return _outcome(
        status=_verdict(ok_minus),
        strength=_strength(ok_minus, pn),
        method=_method(
            rn, pn, "Bbar derived (elimination in the endpoint polynomials) versus printed, each sign", n - 2
        ),
        sizes={"n": n, "Nc": rn + pn},
        evidence={
            "summary": f"minus reading holds: {ok_minus}; plus reading holds: {ok_plus}"
            + (
                f" (counterexample Nc={cex['Nc']}, v={cex['v']}, entry {cex['entry']}: {cex['plus_reading']} vs "
                f"{cex['derived']})"
                if cex
                else ""
            ),
            "minus_reading": ok_minus,
            "plus_reading": ok_plus,
            "plus_counterexample": cex,
        },
    )


def _decide_a_22_sum(ctx: Context) -> dict:
    """sum_{j=1}^{Nc-1} v_j bbar_{i,j} = 0 for all i."""
    n = ctx.n
    ncs = _nc_list(ctx, extend=True)
    ok = True
    rng = ctx.rng("A.22-sum")
    ring_ncs, pts_ncs = [], []
    for Nc in ncs:
        rows = max(n, Nc + 1)
        if _use_ring(rows, Nc):
            C = control_ring(Nc)
            Bp = ap.Bbar_printed(rows, Nc, C, -1)
            ok &= all(sum((C.v[j] * Bp[i][j] for j in range(Nc - 1)), C.zero) == 0 for i in range(rows - 2))
            ring_ncs.append(Nc)
            if Nc <= n:
                ok &= all(r == 0 for r in _derived(n, Nc)[5])
        else:
            for _ in range(POINTS):
                vb = _rand(rng, Nc - 1)
                Bp = ap.Bbar_printed(rows, Nc, ControlPoint(Nc, tuple(ap.close_chain(vb))), -1)
                ok &= all(sum(vb[j] * Bp[i][j] for j in range(Nc - 1)) == 0 for i in range(rows - 2))
                # and the derived Bbar at the same point
                Bd = ap.Bbar_at(rows, vb)
                ok &= all(sum(vb[j] * Bd[i][j] for j in range(Nc - 1)) == 0 for i in range(rows - 2))
            pts_ncs.append(Nc)
    return _outcome(
        status=_verdict(ok),
        strength=_strength(ok, pts_ncs),
        method=f"identity in QQ[v] (sympy ring) for Nc = {ring_ncs}, where for Nc <= n also the derived residual of "
        "the "
        f"lambda change is 0"
        + (
            f"; printed and derived Bbar exact at {POINTS} random points for Nc = {pts_ncs} "
            f"({_sz(max(n, max(pts_ncs) + 1) - 1)})"
            if pts_ncs
            else ""
        ),
        sizes={"n": n, "Nc": ncs},
        evidence={"summary": f"sum_j v_j bbar_ij = 0 identically (it telescopes: S_j^(i+1) - S_(j-1)^(i+1)): {ok}"},
    )


def _decide_a_23(ctx: Context) -> dict:
    """(s_3..s_n) = D lambda, D the first Nc-2 columns of Bbar, lambda_j = w_j - v_j w_{Nc-1}/v_{Nc-1}."""
    n = ctx.n

    def ring_test(Nc):
        C, _, Bbar, _, D, residual = _derived(n, Nc)
        return all(r == 0 for r in residual) and all(D[i] == Bbar[i][: Nc - 2] for i in range(n - 2))

    def point_test(Nc, rng):
        vb, wb = _rand(rng, Nc - 1), _rand(rng, Nc - 1)
        vs = ap.close_chain(vb)
        s = ap.endpoint_at(n, vs, wb + [-sum(wb)])
        lam = ap.lambdas(vs, wb)
        D = ap.D_at(n, vb)
        return all(s[i + 2] == sum(D[i][j] * lam[j] for j in range(Nc - 2)) for i in range(n - 2))

    ok, rn, pn, fails = _ring_or_points(ctx, "A.23", ring_test, point_test)
    return _outcome(
        status=_verdict(ok),
        strength=_strength(ok, pn),
        method=_method(rn, pn, "the substitution done in the ring on v_{Nc-1} s (w_{Nc-1} must drop out)", n),
        sizes={"n": n, "Nc": rn + pn},
        evidence={
            "summary": f"w_(Nc-1) drops out and the lambda coefficients are the first Nc-2 columns of Bbar: {ok}"
        },
    )


# --------------------------------------------------------------------------- the constraint set


def _constraint_samples(ctx, claim_id, n, Nc, k=POINTS, small=False):
    """Exact points of s_1 = ... = s_{Nc-1} = 0: (vbar, v, w, s, lambda, D at v).

    ``small``: coordinates in [-9, 9] (readable counterexamples) instead of [-2^31, 2^31].
    """
    rng = ctx.rng(f"{claim_id}:{Nc}:{'small' if small else 'big'}")
    out = []
    tries = 0
    while len(out) < k:
        tries += 1
        if tries > 100 * k:
            raise ArithmeticError("could not draw non-degenerate points of the constraint set")
        vb = _generic_vbar(rng, Nc, 9 if small else BOUND)
        a, b = (Fraction(rng.randint(1, 3)), Fraction(rng.randint(1, 3))) if small else _rand(rng, 2)
        vs, ws = ap.constraint_point(vb, a, b)
        s = ap.endpoint_at(n, vs, ws)
        if any(s[i] != 0 for i in range(Nc - 1)):
            raise ArithmeticError("constraint point is not on s_1 = ... = s_{Nc-1} = 0")
        if n >= Nc and s[Nc - 1] == 0:
            continue  # w in the span of v (or lambda_1 = 0): s = 0 there, such a sample proves nothing
        out.append((vb, vs, ws, s, ap.lambdas(vs, ws), ap.D_at(n, vb)))
    return out


def _constraint_degree(Nc, q):
    """Conservative degree bound of the cleared identities on the polynomial parametrisation of the constraint set."""
    return (Nc + q) * Nc + Nc * Nc


def _det_degree(pairs, which="F"):
    """Degree bound in v of det F_{Nc+q} - P det F_Nc (or det E) over the listed (Nc, q)."""
    if not pairs:
        return 0
    if which == "E":
        return max((Nc - 3) * (Nc - 2) // 2 for Nc, _ in pairs)
    return max((Nc - 3) * (Nc - 2) // 2 + Nc + 2 * q - 2 for Nc, q in pairs)


def _nc_q_pairs(ctx):
    return [(Nc, q) for Nc, qs in _sizes(ctx) for q in qs]


def _decide_a_24(ctx: Context) -> dict:
    """On s_i = 0 (i <= Nc-1): (0, s_Nc, ..., s_n) = [[C, E], [bbar_{k,1}, R_k]] lambda."""
    n = ctx.n
    results = {"s-index": True, "row-index": True}
    cex = None
    for Nc in range(3, n + 1):
        for _vb, vs, ws, s, lam, D in _constraint_samples(ctx, "A.24", n, Nc, small=True) + _constraint_samples(
            ctx, "A.24", n, Nc
        ):
            for reading in results:
                Cb, Eb, _, _ = ap.partition(D, Nc, Nc, reading)
                ok = Cb is not None and all(
                    Cb[r] * lam[0] + sum(Eb[r][c] * lam[c + 1] for c in range(Nc - 3)) == 0 for r in range(Nc - 3)
                )
                for k in range(Nc, n + 1):
                    _, _, b, Rk = ap.partition(D, Nc, k, reading)
                    good = b is not None and s[k - 1] == b * lam[0] + sum(Rk[c] * lam[c + 1] for c in range(Nc - 3))
                    if not good and reading == "row-index" and cex is None:
                        cex = {
                            "Nc": Nc,
                            "k": k,
                            "v": [_q(x) for x in vs],
                            "w": [_q(x) for x in ws],
                            "s_k": _q(s[k - 1]),
                            "row_index_reading": None
                            if b is None
                            else _q(b * lam[0] + sum(Rk[c] * lam[c + 1] for c in range(Nc - 3))),
                        }
                    ok &= good
                results[reading] &= ok
    shapes_ok = all(len(ap.E_matrix([[0] * (Nc - 2)] * (n - 2), Nc)) == Nc - 3 for Nc in range(3, n + 1))
    ok = results["s-index"] and shapes_ok
    return _outcome(
        status=_verdict(ok),
        strength=_strength(ok, True),
        method=f"exact points of the constraint set (v random integers, w = alpha v + beta K(v), K a polynomial kernel "
        f"vector): s from the group product versus the blocks of D at v; {POINTS} points in [-9, 9] and {POINTS} "
        f"in [-2^31, 2^31] per Nc ({_sz(max(_constraint_degree(Nc, n - Nc) for Nc in range(3, n + 1)))}); "
        f"decided in the ring by (A.23), which gives s = D lambda identically",
        sizes={"n": n, "Nc": list(range(3, n + 1)), "k": f"Nc..{n}"},
        evidence={
            "summary": f"s-index reading holds: {results['s-index']}; row-index reading holds: {results['row-index']}"
            + (
                f" (counterexample Nc={cex['Nc']}, k={cex['k']}: s_k = {cex['s_k']}, row-index reading gives "
                f"{cex['row_index_reading']})"
                if cex
                else ""
            ),
            "readings": results,
            "row_index_counterexample": cex,
            "blocks": "C: (Nc-3) x 1, E: (Nc-3) x (Nc-3), R_k: 1 x (Nc-3); rows of [C E] give s_3..s_{Nc-1}",
        },
    )


def _decide_a_25(ctx: Context) -> dict:
    """s_{Nc+q} = (bbar_{Nc+q,1} - R_{Nc+q} E^{-1} C) lambda_1."""
    n = ctx.n
    ok = True
    pairs = _nc_q_pairs(ctx)
    for Nc, qs in _sizes(ctx):
        for _vb, _vs, _ws, s, lam, D in _constraint_samples(ctx, "A.25", n, Nc):
            Cb, Eb, _, _ = ap.partition(D, Nc, Nc)
            y = _solve(Eb, Cb)
            for q in qs:
                _, _, b, Rk = ap.partition(D, Nc, Nc + q)
                ok &= s[Nc + q - 1] == (b - sum(Rk[c] * y[c] for c in range(Nc - 3))) * lam[0]
    d = max(_constraint_degree(Nc, q) for Nc, q in pairs)
    return _outcome(
        status=_verdict(ok),
        strength=_strength(ok, True),
        method=f"exact points of the constraint set, s from the group product; {_sz(d)}",
        sizes={"n": n, "Nc_q": pairs},
        evidence={
            "summary": f"Schur complement formula equals s_(Nc+q) at every constraint point: {ok}",
            "points_per_Nc": POINTS,
        },
    )


def _solve(E, c):
    from liealg.exact.polyring import solve_fraction

    return solve_fraction(E, c) if E else []


def _decide_a_26(ctx: Context) -> dict:
    """F_{Nc+q} = [[C, E], [bbar_{Nc+q,1}, R_{Nc+q}]]."""
    n = ctx.n
    ok = True
    for Nc, qs in _sizes(ctx):
        Dfake = [[(i, j) for j in range(Nc - 2)] for i in range(n - 2)]
        for q in qs:
            F = ap.F_matrix(Dfake, Nc, q)
            Cb, Eb, b, Rk = ap.partition(Dfake, Nc, Nc + q)
            ok &= len(F) == Nc - 2 and all(len(r) == Nc - 2 for r in F)
            ok &= F == [[Cb[r]] + Eb[r] for r in range(Nc - 3)] + [[b] + Rk]
    return _outcome(
        status=_verdict(ok),
        strength="exact",
        method="block structure of the engine's F (liealg.chained.appendix.F_matrix) against the partition (A.24)",
        sizes={"n": n, "Nc_q": _nc_q_pairs(ctx)},
        evidence={"summary": f"F is square of size Nc-2 with the blocks of (A.24): {ok}"},
    )


def _decide_a_27(ctx: Context) -> dict:
    """s_{Nc+q} = det F_{Nc+q} / ((-1)^{Nc-3} det E) lambda_1."""
    n = ctx.n
    ok, ok_nosign, routes, schur = True, True, True, True
    ring_pairs = []
    for Nc, qs in _sizes(ctx):
        samples = _constraint_samples(ctx, "A.27", n, Nc)
        for q in qs:
            for _vb, _vs, _ws, s, lam, D in samples:
                dF = det_fraction(ap.F_matrix(D, Nc, q))
                dE = det_fraction(ap.E_matrix(D, Nc)) if Nc > 3 else Fraction(1)
                ok &= s[Nc + q - 1] * (-1) ** (Nc - 3) * dE == dF * lam[0]
                ok_nosign &= s[Nc + q - 1] * dE == dF * lam[0]
            if _use_ring(n, Nc):
                routes &= _det(n, Nc, "F", q)[1] and _det(n, Nc, "E")[1]
                C, _, _, _, D, _ = _derived(n, Nc)
                schur &= ap.schur_numerator(D, Nc, q, C.one) == _det(n, Nc, "F", q)[0] * (-1) ** (Nc - 3)
                ring_pairs.append((Nc, q))
    d = max(_constraint_degree(Nc, q) for Nc, q in _nc_q_pairs(ctx))
    return _outcome(
        status=_verdict(ok and routes and schur),
        strength=_strength(ok and routes and schur, True),
        method=f"exact points of the constraint set, s from the group product, determinants of the derived rational "
        f"matrices; {_sz(d)}; in QQ[v] for (Nc, q) = {ring_pairs}: det E bbar - R adj(E) C (cofactors) = "
        f"(-1)^(Nc-3) det F, det F and det E each by two routes (Bareiss in sympy, Berkowitz in flint)",
        sizes={"n": n, "Nc_q": _nc_q_pairs(ctx)},
        evidence={
            "summary": f"(A.27) holds at every constraint point: {ok}; Schur identity in the ring: {schur}; "
            f"determinant routes agree: {routes}; "
            f"without the sign (-1)^(Nc-3) it would hold: {ok_nosign}",
            "routes_agree": routes,
            "schur_identity_ring": schur,
            "without_sign": ok_nosign,
        },
    )


# --------------------------------------------------------------------------- (A.28)-(A.33)


def _det_at(D, Nc, q):
    return det_fraction(ap.F_matrix(D, Nc, q))


def _decide_a_28(ctx: Context) -> dict:
    """F = L U; U_ii as printed."""
    n = ctx.n

    def compare(mins, Up):
        acc, good = None, True
        for m, u in zip(mins, Up):
            acc = u if acc is None else acc * u
            good &= m == acc
        return good and len(mins) == len(Up)

    rng = ctx.rng("A.28")
    ok, rn, pn = True, [], []
    for Nc, qs in _sizes(ctx):
        ctx.progress(f"A.28: Nc = {Nc}")
        for q in qs:
            if _use_ring(n, Nc):
                C, _, _, _, D, _ = _derived(n, Nc)
                ok &= compare(ap.leading_minors(ap.F_matrix(D, Nc, q)), ap.U_printed(Nc, q, C))
                rn.append((Nc, q))
            else:
                for vb, D in _point_samples(rng, n, Nc):  # the same POINTS points for every q of this Nc
                    F = ap.F_matrix(D, Nc, q)
                    mins = [det_fraction([r[:k] for r in F[:k]]) for k in range(1, Nc - 1)]
                    ok &= compare(mins, ap.U_printed(Nc, q, ControlPoint(Nc, tuple(ap.close_chain(vb)))))
                pn.append((Nc, q))
    return _outcome(
        status=_verdict(ok),
        strength=_strength(ok, pn),
        method=(
            f"leading principal minors by fraction-free elimination (Bareiss) over QQ[v] for (Nc, q) = {rn}"
            if rn
            else ""
        )
        + (f"; exact at {POINTS} random points for (Nc, q) = {pn} ({_sz(_det_degree(pn))})" if pn else ""),
        sizes={"n": n, "Nc_q": rn + pn},
        evidence={"summary": f"every leading principal minor of F equals the product of the printed U_ii: {ok}"},
    )


def _decide_a_29(ctx: Context) -> dict:
    """P_{Nc,q} as the multinomial sum; P_{Nc,0} = 1."""
    n = ctx.n
    rng = ctx.rng("A.29")
    ok, rn, pn, p0 = True, [], [], True
    for Nc, qs in _sizes(ctx):
        for q in qs:
            if _use_ring(n, Nc):
                C, _, _, _, D, _ = _derived(n, Nc)
                dq, d0 = _det(n, Nc, "F", q)[0], _det(n, Nc, "F", 0)[0]
                quo, rem = dq.div(d0)
                ok &= not rem and quo == ap.P_printed(Nc, q, C)
                rn.append((Nc, q))
            else:
                for vb, D in _point_samples(rng, n, Nc):  # the same POINTS points for every q of this Nc
                    ok &= _det_at(D, Nc, q) == ap.P_printed(
                        Nc, q, ControlPoint(Nc, tuple(ap.close_chain(vb)))
                    ) * _det_at(D, Nc, 0)
                pn.append((Nc, q))
    for Nc in _nc_list(ctx, extend=True):
        p0 &= ap.P_printed(Nc, 0, control_ring(Nc)) == 1
    return _outcome(
        scope="continuum",
        method=(
            f"exact division det F_(Nc+q) / det F_Nc in QQ[v] compared with the printed sum for (Nc, q) = {rn}"
            if rn
            else ""
        )
        + (
            f"; det F_(Nc+q) = P det F_Nc exactly at {POINTS} random points for (Nc, q) = {pn} ({_sz(_det_degree(pn))})"
            if pn
            else ""
        ),
        sizes={"n": n, "Nc_q": rn + pn},
        evidence={
            "summary": f"printed P equals det F_(Nc+q)/det F_Nc: {ok}; P_(Nc,0) = 1: {p0}",
            "parts": [
                Part(
                    "formula",
                    "P_{Nc,q} as printed is the factor of U_{Nc-2,Nc-2} (= det F_{Nc+q}/det F_Nc)",
                    "holds" if ok else "fails",
                    _strength(ok, pn),
                    "continuum",
                ).to_json(),
                Part(
                    "P_{Nc,0} = 1",
                    "P_{Nc,0} = 1",
                    "holds" if p0 else "fails",
                    "exact",
                    "continuum",
                    numbers={"Nc": _nc_list(ctx, extend=True)},
                ).to_json(),
            ],
        },
    )


def _decide_p_closed_form(ctx: Context) -> dict:
    """P_{Nc,q} = (-1)^q (Nc-1)!/(Nc+q-1)! h_q(S_1, ..., S_{Nc-1})."""
    n = ctx.n
    ok_printed = True
    pairs, ring_pairs, pts_pairs = [], [], []
    rng = ctx.rng("P-closed-form")
    for Nc in _nc_list(ctx, extend=True):
        C = control_ring(Nc)
        for q in range(0, max(n - Nc, 1) + 1):
            if comb(q + Nc - 2, Nc - 2) <= P_RING_TERMS:  # monomials of degree q in v_1..v_{Nc-1}
                ok_printed &= ap.P_printed(Nc, q, C) == ap.P_closed_form_poly(Nc, q, C)
                ring_pairs.append((Nc, q))
            else:
                for _ in range(POINTS):
                    Cp = ControlPoint(Nc, tuple(ap.close_chain(_rand(rng, Nc - 1))))
                    ok_printed &= ap.P_printed(Nc, q, Cp) == ap.P_closed_form_poly(Nc, q, Cp)
                pts_pairs.append((Nc, q))
            pairs.append((Nc, q))
    # against the derived P (through A.29's derivation) for the ring sizes
    ok_derived = True
    ring_ncs = []
    for Nc, qs in _sizes(ctx):
        if _use_ring(n, Nc):
            ring_ncs.append(Nc)
            C = _derived(n, Nc)[0]
            for q in qs:
                quo, rem = _det(n, Nc, "F", q)[0].div(_det(n, Nc, "F", 0)[0])
                ok_derived &= not rem and quo == ap.P_closed_form_poly(Nc, q, C)
    ok = ok_printed and ok_derived
    return _outcome(
        status=_verdict(ok),
        strength=_strength(ok, pts_pairs),
        method=f"identity in QQ[v] (sympy ring) with the printed multinomial sum for (Nc, q) = {ring_pairs}"
        + (f", exact at {POINTS} random integer points for (Nc, q) = {pts_pairs} ({_sz(n)})" if pts_pairs else "")
        + f"; and with det F_(Nc+q)/det F_Nc for Nc = {ring_ncs}",
        sizes={"n": n, "Nc_q": pairs},
        evidence={
            "summary": f"closed form equals printed (A.29): {ok_printed}; equals derived ratio: {ok_derived}",
            "formula": "P_{Nc,q} = (-1)^q (Nc-1)!/(Nc+q-1)! h_q(S_1,...,S_{Nc-1})",
        },
    )


def _det_route_check(ctx, claim_id, which, printed):
    n = ctx.n
    rng = ctx.rng(claim_id)
    ok, routes, rn, pn = True, True, [], []
    for Nc, qs in _sizes(ctx, extend=(which == "E")):
        if which == "E" and Nc == 3:
            continue
        nn = Nc if which == "E" else (n if Nc <= n else Nc)  # E does not depend on n: derive it at n = Nc
        for q in qs if which == "F" else [0]:
            ctx.progress(f"{claim_id}: Nc = {Nc}, q = {q}")
            if _use_ring(nn, Nc):
                d, agree = _det(nn, Nc, which, q)
                routes &= agree
                ok &= d == printed(Nc, q, _derived(nn, Nc)[0])
                rn.append((Nc, q))
            else:
                for vb, D in _point_samples(rng, nn, Nc):  # the same POINTS points for every q of this Nc
                    M = ap.F_matrix(D, Nc, q) if which == "F" else ap.E_matrix(D, Nc)
                    d = det_fraction(M)
                    routes &= d == berkowitz_det(M, Fraction(0), Fraction(1))
                    ok &= d == printed(Nc, q, ControlPoint(Nc, tuple(ap.close_chain(vb))))
                pn.append((Nc, q))
    return ok, routes, rn, pn


def _decide_a_30(ctx: Context) -> dict:
    """det F_{Nc+q} as printed."""
    ok, routes, rn, pn = _det_route_check(ctx, "A.30", "F", lambda Nc, q, C: ap.det_F_printed(Nc, q, C))
    n = ctx.n
    return _outcome(
        status=_verdict(ok and routes),
        strength=_strength(ok and routes, pn),
        method=(
            f"det F expanded over QQ[v] by Bareiss (sympy) and Berkowitz (flint), compared for (Nc, q) = {rn}"
            if rn
            else ""
        )
        + (
            f"; exact at {POINTS} random points for (Nc, q) = {pn}, det by Gaussian elimination and by Berkowitz "
            f"over Fractions ({_sz(_det_degree(pn))})"
            if pn
            else ""
        ),
        sizes={"n": n, "Nc_q": rn + pn},
        evidence={
            "summary": f"printed det F equals the derived determinant: {ok}; two routes agree: {routes}",
            "routes_agree": routes,
        },
    )


def _decide_a_31(ctx: Context) -> dict:
    """det E as printed."""
    ok, routes, rn, pn = _det_route_check(ctx, "A.31", "E", lambda Nc, q, C: ap.det_E_printed(Nc, C))
    n = ctx.n
    return _outcome(
        status=_verdict(ok and routes),
        strength=_strength(ok and routes, pn),
        method=(
            "det E expanded over QQ[v] by Bareiss (sympy) and Berkowitz (flint), compared for Nc = "
            f"{[a for a, _ in rn]}"
            if rn
            else ""
        )
        + (
            f"; exact at {POINTS} random points for Nc = {[a for a, _ in pn]}, det by Gaussian elimination and by "
            f"Berkowitz over Fractions ({_sz(_det_degree(pn, 'E'))})"
            if pn
            else ""
        ),
        sizes={"n": n, "Nc": [a for a, _ in rn + pn]},
        evidence={
            "summary": f"printed det E equals the derived determinant: {ok}; two routes agree: {routes}",
            "routes_agree": routes,
        },
    )


def _factor_flint(p, C):
    import flint

    ctx = flint.fmpq_mpoly_ctx.get(tuple(str(g) for g in C.ring.gens), "lex")
    const, facs = to_flint(p, ctx).factor()
    return const, sorted((str(f), e) for f, e in facs)


def _expected_factors(C, polys):
    import flint

    ctx = flint.fmpq_mpoly_ctx.get(tuple(str(g) for g in C.ring.gens), "lex")
    out = {}
    for p in polys:
        c, facs = to_flint(p, ctx).factor()
        for f, e in facs:
            out[str(f)] = out.get(str(f), 0) + e
    return sorted(out.items())


def _decide_dete_factored(ctx: Context) -> dict:
    """det E factors into interior sums of successive controls and the irreducible sum Q of (A.31)."""
    n = ctx.n
    ok, info = True, {}
    ncs = [Nc for Nc in _nc_list(ctx, extend=True) if 4 <= Nc and _use_ring(Nc, Nc)]
    for Nc in ncs:
        nn = Nc  # E (rows s_3..s_(Nc-1)) does not depend on n
        C = _derived(nn, Nc)[0]
        d = _det(nn, Nc, "E")[0]
        _, got = _factor_flint(d, C)
        interior = [C.run(j, j + i - 1) for i in range(2, Nc - 2) for j in range(2, Nc - i)]
        Q = ap.Q_sum(Nc, C)
        want = _expected_factors(C, interior + [Q])
        q_irreducible = len(_factor_flint(Q, C)[1]) == 1 and _factor_flint(Q, C)[1][0][1] == 1
        ok &= got == want and q_irreducible
        info[str(Nc)] = {"factors": len(got), "Q_irreducible": q_irreducible}
    # where det E's factor Q vanishes (E singular), is the top direction still reachable (Nc = n)?
    q_zero = {}
    for Nc in (4, 5):
        C = control_ring(Nc)
        Qp = ap.Q_sum(Nc, C)
        var = next((j for j in range(Nc - 1) if Qp.degree(C.v[j]) == 1), None)
        rng = ctx.rng(f"detE-factored:{Nc}")
        for _ in range(20):
            vb = [Fraction(rng.randint(-9, 9)) for _ in range(Nc - 1)]
            pt = {C.v[j]: vb[j] for j in range(Nc - 1) if j != var}
            pt[C.v[Nc - 1]] = Fraction(0)
            # Q is a1 v_var + a0 with v_Nc not involved: solve for v_var
            a1 = ap_eval(Qp.diff(C.v[var]), pt)
            if a1 == 0:
                continue
            a0 = ap_eval(Qp, {**pt, C.v[var]: Fraction(0)})
            vb[var] = -a0 / a1
            Cp = ControlPoint(Nc, tuple(ap.close_chain(vb)))
            if ap.Q_sum(Nc, Cp) != 0 or any(Cp.run(a, b) == 0 for a, b in ap.genericity_factors(Nc)):
                continue
            q_zero[str(Nc)] = {
                "v": [_q(x) for x in Cp.v],
                "det_E": _q(det_fraction(ap.E_matrix(ap.D_at(Nc, vb), Nc))),
                "top_direction_reachable": ap.top_direction_reachable(vb, Nc),
            }
            break
    ok_q = all(d["top_direction_reachable"] and d["det_E"] == "0" for d in q_zero.values()) and len(q_zero) == 2
    return _outcome(
        scope="continuum",
        method="complete factorisation over QQ of the derived det E (python-flint fmpq_mpoly.factor) compared with "
        "the predicted factors",
        sizes={"n": n, "Nc": ncs},
        evidence={
            "summary": f"det E factors as predicted, Q irreducible: {ok} (Nc = {ncs}); at rational points with Q = 0 "
            f"(Nc = n = 4, 5) E is singular yet the top direction s_n is reachable: {ok_q} -- det E != 0 is "
            "a condition of the proof's elimination, not of the problem",
            "per_Nc": info,
            "Q_zero_points": q_zero,
            "parts": [
                Part(
                    "factorisation",
                    "det E = c_E prod (S_b - S_a) Q_Nc, Q_Nc irreducible (complete factorisation)",
                    "holds" if ok else "fails",
                    "exact",
                    "continuum",
                    numbers={"per_Nc": info},
                ).to_json(),
                Part(
                    "E singular, s_n reached",
                    "at a rational point with Q_Nc = 0 (Nc = n = 4, 5) det E = 0 "
                    "and the top direction is reached (exact rank test)",
                    "holds" if ok_q else "fails",
                    "exact",
                    "instance",
                    numbers={"points": q_zero},
                ).to_json(),
            ],
        },
    )


def _rank_degree(n: int) -> int:
    """Degree bound of the minors of the rows (1, B_3..B_n) of :func:`liealg.chained.appendix.top_direction_reachable`:
    the row of ``s_k`` has degree ``k - 2`` in ``v``, so a minor has degree <= ``(n-1)(n-2)/2``."""
    return (n - 1) * (n - 2) // 2


def _decide_detf_factored(ctx: Context) -> dict:
    """det F_{Nc} factors into v_{Nc-1} and the sums of 2..Nc-2 successive controls; what they mean for Step 4."""
    n = ctx.n
    ok, info = True, {}
    ncs = [Nc for Nc in range(3, n + 1) if _use_ring(Nc, Nc)]
    for Nc in ncs:  # F_Nc (rows s_3..s_Nc) does not depend on n: derive it at n = Nc
        C = _derived(Nc, Nc)[0]
        _, got = _factor_flint(_det(Nc, Nc, "F", 0)[0], C)
        want = _expected_factors(C, [C.v[Nc - 2]] + [C.run(a, b) for a, b in ap.genericity_factors(Nc)])
        ok &= got == want
        info[str(Nc)] = len(got)
    parts = [
        Part(
            "factorisation",
            "det F_Nc = c_F v_{Nc-1} prod (S_b - S_a) over the non-neighbouring nodes (complete factorisation over QQ)",
            "holds" if ok else "fails",
            "exact",
            "continuum",
            numbers={"Nc": ncs, "factor_counts": info},
            summary=f"the factors of det F_Nc are as predicted for Nc = {ncs}: {ok}",
        )
    ]
    # Step 4 (Nc = n): which v make the top direction (0, ..., 0, s_n != 0) reachable?
    rng = ctx.rng("detF-factored")
    Nc = n
    step4 = {"on_factor_zero_set": {}, "other_sets": {}}
    if Nc >= 4:
        for a, b in ap.genericity_factors(Nc):
            seen = []
            for _ in range(POINTS):
                vb = _generic_vbar(rng, Nc)
                vb[b - 1] = -sum(vb[a - 1 : b - 1])  # make v_a + ... + v_b = 0: the other coordinates stay uniform
                seen.append(ap.top_direction_reachable(vb, n))
            step4["on_factor_zero_set"][f"v{a}+..+v{b}"] = not any(seen)
        bound = _sz(_rank_degree(n), POINTS, what="a rank drop of (1, B_3..B_n) on a factor's zero set, per factor")
        unreachable_ok = all(step4["on_factor_zero_set"].values())
        parts.append(
            Part(
                "unreachable on the zero sets",
                f"for Nc = n = {n} the top direction is unreachable wherever one of the sums "
                "of 2..Nc-2 successive controls among v_1..v_(Nc-1) vanishes (generic point of each zero set)",
                "holds" if unreachable_ok else "fails",
                "probabilistic" if unreachable_ok else "exact",
                "continuum",
                numbers={"per_factor": step4["on_factor_zero_set"], "points_per_factor": POINTS},
                summary=f"unreachable at {POINTS} random points of each of the {len(step4['on_factor_zero_set'])} "
                "zero sets "
                f"({bound})",
            )
        )
        vb = _generic_vbar(rng, Nc)
        for name, idx in (("v_1 = 0", 0), (f"v_{Nc - 1} = 0", Nc - 2)):
            w = list(vb)
            w[idx] = Fraction(0)
            step4["other_sets"][name] = {
                "v": [_q(x) for x in ap.close_chain(w)],
                "reachable": ap.top_direction_reachable(w, n),
            }
        w = list(vb)
        w[-1] = -sum(w[:-1])  # S_{Nc-1} = 0, i.e. v_Nc = 0
        step4["other_sets"][f"v_{Nc} = 0"] = {
            "v": [_q(x) for x in ap.close_chain(w)],
            "reachable": ap.top_direction_reachable(w, n),
        }
        step4["other_sets"]["generic"] = {
            "v": [_q(x) for x in ap.close_chain(vb)],
            "reachable": ap.top_direction_reachable(vb, n),
        }
        reach_ok = all(r["reachable"] for r in step4["other_sets"].values())
        parts.append(
            Part(
                "reachable elsewhere",
                f"for Nc = n = {n} the top direction is reached at points where only v_1, v_(Nc-1) or "
                "v_Nc vanishes (so these factors of det F and of the paper's condition do not matter), and at a "
                "generic point",
                "holds" if reach_ok else "fails",
                "exact",
                "instance",
                numbers={"points": step4["other_sets"]},
                summary="reachable (exact rank test at each point): "
                + ", ".join(f"{k}: {r['reachable']}" for k, r in step4["other_sets"].items()),
            )
        )
    return _outcome(
        scope="continuum",
        scope_words="an identity in v (every control sequence) and 'wherever one of the sums vanishes'",
        method=f"complete factorisation over QQ of the derived det F_Nc (flint) for Nc = {ncs}; Step 4 by exact rank "
        "tests "
        "(is the row of s_n outside the span of the rows of s_2..s_{n-1}?) at random integer controls on each factor's "
        "zero set (a rank drop at a random point has the Schwartz-Zippel probability of the evidence) and at points "
        "with v_1 = 0, v_{Nc-1} = 0, v_Nc = 0, for Nc = n",
        sizes={"n": n, "Nc": ncs, "step4_Nc": n},
        evidence={
            "summary": "; ".join(f"{p.name}: {p.status} ({p.summary})" for p in parts)
            + "; the paper's condition is neither necessary nor sufficient (claim A.32-numerator)",
            "parts": [p.to_json() for p in parts],
            "factor_counts": info,
            "step4": step4,
        },
    )


def _decide_a_32(ctx: Context) -> dict:
    """(A.32): s_{Nc+q} = (-1)^{Nc-1} v_{Nc-1} prod (S_i T_i) P lambda_1 / ((Nc-1)! sum [...])."""
    n = ctx.n
    res = {"sums": True, "products": True}
    cex = None
    ring_ok, ring_pairs = True, []
    for Nc, qs in _sizes(ctx):
        samples = _constraint_samples(ctx, "A.32", n, Nc, small=True) + _constraint_samples(ctx, "A.32", n, Nc)
        for q in qs:
            for _vb, vs, ws, s, lam, _D in samples:
                Cp = ControlPoint(Nc, tuple(vs), lam=tuple(lam))
                for reading in res:
                    num, den = ap.s_A32_printed(Nc, q, Cp, reading)
                    good = s[Nc + q - 1] * den == num
                    if not good and reading == "products" and cex is None:
                        cex = {
                            "Nc": Nc,
                            "q": q,
                            "v": [_q(x) for x in vs],
                            "w": [_q(x) for x in ws],
                            "s": _q(s[Nc + q - 1]),
                            "products_reading": _q(num / den),
                        }
                    res[reading] &= good
            if _use_ring(n, Nc):
                C = _derived(n, Nc)[0]
                num, den = ap.s_A32_printed(Nc, q, C, "sums")
                dF, dE = _det(n, Nc, "F", q)[0], _det(n, Nc, "E")[0]
                ring_ok &= dF * C.lam[0] * den == num * dE * (-1) ** (Nc - 3)
                ring_pairs.append((Nc, q))
    d = max(_constraint_degree(Nc, q) for Nc, q in _nc_q_pairs(ctx))
    ok = res["sums"] and ring_ok
    return _outcome(
        status=_verdict(ok),
        strength=_strength(ok, True),
        method=f"exact points of the constraint set, s from the group product ({_sz(d)}, plus {POINTS} points in [-9, "
        "9]); and in QQ[v, lambda] "
        f"det F lambda_1 * den = (-1)^(Nc-3) det E * num for (Nc, q) = {ring_pairs}",
        sizes={"n": n, "Nc_q": _nc_q_pairs(ctx)},
        evidence={
            "summary": f"'sums' reading holds: {res['sums']} (ring: {ring_ok}); 'products' reading holds: "
            f"{res['products']}"
            + (
                f" (counterexample Nc={cex['Nc']}, q={cex['q']}: s = {cex['s']}, products reading gives "
                f"{cex['products_reading']})"
                if cex
                else ""
            ),
            "readings": res,
            "products_counterexample": cex,
        },
    )


#: The readings of Step 4's "no sum of strictly less than Nc-2 successive controls v_i is null" that the
#: transcription allows: which controls count (v_Nc = -S_{Nc-1} among them or not) and whether a single
#: control is a "sum" (length 1) or only two and more are.
STEP4_READINGS = {
    "v_1..v_(Nc-1), lengths 1..Nc-3": (False, 1),
    "v_1..v_(Nc-1), lengths 2..Nc-3": (False, 2),
    "v_1..v_Nc, lengths 1..Nc-3": (True, 1),
    "v_1..v_Nc, lengths 2..Nc-3": (True, 2),
}


def _paper_condition(Cp, Nc, reading: str = "v_1..v_(Nc-1), lengths 1..Nc-3") -> bool:
    """Step 4 as printed, in one of :data:`STEP4_READINGS`: v_{Nc-1} != 0 and no sum of strictly less than
    Nc-2 successive controls is 0."""
    with_last, shortest = STEP4_READINGS[reading]
    top = Nc if with_last else Nc - 1
    sums = [Cp.run(a, b) for a in range(1, top + 1) for b in range(a, top + 1) if shortest <= b - a + 1 < Nc - 2]
    return Cp.v[Nc - 2] != 0 and all(x != 0 for x in sums)


def _numerator_factors(Nc, C):
    return [C.v[Nc - 2]] + [C.S(i) for i in range(2, Nc - 1)] + [C.T(i) for i in range(2, Nc - 1)]


def _numerator_at(Cp, Nc):
    num = Fraction(1)
    for f in _numerator_factors(Nc, Cp):
        num *= f
    return num


def _readings_record(Cp, Nc) -> dict:
    return {r: _paper_condition(Cp, Nc, r) for r in STEP4_READINGS}


def _draw_with(rng, Nc: int, fix) -> list[Fraction] | None:
    """Small integer v_1..v_{Nc-1} (in [-9, 9]) with ``fix(vb)`` applied, or None after 500 tries."""
    for _ in range(500):
        vb = [Fraction(rng.randint(-9, 9)) for _ in range(Nc - 1)]
        fix(vb)
        yield vb


def _counterexample(rng, n: int, fix, want) -> dict | None:
    """The first small-integer point of Step 4 at Nc = n, with ``fix`` applied, where ``want(record)`` holds."""
    Nc = n
    for vb in _draw_with(rng, Nc, fix):
        Cp = ControlPoint(Nc, tuple(ap.close_chain(vb)))
        rec = {
            "Nc": Nc,
            "v": [_q(x) for x in Cp.v],
            "numerator": _q(_numerator_at(Cp, Nc)),
            "paper_condition_by_reading": _readings_record(Cp, Nc),
            "top_direction_reachable": ap.top_direction_reachable(vb, n),
        }
        if want(rec):
            return rec
    return None


def _sum_words(Nc: int, C) -> str:
    """The factors of the numerator at this Nc, as sums of controls (from the ring)."""
    return " ".join(f"({f.as_expr()})" if len(f.terms()) > 1 else str(f.as_expr()) for f in _numerator_factors(Nc, C))


def _decide_a_32_numerator(ctx: Context) -> dict:
    """Step 4: the numerator of (A.32) is not null iff v_{Nc-1} != 0 and no sum of < Nc-2 successive v_i is null."""
    n = ctx.n
    rng = ctx.rng("A.32-numerator")
    if n < 4:  # Nc = 3: the numerator is v_2 and the condition reads v_2 != 0: nothing to correct
        C = control_ring(3)
        num, _ = ap.s_A32_printed(3, 0, C, "sums")
        ok3 = num == C.v[1] * C.lam[0]
        return _outcome(
            ref="Appendix, Step 4 (numerator of (A.32))",
            statement="the numerator of (A.32) is not null iff v_{Nc-1} != 0 and no sum of < Nc-2 successive v_i is "
            "null",
            reading="Nc = 3: the numerator is v_2 lambda_1",
            status=_verdict(ok3),
            strength="exact",
            scope_words="'provided that', 'that is if': every control sequence",
            method="identity in QQ[v, lambda]",
            sizes={"n": n, "Nc": [3]},
            evidence={
                "summary": f"for Nc = 3 the numerator is v_2 lambda_1: {ok3} (the interesting cases need n >= 4)"
            },
        )
    ncs = list(range(4, n + 1))
    exact_ok = True
    ring_ncs, pts_ncs = [], []
    for Nc in ncs:
        if _use_ring(Nc, Nc):
            C = control_ring(Nc)
            num, _ = ap.s_A32_printed(Nc, 0, C, "sums")
            num = num.diff(C.lam[0]) * (-1) ** (Nc - 1)
            prod = C.one
            for f in _numerator_factors(Nc, C):
                prod *= f
            exact_ok &= num == prod  # the numerator is exactly this product (P_{Nc,0} = 1)
            ring_ncs.append(Nc)
        else:  # the expansion has ~C(3 Nc, Nc) terms: compare at exact random points instead
            for _ in range(POINTS):
                Cp = ControlPoint(
                    Nc, tuple(ap.close_chain(_rand(rng, Nc - 1))), lam=(Fraction(1),) + (Fraction(0),) * (Nc - 3)
                )
                num, _ = ap.s_A32_printed(Nc, 0, Cp, "sums")
                exact_ok &= num * (-1) ** (Nc - 1) == _numerator_at(Cp, Nc)
            pts_ncs.append(Nc)
    bound_words = f", exact at {POINTS} random integer points for Nc = {pts_ncs} ({_sz(3 * n)})" if pts_ncs else ""

    def every(rec):
        return all(rec["paper_condition_by_reading"].values())

    def none(rec):
        return not any(rec["paper_condition_by_reading"].values())

    Nc = n
    C = control_ring(Nc)

    # "that is if": the condition holds (every reading) yet the numerator is 0 (T_{Nc-2} = v_2 + ... + v_{Nc-1} = 0)
    def t_zero(vb):
        vb[1] = -sum(vb[2 : Nc - 1])

    cex = _counterexample(rng, n, t_zero, lambda r: every(r) and Fraction(r["numerator"]) == 0)
    sufficiency = Part(
        "condition gives a nonzero numerator",
        "'that is if v_{Nc-1} != 0 and no sum of strictly less than Nc-2 successive "
        "controls v_i is null': the condition makes the numerator of (A.32) nonzero",
        "fails" if cex and not cex["top_direction_reachable"] else "unresolved",
        "exact" if cex else None,
        "continuum",
        numbers={"counterexample": cex, "readings": list(STEP4_READINGS)},
        summary=(
            f"at v = {cex['v']} the condition holds under every reading "
            f"({', '.join(f'{k}: {v}' for k, v in cex['paper_condition_by_reading'].items())}), yet T_(Nc-2) = 0 makes "
            f"the numerator {cex['numerator']} and s_n unreachable ({not cex['top_direction_reachable']})"
        )
        if cex
        else "no counterexample found",
    )
    # the converse ("that is": the two are the same condition): the numerator is nonzero, the condition fails
    if Nc >= 5:

        def interior(vb):
            vb[2] = -vb[1]  # v_2 + v_3 = 0: a sum of 2 <= Nc-3 successive controls, not a factor of the numerator

        cex2 = _counterexample(rng, n, interior, lambda r: none(r) and Fraction(r["numerator"]) != 0)
    else:

        def first_zero(vb):
            vb[0] = Fraction(0)

        cex2 = _counterexample(rng, n, first_zero, lambda r: Fraction(r["numerator"]) != 0)
    by_reading = {r: (not cex2["paper_condition_by_reading"][r]) for r in STEP4_READINGS} if cex2 else {}
    conv_status = "fails" if by_reading and all(by_reading.values()) else "unresolved"
    converse = Part(
        "nonzero numerator gives the condition",
        "'that is': a nonzero numerator means the condition holds (the two are the same condition)",
        conv_status,
        "exact" if conv_status == "fails" else None,
        "continuum",
        numbers={"counterexample": cex2, "fails_under_reading": by_reading},
        summary=(
            f"at v = {cex2['v']} the numerator is {cex2['numerator']} (nonzero) but the condition fails under "
            + (
                "every reading"
                if all(by_reading.values())
                else "the readings " + ", ".join(r for r, f in by_reading.items() if f) + " only (the others make the "
                "condition v_(Nc-1) != 0 alone, which a nonzero numerator implies)"
            )
        )
        if cex2
        else "no counterexample found",
    )
    solutions = Part(
        "nonzero numerator gives solutions",
        "'s(v) = e^X(0), X in g \\ g_(p-1), will have solutions provided that the numerator in (A.32) is not null'",
        "fails" if cex2 and Nc >= 5 and not cex2["top_direction_reachable"] else "unresolved",
        "exact" if cex2 and Nc >= 5 and not cex2["top_direction_reachable"] else None,
        "continuum",
        numbers={"counterexample": cex2 if Nc >= 5 else None},
        summary=(
            f"at v = {cex2['v']} the numerator is nonzero yet s_n is unreachable (v_2 + v_3 = 0 is a factor of "
            f"det F: claim detF-factored)"
            if cex2 and Nc >= 5 and not cex2["top_direction_reachable"]
            else f"not decided for Nc = {Nc} (no factor of det F outside the numerator)"
        ),
    )
    identity = Part(
        "numerator",
        "the numerator of (A.32) (reading 'sums') is (-1)^(Nc-1) v_(Nc-1) prod_(i=2)^(Nc-2) S_i T_i lambda_1",
        "holds" if exact_ok else "fails",
        "probabilistic" if exact_ok and pts_ncs else "exact",
        "continuum",
        numbers={"Nc_ring": ring_ncs, "Nc_points": pts_ncs},
        summary=f"the numerator is this product for Nc = {ncs}: {exact_ok}",
    )
    correction = None
    if exact_ok and sufficiency.status == "fails":
        correction = (
            f"the numerator is not 0 iff $v_{{N_c-1}} \\ne 0$, $S_i = v_1 + \\dots + v_i \\ne 0$ and "
            f"$T_i = v_{{N_c-1}} + \\dots + v_{{N_c-i}} \\ne 0$ for $2 \\le i \\le N_c - 2$ (checked for "
            f"Nc = {ncs}; at Nc = {Nc} the factors are {_sum_words(Nc, C)}): the sums of up to $N_c - 2$ "
            f"successive controls that start at $v_1$ or end at $v_{{N_c-1}}$; and the top direction is lost "
            f"wherever any sum of $2, \\dots, N_c - 2$ successive controls among $v_1, \\dots, v_{{N_c-1}}$ "
            f"vanishes (claim detF-factored)"
            + (f", e.g. at v = {cex2['v']} where the numerator is {cex2['numerator']}" if Nc >= 5 and cex2 else "")
        )
    parts = [identity, sufficiency, converse, solutions]
    return _outcome(
        correction=correction,
        scope="continuum",
        scope_words="'provided that', 'that is if': every control sequence of Nc = n moves",
        method=f"the numerator as a product of its factors, identity in QQ[v, lambda] for Nc = {ring_ncs}"
        + bound_words
        + "; counterexamples with small integer controls at Nc = n, the condition evaluated under each reading, "
        "reachability decided by an exact rank test (is the row of s_n outside the span of the rows of s_2..s_{n-1}?)",
        sizes={"n": n, "Nc": ncs, "counterexample_Nc": n},
        evidence={
            "summary": "; ".join(f"{p.name}: {p.status} ({p.summary})" for p in parts),
            "parts": [p.to_json() for p in parts],
            "readings": list(STEP4_READINGS),
            "numerator_is_product": exact_ok,
            "sufficiency_counterexample": cex,
            "necessity_counterexample": cex2,
        },
    )


def _decide_a_33(ctx: Context) -> dict:
    """s_{Nc+q} = s_{Nc} P_{Nc,q} for q = 1..n-Nc."""
    n = ctx.n
    ok, ring_ok, ring_pairs, pairs = True, True, [], []
    for Nc, qs in _sizes(ctx, extend=True):
        nn = max(n, Nc + max(qs))
        qs = [q for q in qs if q >= 1]
        if not qs:
            continue
        for _vb, vs, _ws, s, _lam, _D in _constraint_samples(ctx, "A.33", nn, Nc):
            Cp = ControlPoint(Nc, tuple(vs))
            for q in qs:
                ok &= s[Nc + q - 1] == s[Nc - 1] * ap.P_printed(Nc, q, Cp)
        for q in qs:
            pairs.append((Nc, q))
            if _use_ring(n, Nc) and nn == n:
                C = _derived(n, Nc)[0]
                ring_ok &= _det(n, Nc, "F", q)[0] == _det(n, Nc, "F", 0)[0] * ap.P_printed(Nc, q, C)
                ring_pairs.append((Nc, q))
    d = max([_constraint_degree(Nc, q) for Nc, q in pairs] or [0])
    # the consequence: for Nc <= n-1 the row of s_n is in the span of the rows of s_2..s_{n-1} at every v
    rng = ctx.rng("A.33:consequence")
    hence = {}
    for Nc in range(3, n):
        hence[str(Nc)] = not any(ap.top_direction_reachable(_generic_vbar(rng, Nc), n) for _ in range(POINTS))
    hence_ok = all(hence.values())
    return _outcome(
        scope="continuum",
        method=f"exact points of the constraint set (s from the group product; {_sz(d)}); in QQ[v] "
        f"and the consequence by exact rank tests at {POINTS} random v per Nc "
        f"({_sz(_rank_degree(n), what='the consequence, per Nc')}); "
        f"det F_(Nc+q) = P det F_Nc for (Nc, q) = {ring_pairs}, which with (A.27) gives (A.33)",
        sizes={"n": n, "Nc_q": pairs},
        evidence={
            "summary": f"s_(Nc+q) = s_Nc P_(Nc,q) at every constraint point: {ok}; det F_(Nc+q) = P det F_Nc: "
            f"{ring_ok}; "
            f"hence for Nc = 3..n-1 the direction s_n is unreachable at {POINTS} random v each (exact rank): "
            f"{hence_ok}",
            "consequence_unreachable": hence,
            "parts": [
                Part(
                    "(A.33)",
                    "s_{Nc+q} = s_Nc P_{Nc,q}, q = 1..n-Nc, on s_1 = ... = s_{Nc-1} = 0",
                    "holds" if ok and ring_ok else "fails",
                    _strength(ok and ring_ok, True),
                    "continuum",
                ).to_json(),
                Part(
                    "hence",
                    "for Nc <= n-1, s_1 = ... = s_{n-1} = 0 forces s_n = 0 (the row of s_n in the span of "
                    "the rows of s_2..s_{n-1} at a generic v)",
                    "holds" if hence_ok else "fails",
                    _strength(hence_ok, True),
                    "continuum",
                    numbers={"per_Nc": hence},
                ).to_json(),
            ],
        },
    )


# --------------------------------------------------------------------------- the registry and the skeleton


@dataclass(frozen=True)
class Identity:
    """One formula of the Appendix: what the paper prints and the function that decides it.

    ``decide(ctx)`` computes and returns the rest of the claim record (method, sizes, evidence,
    status and strength, or parts); :func:`_run_identity` is the skeleton every identity shares.
    """

    id: str
    """Claim id."""
    decide: Callable[[Context], dict]
    """The computation: ``ctx -> {method, sizes, evidence, status, strength, ...}``."""
    work: str
    """How the cost grows with n (see :func:`_work`): ``"nc"``, ``"ncq"``, ``"n3"`` or ``"const"``."""
    guard: int | None
    """Smallest n at which the claim speaks (3: the objects need Nc >= 3; 4: det E needs Nc >= 4), unless
    ``--nc-max`` >= 4 extends it; ``None``: every n."""
    pairs: bool
    """The claim is about the (Nc, q) pairs of Nc = 3..n only (not ``--nc-max``): nothing to decide without one."""
    ref: str
    statement: str
    reading: str


def _outcome(**fields) -> dict:
    """The part of a claim record a ``decide`` function computes (the rest is in the registry)."""
    return fields


#: Points drawn by the running check, shared between its sizes (see :func:`_point_samples`): owned by that
#: check (a fresh dict each time, dropped when it returns).
_SAMPLES: contextvars.ContextVar = contextvars.ContextVar("appendix_samples", default=None)


def _run_identity(identity: Identity, ctx: Context) -> Claim:
    """The skeleton of every Appendix claim: the size guard, the budget, the computation, the record.

    Raises :class:`~paper_checks.claim.NotApplicable` when the claim says nothing at this size and
    :class:`~paper_checks.claim.TooLarge` when its estimate is over the budget.  A probabilistic
    verdict gets its points, seed and Schwartz-Zippel bounds (the numbers :func:`_sz` recorded).
    """
    too_small = f"the Appendix's objects need Nc >= 3 (det E: Nc >= 4), and n = {ctx.n}"
    if identity.guard is not None and ctx.n < identity.guard and not (ctx.nc_max and ctx.nc_max >= 4):
        raise NotApplicable(too_small)
    if identity.pairs and not _nc_q_pairs(ctx):  # these use Nc = 3..n only (not --nc-max)
        raise NotApplicable(too_small)
    ctx.require(estimate_seconds(identity.id, ctx.n, ctx.nc_max), f"{identity.id} for n = {ctx.n}")
    tokens = _BOUNDS.set([]), _SAMPLES.set({})
    try:
        out = identity.decide(ctx)
        bounds = list(_BOUNDS.get())
    finally:
        _BOUNDS.reset(tokens[0])
        _SAMPLES.reset(tokens[1])
    record = {
        "ref": identity.ref,
        "statement": identity.statement,
        "reading": identity.reading,
        "scope": "continuum",
        "scope_words": SCOPE_WORDS.get(identity.id, SCOPE_DEFAULT),
        **out,
    }
    claim = Claim(id=identity.id, **record)
    if claim.strength == "probabilistic":
        claim.evidence["random_points"] = {
            "seed": ctx.seed,
            "streams": f"random.Random('{ctx.seed}:{claim.id}...') (one stream per claim and size)",
            "points_per_size": POINTS,
            "coordinates": f"{SAMPLE_SET} (small readable points in [-9, 9] where stated)",
            "bounds": bounds,
            "error_bound": max((b["error_bound"] for b in bounds), default=None),
        }
    return claim


def _register(identity: Identity) -> None:
    """Register the check of ``identity`` (a function of this module, named after it) and its estimate."""

    def run(ctx: Context) -> Claim:
        return _run_identity(identity, ctx)

    run.__name__ = run.__qualname__ = identity.decide.__name__.replace("_decide_", "check_")
    run.__doc__ = identity.decide.__doc__
    run.__module__ = __name__
    ESTIMATES[identity.id] = lambda ctx: estimate_seconds(identity.id, ctx.n, ctx.nc_max)
    check(identity.id)(run)
    globals()[run.__name__] = run


#: Every formula of the Appendix, in the paper's order (the claims' order in a run).
IDENTITIES: tuple[Identity, ...] = (
    Identity(
        "A.16",
        _decide_a_16,
        work="n3",
        guard=None,
        pairs=False,
        ref=REF + "(A.16)",
        statement="x.y = exp(A y_1) x + y on R^n, A with nonzero entries a_{i+1,i} = 1 for i >= 2 only",
        reading="a_{i+1,i} = 1 for i = 2..n-1 (1-based); also tried i >= 1; two parts: a group law, and the one of (6)",
    ),
    Identity(
        "A.16-left-invariance",
        _decide_a_16_left_invariance,
        work="n3",
        guard=None,
        pairs=False,
        ref=REF + "(A.16) and footnote 1",
        statement="the vector fields of (6) are left-invariant: dL_sigma(tau) X(tau) = X(L_sigma(tau)), L_sigma(tau) "
        "= sigma tau",
        reading="X1 = (1, 0, x_2, ..., x_{n-1}), X2 = e_2; L_sigma(tau) = sigma . tau with the law (A.16); one part "
        "per field",
    ),
    Identity(
        "A.17",
        _decide_a_17,
        work="nc",
        guard=None,
        pairs=False,
        ref=REF + "(A.17)",
        statement="s(nu) = x0 e^{Y_1}(0) e^{Y_2}(0) ... e^{Y_Nc}(0); x0 = 0 without loss of generality: s = x(1) x(2) "
        "... x(Nc)",
        reading="product left to right with the law (A.16); x(j) = e^{Y_j}(0); the general x0 is the left translate "
        "x0 . s_0",
    ),
    Identity(
        "A.18",
        _decide_a_18,
        work="n3",
        guard=None,
        pairs=False,
        ref=REF + "(A.18)",
        statement="x(j) = (v_j, w_j, v_j w_j/2, ..., v_j^{n-2} w_j/(n-1)!)",
        reading="component k >= 3 is v_j^{k-2} w_j/(k-1)! (T_e = 1)",
    ),
    Identity(
        "A.19",
        _decide_a_19,
        work="nc",
        guard=3,
        pairs=False,
        ref=REF + "(A.19)",
        statement="s(nu) = [1 0 .. 1 .. 0; 0 1 .. 0 .. 1; 0_{n-2,Nc} B(nu)] nu",
        reading="nu = (v_1..v_Nc, w_1..w_Nc) stacked (not interleaved): s_1 = sum v, s_2 = sum w, (s_3..s_n) = B(v) w "
        "with B independent of w (the interleaved reading is the same map with permuted columns)",
    ),
    Identity(
        "A.20",
        _decide_a_20,
        work="nc",
        guard=3,
        pairs=False,
        ref=REF + "(A.20)",
        statement="b_{i,Nc} = v_Nc^i/(i+1)!, b_{i,j} = sum_{r=0}^{i} (sum_{q=j+1}^{Nc} v_q)^{i-r} v_j^r / "
        "((i-r)!(r+1)!), j <= Nc-1",
        reading="row i = 1..n-2 gives s_{i+2}; equivalently b_{i,j} = ((tau_j+v_j)^{i+1} - tau_j^{i+1})/((i+1)! v_j), "
        "tau_j = sum_{q>j} v_q",
    ),
    Identity(
        "A.21",
        _decide_a_21,
        work="nc",
        guard=3,
        pairs=False,
        ref=REF + "(A.21)",
        statement="if s_1 = s_2 = 0, (s_3, ..., s_n)(nu) = Bbar(nu) wbar, wbar = (w_1..w_{Nc-1})",
        reading="s_1 = s_2 = 0 solved as v_Nc = -S_{Nc-1}, w_Nc = -(w_1+...+w_{Nc-1}); Bbar_{.,j} = (B_{.,j} - "
        "B_{.,Nc}) there",
    ),
    Identity(
        "A.22",
        _decide_a_22,
        work="nc",
        guard=3,
        pairs=False,
        ref=REF + "(A.22)",
        statement="bbar_{i,j} = (-1)^{i+1}/(i+1)! [ S_{Nc-1}^i -/+ sum_{q=0}^{i} C(i+1,q) v_j^{i-q} S_{j-1}^q ], i <= "
        "n-2, j <= Nc-1",
        reading="both signs between the terms tried; row i gives s_{i+2}",
    ),
    Identity(
        "A.22-sum",
        _decide_a_22_sum,
        work="nc",
        guard=3,
        pairs=False,
        ref=REF + "(A.22), the sum after it",
        statement="sum_{j=1}^{Nc-1} v_j bbar_{i,j} = 0 for all i",
        reading="bbar as printed in (A.22), minus reading, rows i = 1..max(n, Nc+1)-2",
    ),
    Identity(
        "A.23",
        _decide_a_23,
        work="nc",
        guard=3,
        pairs=False,
        ref=REF + "(A.23)",
        statement="(s_3, ..., s_n) = D(nu) lambda, D the Nc-2 first columns of Bbar, lambda_j = w_j - v_j "
        "w_{Nc-1}/v_{Nc-1}",
        reading="substitution w_j = lambda_j + v_j w_{Nc-1}/v_{Nc-1} (j <= Nc-2) in the eliminated endpoint map",
    ),
    Identity(
        "A.24",
        _decide_a_24,
        work="nc",
        guard=3,
        pairs=True,
        ref=REF + "(A.24)",
        statement="(0_{1,Nc-3}, s_Nc, ..., s_n)^T = [C E; bbar_{Nc,1} R_Nc; ...; bbar_{n,1} R_n] lambda on s_1 = ... "
        "= s_{Nc-1} = 0",
        reading="'s-index': the subscript k of bbar_{k,1}, R_k names s_k (row k-2 of (A.22)) -- holds; "
        "'row-index': k is the row index of (A.22) (the row giving s_{k+2}) -- tried",
    ),
    Identity(
        "A.25",
        _decide_a_25,
        work="ncq",
        guard=3,
        pairs=True,
        ref=REF + "(A.25)",
        statement="s_{Nc+q} = (bbar_{Nc+q,1} - R_{Nc+q} E^{-1} C) lambda_1, q = 0..n-Nc",
        reading="Schur complement of E in F, on s_1 = ... = s_{Nc-1} = 0, det E != 0; s-index reading of (A.24)",
    ),
    Identity(
        "A.26",
        _decide_a_26,
        work="ncq",
        guard=3,
        pairs=False,
        ref=REF + "(A.26)",
        statement="F_{Nc+q} = [C E; bbar_{Nc+q,1} R_{Nc+q}]",
        reading="a definition: the (Nc-2) x (Nc-2) matrix of the rows of D giving s_3..s_{Nc-1} and s_{Nc+q}",
    ),
    Identity(
        "A.27",
        _decide_a_27,
        work="ncq",
        guard=3,
        pairs=True,
        ref=REF + "(A.27)",
        statement="s_{Nc+q} = det F_{Nc+q} / ((-1)^{Nc-3} det E) lambda_1",
        reading="on s_1 = ... = s_{Nc-1} = 0 with det E != 0; the sign (-1)^{Nc-3} moves column C of F past E",
    ),
    Identity(
        "A.28",
        _decide_a_28,
        work="ncq",
        guard=3,
        pairs=False,
        ref=REF + "(A.28)",
        statement="F = L U, L unit lower triangular; U_ii = (-1)^{i+1}/(i+1)! (sum_{j=i+1}^{Nc-1} v_j) "
        "prod_{j=1}^{i-1} sum_{r=j}^{i} v_r "
        "(i <= Nc-3), U_{Nc-2,Nc-2} = (-1)^{Nc-1}/(Nc-1)! v_{Nc-1} prod_{j=1}^{Nc-3} (sum_{r=j}^{Nc-2} v_r) P_{Nc,q}",
        reading="U_ii = Delta_i/Delta_{i-1} (leading principal minors of F); checked as Delta_i = U_11 ... U_ii; P as "
        "printed (A.29)",
    ),
    Identity(
        "A.29",
        _decide_a_29,
        work="ncq",
        guard=3,
        pairs=False,
        ref=REF + "(A.29)",
        statement="P_{Nc,q} = (-1)^q (Nc-1)!/(Nc+q-1)! sum_{|I|=q} C(Nc+q-2, I_1) C(Nc+q-3-I_1, I_2) ... "
        "C(q+1-I_1-..-I_{Nc-3}, I_{Nc-2}) v^I; P_{Nc,0} = 1",
        reading="I in N^{Nc-1}; the k-th binomial is C(Nc+q-1-k-(I_1+..+I_{k-1}), I_k), k = 1..Nc-2; "
        "v_{Nc-1}^{I_{Nc-1}} has none. "
        "The truth is P = det F_{Nc+q}/det F_{Nc} (U_{Nc-2,Nc-2} up to the q-free factor)",
    ),
    Identity(
        "P-closed-form",
        _decide_p_closed_form,
        work="ncq",
        guard=3,
        pairs=False,
        ref=REF + "(A.29), beyond the paper",
        statement="(not in the paper) P_{Nc,q} = (-1)^q (Nc-1)!/(Nc+q-1)! h_q(S_1, ..., S_{Nc-1}), h_q the complete "
        "homogeneous symmetric polynomial",
        reading="S_m = v_1 + ... + v_m. Why: on s_1 = ... = s_{Nc-1} = 0, s_k = (-1)^k/(k-1)! mu(x^{k-1}) with "
        "mu(G) = sum_j w_j G[S_{j-1}, S_j] vanishing on degree <= Nc-2, hence mu = c [0, S_1, ..., S_{Nc-1}] and "
        "[0, S_1..S_{Nc-1}] x^{Nc-1+q} = h_q(S_1..S_{Nc-1})",
    ),
    Identity(
        "A.30",
        _decide_a_30,
        work="ncq",
        guard=3,
        pairs=True,
        ref=REF + "(A.30)",
        statement="det F_{Nc+q} = (-1)^{Nc(Nc-1)/2-1} v_{Nc-1} / prod_{i=1}^{Nc-1} i! * prod_{i=2}^{Nc-2} "
        "[prod_{j=1}^{Nc-i} sum_{r=j}^{j+i-1} v_r] P_{Nc,q}",
        reading="P as printed (A.29)",
    ),
    Identity(
        "A.31",
        _decide_a_31,
        work="nc",
        guard=4,
        pairs=False,
        ref=REF + "(A.31)",
        statement="det E = (-1)^{Nc(Nc-1)/2+1} / prod_{i=1}^{Nc-2} i! * prod_{i=2}^{Nc-3} [prod_{j=2}^{Nc-1-i} "
        "sum_{r=j}^{j+i-1} v_r] "
        "* sum_{i=0}^{Nc-3} [prod_{j=1}^{i} S_j prod_{j=1}^{Nc-3-i} (-T_j)]",
        reading="T_j = v_{Nc-1} + ... + v_{Nc-j}; E does not depend on n (rows s_3..s_{Nc-1}); Nc = 3 (empty E, det "
        "1) left out",
    ),
    Identity(
        "detE-factored",
        _decide_dete_factored,
        work="const",
        guard=4,
        pairs=False,
        ref=REF + "(A.31), beyond the paper",
        statement="(not in the paper) det E = c_E prod_{1<=a<b<=Nc-2, b-a>=2} (S_b - S_a) * Q_Nc with Q_Nc the sum of "
        "(A.31), "
        "irreducible; where Q_Nc = 0 (E singular) the top direction of Step 4 can still be reached",
        reading="S_b - S_a = v_{a+1} + ... + v_b: the sums of 2..Nc-3 successive controls inside v_2..v_{Nc-2}; "
        "c_E = (-1)^{Nc(Nc-1)/2+1}/prod_{i=1}^{Nc-2} i!; two parts: the factorisation, and a point with Q = 0 "
        "where s_n is reached (Nc = n = 4, 5)",
    ),
    Identity(
        "detF-factored",
        _decide_detf_factored,
        work="nc",
        guard=3,
        pairs=False,
        ref=REF + "(A.30) and Step 4, beyond the paper",
        statement="(not in the paper) det F_{Nc+q} = c_F v_{Nc-1} prod_{0<=a<b<=Nc-1, 2<=b-a<=Nc-2} (S_b - S_a) "
        "P_{Nc,q}; "
        "for Nc = n the top direction of Step 4 is unreachable where one of the sums S_b - S_a vanishes, and "
        "reached at points where only v_1, v_{Nc-1} or v_Nc vanishes",
        reading="S_b - S_a = v_{a+1} + ... + v_b: all sums of 2..Nc-2 successive controls among v_1..v_{Nc-1} (the "
        "pairs of "
        "nodes 0 = S_0, S_1, ..., S_{Nc-1} that are not neighbours on the closed chain, S_Nc = 0); "
        "c_F = (-1)^{Nc(Nc-1)/2-1}/prod_{i=1}^{Nc-1} i!; three parts: the factorisation, unreachability on each "
        "factor's zero set (a generic point of it), reachability at the other points",
    ),
    Identity(
        "A.32",
        _decide_a_32,
        work="ncq",
        guard=3,
        pairs=True,
        ref=REF + "(A.32)",
        statement="s_{Nc+q} = (-1)^{Nc-1} v_{Nc-1} prod_{i=2}^{Nc-2} (S_i T_i) P_{Nc,q} lambda_1 / ((Nc-1)! "
        "sum_{i=0}^{Nc-3} [prod_{j<=i} S_j prod_{j<=Nc-3-i} (-T_j)])",
        reading="'sums': T_i = sum_{j=1}^{i} v_{Nc-j} -- holds; 'products': prod_{j=1}^{i} v_{Nc-j} in place of T_i "
        "-- tried",
    ),
    Identity(
        "A.32-numerator",
        _decide_a_32_numerator,
        work="nc",
        guard=3,
        pairs=False,
        ref="Appendix, Step 4 (numerator of (A.32))",
        statement="for Nc = p+1 = n, s = e^X(0), X in g \\ g_{p-1}, has solutions provided the numerator in (A.32) is "
        "not null, "
        "that is if v_{Nc-1} != 0 and no sum of strictly less than Nc-2 successive controls v_i is null",
        reading="the numerator of (A.32) in the reading 'sums' (P_{Nc,0} = 1); 'no sum of strictly less than Nc-2 "
        "successive "
        "controls v_i is null' in each of the readings the transcription allows: "
        + "; ".join(STEP4_READINGS)
        + " (v_Nc = -S_{Nc-1}). Every counterexample is checked under every reading",
    ),
    Identity(
        "A.33",
        _decide_a_33,
        work="ncq",
        guard=3,
        pairs=False,
        ref=REF + "(A.33)",
        statement="s_{Nc+q} = s_{Nc} P_{Nc,q}, q = 1..n-Nc; hence for Nc <= n-1, s_1 = ... = s_{n-1} = 0 forces s_n = "
        "0",
        reading="on s_1 = ... = s_{Nc-1} = 0; P as printed (A.29) (equal to the closed form, claim P-closed-form)",
    ),
)
IDENTITY = {i.id: i for i in IDENTITIES}

for _identity in IDENTITIES:
    _register(_identity)
