"""Remark 3 (Section III): the car (7) with 3 held moves, lateral motion and pure rotation.

Claims (the car (7), wheelbase ``l = 1``, moves of ``Te = 1``, from the origin):

- ``R3-lateral``: a pure lateral displacement ``(0, d, 0, 0)`` is feasible with ``Nc = p = 3``
  piecewise-constant ``(u1, u2)`` moves in natural coordinates, but only with ``θ`` reaching
  ``±π/2`` (where the chained coordinates (8) are singular); in chained form (6) with ``Nc = 3``
  it is impossible.
- ``R3-rotation``: a pure rotation ``(0, 0, Δθ, 0)`` is feasible with ``Nc = 3`` in natural and in
  chained coordinates.

What is exact and what is numerical is stated in each claim: chained-form statements are exact
(Groebner basis, exact witnesses, a symbolic kernel identity); car statements are numerical
(double-precision search from seeded random starts, then ``mpmath.findroot`` at 30 digits with
the residual recomputed), and a numerical search can only *support* a "must" statement.
"""
from __future__ import annotations

import math
from fractions import Fraction

import mpmath as mp

from liealg.car import is_retracing, moves_float, solve_three_moves_float, solve_three_moves_mp, theta_max_abs
from liealg.car import heading_integral_float
from liealg.group import endpoint
from liealg.reachability import groebner_certificate, solve_exact, w_matrix

from .claim import Claim, Context, check

#: Lateral displacement and rotations examined.
LATERAL_D = 0.5
ROTATIONS = (math.pi / 4, math.pi / 2, math.pi)
#: Attempts of the double-precision search (seeded), solutions kept, family points scanned.
ATTEMPTS = 400
#: Solutions with a larger speed are discarded (keeps the quadrature and the polish well conditioned).
U1_MAX = 12.0
KEEP = 4
FAMILY_POINTS = 80
#: Working precision of the polished roots.
DPS = 30


def _search(ctx: Context, claim_id: str, target, keep: int, nontrivial: bool = True):
    """Seeded random starts of the 3-move double-precision solve; distinct converged solutions."""
    rng = ctx.rng(claim_id)
    found = []
    attempts = 0
    for attempts in range(1, ATTEMPTS + 1):
        b1, b2 = rng.uniform(-1.5, 1.5), rng.uniform(-3.0, 3.0)
        guess = (rng.uniform(-5, 5), rng.uniform(-5, 5))
        sol = solve_three_moves_float(target, (b1, b2), guess)
        if sol is None or sol[2] > 1e-9 or max(abs(a) for a in sol[0]) > U1_MAX:
            continue
        if nontrivial and is_retracing(sol[0], sol[1], 1e-6):
            continue
        found.append(sol)
        if len(found) >= keep:
            break
    return found, attempts


def _polish(target_fn, sol):
    """mpmath polish of a double-precision solution; returns a JSON-able record."""
    with mp.workdps(DPS):
        target = target_fn()
        u1s, u2s, residual = solve_three_moves_mp(target, sol[1][:2], sol[0][:2], dps=DPS)
        return {
            "u1": [mp.nstr(x, 25) for x in u1s],
            "u2": [mp.nstr(x, 25) for x in u2s],
            "residual_max_abs": mp.nstr(residual, 3),
            "dps": DPS,
            "theta_max_abs": round(theta_max_abs(u1s, u2s), 6),
        }


def _family_scan(ctx: Context):
    """Points of {xc = θ = φ = 0 after 3 moves}: random (u2_1, u2_2, u1_1), u1_3 from θ, u1_2 from xc.

    Returns counts of points with max|θ| < π/2 (and how many of them retrace, and max |yc|) and
    the smallest max|θ| among non-retracing points.
    """
    from scipy.optimize import brentq
    import numpy as np

    rng = ctx.rng("R3-family")
    small, small_retracing, small_max_y = 0, 0, 0.0
    nonretr_min_theta, nonretr_max_y, nonretr = math.inf, 0.0, 0
    grid = np.linspace(-40, 40, 81)
    for _ in range(FAMILY_POINTS):
        b1, b2 = rng.uniform(-1.4, 1.4), rng.uniform(-1.4, 1.4)
        if abs(b1 + b2) >= 1.4:
            continue
        bs = (b1, b2, -(b1 + b2))
        T = (heading_integral_float(0.0, b1), heading_integral_float(b1, b2), heading_integral_float(b1 + b2, bs[2]))
        if abs(T[2]) < 1e-9:
            continue
        a1 = rng.gauss(0, 3)

        def xres(a2):
            end, _ = moves_float((a1, a2, -(a1 * T[0] + a2 * T[1]) / T[2]), bs)
            return end[0]

        vals = [xres(g) for g in grid]
        for i in range(len(grid) - 1):
            if vals[i] * vals[i + 1] < 0:
                a2 = brentq(xres, grid[i], grid[i + 1], xtol=1e-14)
                u1s = (a1, a2, -(a1 * T[0] + a2 * T[1]) / T[2])
                end, tmax = moves_float(u1s, bs)
                retr = is_retracing(u1s, bs, 1e-7)
                if tmax < math.pi / 2:
                    small += 1
                    small_retracing += retr
                    small_max_y = max(small_max_y, abs(end[1]))
                elif not retr:
                    nonretr += 1
                    nonretr_min_theta = min(nonretr_min_theta, tmax)
                    nonretr_max_y = max(nonretr_max_y, abs(end[1]))
    return {
        "points_with_max_abs_theta_below_pi/2": small,
        "of_which_retracing": small_retracing,
        "their_max_abs_yc": float(f"{small_max_y:.3e}"),
        "non_retracing_points": nonretr,
        "non_retracing_min_of_max_abs_theta": round(nonretr_min_theta, 6) if nonretr else None,
        "non_retracing_max_abs_yc": round(nonretr_max_y, 4),
    }


def _chained_kernel_identity() -> bool:
    """Chained form, n = 4, Nc = 3, on s_1 = 0: the rows of s_2, s_3 in w have cross product κ v.

    With ``v_3 = -(v_1 + v_2)`` the endpoint is linear in ``w``; if the cross product of the
    coefficient rows of ``s_2`` and ``s_3`` is a nonzero constant times ``v``, then for ``v != 0``
    the solutions of ``s_1 = s_2 = s_3 = 0`` are exactly ``w = λ v``: the polygon in the
    ``(x1, x2)`` plane retraces one segment through the origin, and then ``s_4 = 0``.
    """
    from sympy import QQ
    from sympy.polys.rings import ring

    R, v1, v2, w1, w2, w3 = ring("v1,v2,w1,w2,w3", QQ)
    vv = [v1, v2, -(v1 + v2)]
    s = endpoint(vv, [w1, w2, w3], n=4)
    r, q = ([s[k].diff(w) for w in (w1, w2, w3)] for k in (1, 2))
    cross = [r[1] * q[2] - r[2] * q[1], r[2] * q[0] - r[0] * q[2], r[0] * q[1] - r[1] * q[0]]
    ratios = set()
    for cpt, vpt in zip(cross, vv):
        quo, rem = cpt.div([vpt])
        if rem or not quo[0].is_ground:
            return False
        ratios.add(quo[0].LC if quo[0] else 0)
    return len(ratios) == 1 and 0 not in ratios


@check("R3-lateral")
def check_r3_lateral(ctx: Context) -> Claim:
    """Pure lateral motion with Nc = 3: feasible in natural coordinates only through θ = ±π/2."""
    ctx.progress("lateral: double-precision search")
    target = (0.0, LATERAL_D, 0.0, 0.0)
    sols, attempts = _search(ctx, "R3-lateral", target, KEEP)
    thetas = sorted(round(s[3], 4) for s in sols)
    polished = None
    if sols:
        ctx.progress("lateral: mpmath polish")
        best = min(sols, key=lambda s: s[3])
        polished = _polish(lambda: (0, mp.mpf(LATERAL_D), 0, 0), best)
    ctx.progress("lateral: scan of the 3-move family xc = θ = φ = 0")
    family = _family_scan(ctx)
    gb = groebner_certificate(4, 3)
    kernel = _chained_kernel_identity()
    below = [t for t in thetas if t < math.pi / 2]
    exists = polished is not None and float(polished["residual_max_abs"]) < 1e-20
    family_ok = (family["points_with_max_abs_theta_below_pi/2"] > 0
                 and family["of_which_retracing"] == family["points_with_max_abs_theta_below_pi/2"]
                 and family["their_max_abs_yc"] < 1e-9)
    if exists and not below and family_ok and gb == ["1"] and kernel:
        status = "holds"
        summary = (f"3-move lateral motion d = {LATERAL_D} found (mpmath residual {polished['residual_max_abs']} at "
                   f"{DPS} digits); all {len(sols)} solutions found pass |θ| = π/2 (max|θ| {thetas}); on the family "
                   f"xc = θ = φ = 0, all {family['points_with_max_abs_theta_below_pi/2']} points with |θ| < π/2 retrace "
                   f"their path (yc = 0); chained n = 4, Nc = 3: GB {{1}} (exact). Necessity of θ = ±π/2 is numerical evidence")
    elif below and exists:
        status = "fails"
        summary = f"a 3-move lateral motion with max|θ| = {below[0]} < π/2 exists"
    else:
        status = "unresolved"
        summary = (f"search found {len(sols)} solutions in {attempts} attempts; family check {family_ok}; "
                   f"GB {gb}; kernel identity {kernel}")
    return Claim(
        id="R3-lateral",
        ref="Remark 3 (lateral motion along X4 = [X1,[X1,X2]])",
        statement="Any translation along g\\g2, a pure transversal motion (along X4 = (0,0,0,1)), is clearly feasible "
        "by a car-like vehicle (3),(7) with Nc = p = 3, but it requires that the orientation reach values forbidden "
        "by (8) (θ = ±π/2). That is why this motion is impossible for the car in the chained form (6) with Nc = 3.",
        reading="car (7), l = 1, three held (u1, u2) moves of Te = 1 from (0,0,0,0) to (0, d, 0, 0); 'requires' read as "
        "'every such sequence has max_t |θ(t)| >= π/2'; chained form: three held (v, w) moves of (9) cannot reach "
        "(0, 0, 0, d) (the chained image of the lateral target)",
        status=status,
        strength="numerical",
        method="double-precision fsolve on (u1_1, u1_2) from seeded random (u2_1, u2_2, guess), u1_3 from the linear "
        "heading equation; mpmath findroot polish and recomputed residual; exact max|θ| (extremes where φ = 0); "
        "scan of the family xc = θ = φ = 0 (brentq); chained: Groebner basis over QQ and a symbolic kernel identity",
        sizes={"n": 4, "Nc": [3], "d": LATERAL_D, "attempts": attempts, "family_points": FAMILY_POINTS},
        evidence={
            "summary": summary,
            "solutions_max_abs_theta": thetas,
            "polished": polished,
            "family_scan": family,
            "chained_groebner_basis_n4_nc3": gb,
            "chained_kernel_identity": {
                "statement": "with s_1 = 0, the rows of s_2 and s_3 in w have cross product = const * v, so "
                "s_1 = s_2 = s_3 = 0 forces w = λ v (v != 0): the (x1, x2) polygon retraces one segment and s_4 = 0",
                "holds": kernel,
            },
            "tie": "the lateral target is d e_4 in chained coordinates (8); the exact certificate says no 3 held (v, w) "
            "moves reach it. Held (u1, u2) moves are not held (v, w) moves (the feedback (8) is state dependent), so the "
            "certificate does not cover the car directly; numerically the car mirrors it: inside |θ| < π/2 the 3-move "
            "solutions of xc = θ = φ = 0 retrace their (σ, φ) polygon, like w = λ v in chained form, and give yc = 0",
            "not_covered": "no proof that every car solution passes ±π/2 (random search and family scan only); other d, l",
        },
    )


@check("R3-rotation")
def check_r3_rotation(ctx: Context) -> Claim:
    """Pure rotation with Nc = 3 in any coordinates."""
    # chained form: exact witness for (0, 0, c, 0) with v = (1, -2, 1)
    c = Fraction(1)
    vs = [Fraction(1), Fraction(-2), Fraction(1)]
    A = w_matrix(vs, 4)
    ws = solve_exact(A, [0, c, 0])
    chained_ok = ws is not None and endpoint(vs, ws, n=4) == [0, 0, c, 0]
    # natural coordinates
    natural = {}
    for k, dth in enumerate(ROTATIONS):
        ctx.progress(f"rotation Δθ = {dth:.4f}: search")
        sols, attempts = _search(ctx, f"R3-rotation:{k}", (0.0, 0.0, dth, 0.0), 2)
        entry = {"attempts": attempts, "found": len(sols)}
        if sols:
            best = min(sols, key=lambda s: s[3])
            entry["max_abs_theta_float"] = round(best[3], 6)
            if k == 0:
                ctx.progress("rotation: mpmath polish")
                entry["polished"] = _polish(lambda: (0, 0, mp.pi / 4, 0), best)
            else:
                entry["u1"] = [round(x, 12) for x in best[0]]
                entry["u2"] = [round(x, 12) for x in best[1]]
                entry["residual_float"] = float(f"{best[2]:.2e}")
        natural[f"{dth:.6f}"] = entry
    first = natural[f"{ROTATIONS[0]:.6f}"]
    nat_ok = "polished" in first and float(first["polished"]["residual_max_abs"]) < 1e-20
    all_found = all(e["found"] for e in natural.values())
    if chained_ok and nat_ok and all_found:
        status = "holds"
        summary = (f"chained: v = (1,-2,1), w = {[str(x) for x in ws]} reach (0,0,1,0) exactly (Δθ = π/4; any "
                   f"|Δθ| < π/2 by dilation); natural: 3-move rotations found for Δθ = π/4, π/2, π "
                   f"(π/4 polished, residual {first['polished']['residual_max_abs']}, max|θ| "
                   f"{first['polished']['theta_max_abs']} < π/2)")
    else:
        status = "unresolved"
        summary = f"chained witness {chained_ok}; natural-coordinate solutions found: {[e['found'] for e in natural.values()]}"
    return Claim(
        id="R3-rotation",
        ref="Remark 3 (rotation along X3 = [X1,X2])",
        statement="Any motion along g2\\g1 (along X3 = [X1, X2] = (0, 0, -1, 0)), i.e. a pure rotation around the location "
        "of the rear wheels, can be achieved with Nc = 3, whatever the coordinate system the car-like vehicle is written in.",
        reading="(a) chained form (9): three held (v, w) moves from 0 to (0, 0, tan Δθ, 0); (b) natural coordinates (7), "
        "l = 1: three held (u1, u2) moves from (0,0,0,0) to (0, 0, Δθ, 0) for Δθ = π/4, π/2, π",
        status=status,
        strength="numerical",
        method="(a) exact: w solves A(v) w = (0, 1, 0) over QQ with v = (1, -2, 1) (S_1 + S_2 = 0 makes s_4 vanish on "
        "s_1 = s_2 = 0), replayed with the group law; (b) double-precision search from seeded random starts, mpmath "
        "findroot polish at 30 digits with recomputed residual for Δθ = π/4",
        sizes={"n": 4, "Nc": [3], "delta_theta": [round(x, 6) for x in ROTATIONS]},
        evidence={
            "summary": summary,
            "chained_witness": {"v": [str(x) for x in vs], "w": None if ws is None else [str(x) for x in ws],
                                "target": ["0", "0", str(c), "0"], "replayed": chained_ok},
            "natural": natural,
            "not_covered": "chained coordinates cover only |Δθ| < π/2 (x3 = tan θ); no proof for the car beyond the "
            "solutions shown; other l",
        },
    )
