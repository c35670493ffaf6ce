"""Remark 3 (Section III): the car (7) with 3 held moves, lateral motion and pure rotation.

Claims (the car (7), wheelbase ``l = 1``, moves of ``Te = 1``, from the origin), each sentence
split into the things it asserts (``evidence["parts"]``, composed by
:func:`paper_checks.claim.compose`):

- ``R3-lateral``: a pure lateral displacement ``(0, d, 0, 0)`` is feasible with ``Nc = p = 3``
  piecewise-constant ``(u1, u2)`` moves in natural coordinates, "but it requires" ``θ`` to reach
  ``±π/2``.  Decided by a *validated counterexample*: a seeded double-precision search proposes
  3 moves with ``max|θ| < π/2`` (the search looks with the steering angle close to ``±π/2``, at
  the margins of :data:`LATERAL_MARGINS`), and :mod:`liealg.car.validated` proves with ball
  arithmetic (Krawczyk) that an exact solution lies in a small box, its final steering angle
  exactly 0, and bounds ``max|θ|`` over the box.
- ``R3-rotation``: a pure rotation ``(0, 0, Δθ, 0)`` is feasible with ``Nc = 3`` in natural and in
  chained coordinates: in chained form for every target ``(0, 0, c, 0)`` (exact, linear in
  ``w``), in natural coordinates for every ``Δθ`` in ``[-π, π]`` (a parametric Krawczyk test over
  a cover of ``[0, π]`` by intervals, :mod:`liealg.car.rotation`, and the exact reflection).
- ``R3-why``: "that is why this motion is impossible for the car in the chained form (6) with
  ``Nc = 3``": the chained-form impossibility holds exactly, for Proposition 1's reason; the
  inference from the natural-coordinate statement does not (held ``(u1, u2)`` moves are not
  held ``(v, w)`` moves under (8), and the premise is false by the counterexample): corrected.
"""

from __future__ import annotations

import copy
import functools
import math
import time
from decimal import Decimal, localcontext
from fractions import Fraction

import mpmath as mp
from flint import arb
from flint import ctx as flint_ctx

from liealg.car import (
    heading_integral_float,
    is_retracing,
    moves_float,
    solve_three_moves_float,
    solve_three_moves_mp,
    theta_max_abs,
)
from liealg.car.rotation import FAMILIES, RECORDED, every_rotation, steering_inside
from liealg.car.rotation import PREC as COVER_PREC
from liealg.car.search import search_symmetric
from liealg.car.symmetry import (
    feedback_rates_along_held_move,
    reflection_symmetry,
    speed_rate_along_held_chained_move,
    wheelbase_scaling,
)
from liealg.car.validated import (
    PREC,
    ball_record,
    krawczyk_three_moves,
    moves_arb,
    refine_three_moves,
    theta_max_abs_arb,
    three_move_system,
    to_arb,
    upper_decimal,
)
from liealg.chained.group import endpoint
from liealg.chained.reachability import groebner_certificate, solve_exact, w_matrix
from liealg.chained.unreachability import check_nullstellensatz, nullstellensatz_certificate
from liealg.models import car_chained_coordinates

from .claim import Claim, Context, Part, check

#: Lateral displacement of the validated counterexample (exact), the steering margins
#: ``ε = π/2 - max|φ|`` searched for it and the random starts per margin and sign.
LATERAL_D = Fraction(1)
LATERAL_MARGINS = (1e-3, 10**-3.5, 1e-4)
LATERAL_STARTS = 3
#: Half-width of the Krawczyk boxes (in the speeds u1_1, u1_2).
KRAWCZYK_RAD = "1e-12"
#: Rotations examined, as multiples of π, and their labels.
ROTATIONS = ((Fraction(1, 4), "π/4"), (Fraction(1, 2), "π/2"), (Fraction(1), "π"))
#: Decimals of the steering rates of the rotation witnesses (exact decimals).
RATE_DECIMALS = 6
#: Rotation solutions collected by the search; the one with the smallest max|θ| is validated.
ROTATION_KEEP = 3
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
    for attempts in range(1, ATTEMPTS + 1):  # noqa: B007  (the count of attempts is returned after the loop)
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
    import numpy as np
    from scipy.optimize import brentq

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

        def xres(a2, a1=a1, T=T, bs=bs):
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


def _decimal(x: Fraction) -> str:
    """The decimal string of a rational with a power-of-ten denominator (exact)."""
    with localcontext() as c:
        c.prec = 60
        return str(Decimal(x.numerator) / Decimal(x.denominator))


def _validate_three_moves(guess, u2s, target) -> dict:
    """Centre by Newton (ball arithmetic), then Krawczyk on the box centre ± KRAWCZYK_RAD.

    ``target = (xt, yt, θt)`` (θt may be an arb ball).  Returns a JSON-able record with the
    decimal controls (``u1_3`` is the centre of its enclosure), the Krawczyk outcome, the rigorous
    ``max|θ|`` bound over the box and the enclosure of the endpoint of the decimal controls.
    """
    start = time.perf_counter()
    mid = refine_three_moves(guess, u2s, target)
    kr = krawczyk_three_moves(mid, (KRAWCZYK_RAD, KRAWCZYK_RAD), u2s, tuple(target) + (0,))
    with flint_ctx.workprec(PREC):
        _, _, a3 = three_move_system(arb(mid[0]), arb(mid[1]), u2s, target)
        u1_3 = a3.mid().str(25, radius=False)
        end = moves_arb([mid[0], mid[1], u1_3], u2s)
        below = arb(kr.theta_max_upper) < arb.pi() / 2
    return {
        "u1": [mid[0], mid[1], u1_3],
        "u2": [str(b) for b in u2s],
        "krawczyk": {
            "box": {
                "center": list(kr.mid),
                "half_width": list(kr.rad),
                "unknowns": ["u1_1", "u1_2"],
                "eliminated": "u1_3 = (θ_target - u1_1 G1 - u1_2 G2)/G3 (heading equation, linear)",
            },
            "K_of_box": list(kr.K),
            "K_inside_box_interior": kr.unique_root,
            "K_disjoint_from_box": kr.no_root,
            "F_at_center": list(kr.F_mid),
            "jacobian_over_box": list(kr.J_box),
            "u1_3_over_box": kr.u1_3,
            "precision_bits": kr.precision_bits,
            "final_phi": {"sum_of_u2": kr.phi_final, "target": kr.phi_target, "equal_exactly": kr.phi_exact},
            "proves": (
                "a unique (u1_1, u1_2) in the box gives xc, yc of the target (Krawczyk); u1_3 from the heading "
                "equation gives θ exactly; the final steering angle is the exact sum of the u2: all four "
                "coordinates of the target are reached exactly"
            ),
            "reaches_target": kr.reaches_target,
        },
        "max_abs_theta_upper": kr.theta_max_upper,
        "max_abs_theta_below_pi_over_2": bool(below),
        "endpoint_of_decimal_controls": [ball_record(c) for c in end],
        "seconds": round(time.perf_counter() - start, 3),
    }


@functools.lru_cache(maxsize=4)
def _lateral_witness(seed: int) -> dict:
    """Seeded search for a lateral 3-move motion inside |θ| < π/2, then its validation (cached per seed)."""
    ctx = Context(n=4, seed=seed)
    start = time.perf_counter()
    records = search_symmetric(ctx.rng("R3-lateral"), float(LATERAL_D), LATERAL_MARGINS, LATERAL_STARTS)
    search_seconds = time.perf_counter() - start
    inside = [r for r in records if r["best"] and r["best"]["max_abs_theta"] < math.pi / 2]
    out = {
        "search": {
            "family": "u2 = (sβ, -2sβ, sβ), β = π/2 - ε rounded to 7 decimals, s = ±1; speeds by fsolve",
            "d": str(LATERAL_D),
            "margins": list(LATERAL_MARGINS),
            "starts_per_margin_and_sign": LATERAL_STARTS,
            "seed": f"{seed}:R3-lateral",
            "seconds": round(search_seconds, 3),
            "results": [
                {
                    "margin": r["margin"],
                    "solutions": r["solutions"],
                    "min_max_abs_theta": None if r["best"] is None else round(r["best"]["max_abs_theta"], 6),
                }
                for r in records
            ],
        },
        "validated": None,
    }
    if not inside:
        return out
    best = min(inside, key=lambda r: r["best"]["max_abs_theta"])["best"]
    u2s = tuple(Fraction(b) for b in best["u2"])
    rec = _validate_three_moves(best["u1"][:2], u2s, (0, LATERAL_D, 0))
    rec["u2"] = [_decimal(b) for b in u2s]
    rec["max_abs_phi"] = _decimal(max(abs(u2s[0]), abs(u2s[0] + u2s[1])))
    out["validated"] = rec
    return out


def _headings_at_move_ends(u1s, u2s) -> list[str]:
    """θ at the end of each move (ball midpoints, 6 digits): what the motion does, for the reader."""
    out = []
    with flint_ctx.workprec(PREC):
        for k in range(1, len(u1s) + 1):
            out.append(f"{float(moves_arb(u1s[:k], u2s[:k])[2].mid()):.6f}")
    return out


@check("R3-lateral")
def check_r3_lateral(ctx: Context) -> Claim:
    """Pure lateral motion with Nc = 3: feasible in natural coordinates; 'requires θ = ±π/2' tested."""
    ctx.progress("lateral: seeded search near |φ| = π/2, then Krawczyk")
    wit = copy.deepcopy(_lateral_witness(ctx.seed))
    val = wit["validated"]
    refl, scal = reflection_symmetry(), wheelbase_scaling()
    certified = bool(val and val["krawczyk"]["reaches_target"] and val["max_abs_theta_below_pi_over_2"])
    replays = {}
    if certified:
        # the symmetries replayed in ball arithmetic on the decimal controls: mirror (d -> -d), wheelbase l = 2
        with flint_ctx.workprec(PREC):
            for name, u1s, u2s, l, yt in (
                (
                    "mirror: u2 -> -u2, target (0, -d, 0, 0)",
                    val["u1"],
                    [str(-Fraction(b)) for b in val["u2"]],
                    1,
                    -LATERAL_D,
                ),
                (
                    "wheelbase l = 2: u1 -> 2 u1, target (0, 2d, 0, 0)",
                    [str(2 * Fraction(a)) for a in val["u1"]],
                    val["u2"],
                    2,
                    2 * LATERAL_D,
                ),
            ):
                end = moves_arb(u1s, u2s, l=l)
                gap = max(abs(e - to) for e, to in zip(end, [arb(0), to_arb(yt), arb(0), arb(0)]))
                replays[name] = {
                    "endpoint_gap_upper": f"{float(gap.upper()) * 1.01:.2e}",  # rounded up
                    "max_abs_theta_upper": upper_decimal(theta_max_abs_arb(u1s, u2s, l=l)),
                }
    counterexample, mechanism = None, None
    feasible = Part(
        "feasible",
        "a pure lateral motion is feasible by the car (7) with Nc = p = 3 held moves",
        "holds" if certified else "unresolved",
        "validated" if certified else None,
        "continuum",
    )
    requires = Part(
        "requires θ = ±π/2",
        "every such motion makes the orientation reach θ = ±π/2 (read: max_t |θ(t)| "
        ">= π/2 for every 3-move sequence reaching (0, d, 0, 0))",
        "fails" if certified else "unresolved",
        "validated" if certified else None,
        "continuum",
    )
    if certified:
        counterexample = {
            "u1": val["u1"],
            "u2": val["u2"],
            "l": "1",
            "Te": "1",
            "endpoint": ["0", str(Decimal(LATERAL_D.numerator) / LATERAL_D.denominator), "0", "0"],
            "max_abs_theta": val["max_abs_theta_upper"],
        }
        margin = math.pi / 2 - float(val["max_abs_phi"])
        heads = _headings_at_move_ends(val["u1"], val["u2"])
        feasible.numbers = {"u1": val["u1"], "u2": val["u2"], "final_phi": val["krawczyk"]["final_phi"]}
        feasible.summary = (
            f"3 held moves reach (0, {LATERAL_D}, 0, 0) exactly (Krawczyk, {PREC}-bit balls; final "
            f"steering angle {val['krawczyk']['final_phi']['sum_of_u2']} exactly)"
        )
        requires.numbers = {
            "max_abs_theta_upper": val["max_abs_theta_upper"],
            "max_abs_phi": val["max_abs_phi"],
            "steering_margin_to_pi_over_2": float(f"{margin:.3e}"),
        }
        requires.summary = (
            f"the same motion has max|θ| <= {val['max_abs_theta_upper']} < π/2 (steering up to "
            f"|φ| = {val['max_abs_phi']}, within {margin:.1e} of π/2)"
        )
        summary = (
            f"validated counterexample: {feasible.summary}, and {requires.summary}; by the exact reflection "
            f"and wheelbase symmetries also (0, -d) and every l (d -> l d)"
        )
        mechanism = (
            f"the counterexample steers to |φ| = {val['max_abs_phi']} (within {margin:.1e} of π/2), where the "
            f"car turns almost on the spot: θ at the ends of its moves is {', '.join(heads)}, with speeds "
            f"u1 = {', '.join(f'{float(a):.4g}' for a in val['u1'])}"
        )
    elif val:
        summary = "the search proposed a lateral motion with max|θ| < π/2, but the Krawczyk test did not certify it"
    else:
        summary = "no lateral motion with max|θ| < π/2 found by the search (which proves nothing)"
    return Claim(
        id="R3-lateral",
        ref="Remark 3 (lateral motion along X4 = [X1,[X1,X2]])",
        statement="Any translation along g\\g2, a pure transversal motion (along X4 = (0,0,0,1)), is clearly feasible "
        "by a car-like vehicle (3),(7) with Nc = p = 3, but it requires that the orientation reach values forbidden "
        "by (8) (θ = ±π/2).",
        reading="car (7), l = 1, three held (u1, u2) moves of Te = 1 from (0,0,0,0) to (0, d, 0, 0), d != 0; two "
        "parts: "
        "'feasible' (one such sequence exists) and 'requires' read as 'every such sequence has max_t |θ(t)| >= π/2', "
        "refuted by one sequence with max|θ| < π/2 whose existence is proved (the second sentence, 'that is why ... "
        "chained form', is R3-why)",
        scope="continuum",
        scope_words="'any translation', 'it requires': every 3-move sequence reaching a lateral target",
        method="seeded double-precision search (graded Gauss-Legendre quadrature, fsolve) in the family "
        "u2 = (sβ, -2sβ, sβ) near β = π/2; then python-flint ball arithmetic: φ, θ in closed form, xc + i yc = "
        "Σ u1_k e^{iΘ_k} ∫_0^1 e^{i u1_k g_k(t)} dt enclosed by acb.integral (branch cut of log checked), the "
        "Jacobian by differentiating under the integral with the speeds as balls over the box, Krawczyk test "
        "K(X) ⊂ int X (unique root) for (xc, yc), θ by the exact elimination of u1_3, the final φ as the exact sum "
        "of the u2; max|θ| bounded over the box at move ends and where φ = 0; symmetries "
        "(reflection, wheelbase scaling) by exact symbolic push-forward of (7)",
        sizes={
            "n": 4,
            "Nc": [3],
            "d": str(LATERAL_D),
            "l": "1 (any l by scaling)",
            "search_margins": list(LATERAL_MARGINS),
            "krawczyk_half_width": KRAWCZYK_RAD,
        },
        evidence={
            "summary": summary,
            "parts": [feasible.to_json(), requires.to_json()],
            "counterexample": counterexample,
            "validation": val,
            "search": wit["search"],
            "symmetries": {
                "reflection (xc,-yc,-θ,-φ), u2 -> -u2: d -> -d, same max|θ|": refl,
                "scaling (xc/l, yc/l, θ, φ), u1 -> u1/l: wheelbase l -> 1, d -> d/l": scal,
                "replayed on the counterexample (ball arithmetic, decimal controls)": replays,
            },
            "map": "not part of this claim: where such motions exist is mapped numerically by "
            "benchmarks/bench_remark3_map.py (its recording is on the Benchmarks page)",
            "mechanism": mechanism,
            "not_covered": "only the one counterexample and its mirror images are proved; no statement is proved "
            "about which (d, φ) admit one",
        },
    )


@functools.lru_cache(maxsize=1)
def _rotation_cover():
    """The validated cover of every angle in [0, π] (deterministic, seed-free: computed once per process)."""
    start = time.perf_counter()
    covers = every_rotation()
    return [c.to_json() for c in covers], all(c.complete for c in covers), round(time.perf_counter() - start, 2)


def _cover_source(covers: list) -> str:
    """Where the boxes came from, per family: each was tested here either way."""
    said = {
        "recorded": f"the boxes recorded in liealg/car/{RECORDED}, each tested again",
        "computed": "the boxes found by continuation here",
    }
    sources = [c["source"] for c in covers]
    if len(set(sources)) == 1:
        return said[sources[0]]
    return "; ".join(f"family {k + 1}: {said[src]}" for k, src in enumerate(sources))


def _chained_every_rotation() -> tuple:
    """Chained form (9), n = 4, Nc = 3: v = (1, -2, 1) and w solving A(v) w = (0, 1, 0); then (v, c w) reaches
    (0, 0, c, 0) for every c, checked in Q[c] (s is linear in w for fixed v, and s_1 = sum v = 0)."""
    from sympy import QQ
    from sympy.polys.rings import ring

    vs = [Fraction(1), Fraction(-2), Fraction(1)]
    ws = solve_exact(w_matrix(vs, 4), [0, 1, 0])
    if ws is None:
        return vs, None, False
    R, cc = ring("c", QQ)
    end = endpoint(
        [R(QQ(v.numerator, v.denominator)) for v in vs], [cc * QQ(w.numerator, w.denominator) for w in ws], n=4
    )
    return vs, ws, end == [R.zero, R.zero, cc, R.zero]


@check("R3-rotation")
def check_r3_rotation(ctx: Context) -> Claim:
    """Pure rotation with Nc = 3 in any coordinates: every angle, chained (exact) and natural (validated cover)."""
    vs, ws, chained_ok = _chained_every_rotation()
    ctx.progress("rotation: the parametric Krawczyk cover of every angle in [0, π]")
    covers, covered, cover_seconds = _rotation_cover()
    inside = all(steering_inside(f) for f in FAMILIES)
    refl = reflection_symmetry()
    # replayable witnesses at three angles (decimal controls any ODE solver can replay)
    natural = {}
    for k, (mult, label) in enumerate(ROTATIONS):
        ctx.progress(f"rotation Δθ = {label}: search and Krawczyk")
        dth = float(mult) * math.pi
        sols, attempts = _search(ctx, f"R3-rotation:{k}", (0.0, 0.0, dth, 0.0), ROTATION_KEEP)
        entry = {"attempts": attempts, "found": len(sols)}
        if sols:
            sol = min(sols, key=lambda s: s[3])  # the one with the smallest max|θ|
            q = 10**RATE_DECIMALS
            b1, b2 = (Fraction(round(b * q), q) for b in sol[1][:2])
            u2s = (b1, b2, -(b1 + b2))
            with flint_ctx.workprec(PREC):
                target = (0, 0, arb.pi() * arb(mult.numerator) / mult.denominator)
                rec = _validate_three_moves(sol[0][:2], u2s, target)
            rec["u2"] = [_decimal(b) for b in u2s]
            rec["target"] = ["0", "0", label, "0"]
            entry["witness"] = rec
            entry["certified"] = rec["krawczyk"]["K_inside_box_interior"]
        else:
            entry["certified"] = False
        natural[label] = entry
    witnesses_ok = all(e["certified"] for e in natural.values())
    boxes = sum(c["boxes"] for c in covers)
    chained = Part(
        "chained coordinates",
        "in the chained form (9) every rotation (0, 0, c, 0) is reached by three held "
        "(v, w) moves (x3 = tan θ: every |Δθ| < π/2)",
        "holds" if chained_ok else "fails",
        "exact",
        "continuum",
        numbers={"v": [str(x) for x in vs], "w_for_c_=_1": None if ws is None else [str(x) for x in ws]},
        summary=f"v = (1, -2, 1), w = c ({', '.join(str(x) for x in ws) if ws else '?'}) reaches (0, 0, c, 0) "
        f"for every c (checked in Q[c])",
    )
    every = Part(
        "natural coordinates, every angle",
        "in natural coordinates (7) every rotation (0, 0, Δθ, 0), Δθ in "
        "[-π, π], is reached by three held (u1, u2) moves",
        "holds" if covered and inside and refl else "unresolved",
        "validated" if covered and inside and refl else None,
        "continuum",
        numbers={
            "families": covers,
            "boxes": boxes,
            "steering_inside_(-π/2, π/2)": inside,
            "reflection_symmetry": refl,
            "seconds": cover_seconds,
        },
        summary=(
            f"[0, π] covered by {boxes} parametric Krawczyk boxes ({len(covers)} families of exact rates, "
            f"{COVER_PREC}-bit balls; {_cover_source(covers)}): for every Δθ in each interval a unique exact solution "
            f"in its box, final φ = 0 exactly; [-π, 0) by the exact reflection u2 -> -u2; Δθ = 0 by the zero moves"
        )
        if covered
        else f"the cover stopped at {min(c['covered_to'] for c in covers):.4f}",
    )
    witnesses = Part(
        "replayable witnesses",
        "three rotations with decimal controls any ODE solver can replay",
        "holds" if witnesses_ok else "unresolved",
        "validated" if witnesses_ok else None,
        "instance",
        numbers={k: e["certified"] for k, e in natural.items()},
        summary=f"Δθ = {', '.join(natural)}: an exact 3-move solution in a box of half-width {KRAWCZYK_RAD}",
    )
    parts = [chained, every, witnesses]
    summary = "; ".join(f"{p.name}: {p.status} ({p.summary})" for p in parts)
    return Claim(
        id="R3-rotation",
        ref="Remark 3 (rotation along X3 = [X1,X2])",
        statement="Any motion along g2\\g1 (along X3 = [X1, X2] = (0, 0, -1, 0)), i.e. a pure rotation around the "
        "location "
        "of the rear wheels, can be achieved with Nc = 3, whatever the coordinate system the car-like vehicle is "
        "written in.",
        reading="the two coordinate systems of the paper, one part each: (a) chained form (9): three held (v, w) moves "
        "from 0 to (0, 0, c, 0), every c (= tan Δθ); (b) natural coordinates (7), l = 1: three held (u1, u2) moves "
        "from "
        "(0,0,0,0) to (0, 0, Δθ, 0) for every Δθ in [-π, π]; (c) three witnesses with decimal controls, for replay",
        scope="continuum",
        scope_words="'any motion along g2\\g1', 'whatever the coordinate system': every angle, in both coordinate "
        "systems",
        method="(a) exact: w solves A(v) w = (0, 1, 0) over QQ with v = (1, -2, 1), then (v, c w) replayed with the "
        "group "
        "law in Q[c]; (b) the speeds scaled by the angle, u1 = Δθ â, make the position equations analytic in Δθ "
        "(liealg.car.rotation); a parametric Krawczyk test (centred in Δθ, Jacobian in ball arithmetic by python-flint "
        "acb.integral) over a chain of angle intervals covering [0, π], each box proposed by a floating-point "
        "continuation; negative angles by the exact reflection symmetry; (c) double-precision search from seeded "
        "random "
        f"starts, steering rates rounded to {RATE_DECIMALS} exact decimals, Newton and a Krawczyk test",
        sizes={
            "n": 4,
            "Nc": [3],
            "delta_theta": "every angle in [-π, π]",
            "witnesses": [label for _, label in ROTATIONS],
            "krawczyk_half_width": KRAWCZYK_RAD,
        },
        evidence={
            "summary": summary,
            "parts": [p.to_json() for p in parts],
            "chained_witness": {
                "v": [str(x) for x in vs],
                "w": None if ws is None else [str(x) for x in ws],
                "target": ["0", "0", "1", "0"],
                "replayed": chained_ok,
                "every_c": chained_ok,
            },
            "cover": covers,
            "natural": natural,
            "not_covered": "chained coordinates cover only |Δθ| < π/2 (x3 = tan θ); l = 1 (other l by the wheelbase "
            "scaling of R3-lateral's symmetries); the paper's other possible coordinate systems are not enumerated",
        },
    )


#: The chained system and horizon of R3-why: Nc = 3 held (v, w) moves of the (2,4) chained form (9).
WHY_N, WHY_NC = 4, 3


@check("R3-why")
def check_r3_why(ctx: Context) -> Claim:
    """'That is why' the lateral motion is impossible in chained form with Nc = 3: is the inference valid?"""
    ctx.progress("why: feedback (8) along held moves, Groebner and node-polynomial certificates, lateral witness")
    import sympy as sp

    fb = feedback_rates_along_held_move()
    xc, yc, th, ph = fb["coords"]
    u1, u2 = fb["inputs"]
    point = {th: sp.pi / 4, ph: sp.pi / 4, u1: 1, u2: 0}
    dv_at = sp.simplify(fb["dv_dt"].subs(point))
    dw_at = sp.simplify(fb["dw_dt"].subs({th: 0, ph: sp.pi / 4, u1: 1, u2: 0}))
    back = speed_rate_along_held_chained_move()
    held_differ = bool(fb["dv_dt_closed_form_holds"] and dv_at != 0 and dw_at != 0 and back["closed_form_holds"])
    # the conclusion, two exact routes: Groebner basis {1}, and the node-polynomial identity s_4 = sum c_k s_k
    gb = [str(g) for g in groebner_certificate(WHY_N, WHY_NC)]  # strings: the evidence is JSON
    R, cof = nullstellensatz_certificate(WHY_N, WHY_NC)
    identity = check_nullstellensatz(WHY_N, WHY_NC, cof, R)
    kernel = _chained_kernel_identity()
    wit = copy.deepcopy(_lateral_witness(ctx.seed))
    val = wit["validated"]
    certified = bool(val and val["krawczyk"]["reaches_target"] and val["max_abs_theta_below_pi_over_2"])
    chart = car_chained_coordinates(1)
    d = sp.Rational(LATERAL_D.numerator, LATERAL_D.denominator)
    image = [sp.nsimplify(e) for e in chart.subs({xc: 0, yc: d, th: 0, ph: 0})]
    image_ok = image == [0, 0, 0, d]
    conclusion_ok = gb == ["1"] and identity
    conclusion = Part(
        "conclusion",
        f"this motion is impossible for the car in the chained form (6) with Nc = {WHY_NC} (read: no "
        f"{WHY_NC} held (v, w) moves of (9) reach (0, 0, 0, d), d != 0)",
        "holds" if conclusion_ok else "fails",
        "exact",
        "continuum",
        numbers={
            "groebner_basis_of_(s1,s2,s3,s4-1)": gb,
            "node_polynomial_identity_s4_=_sum_ck_sk": identity,
            "cofactors": [str(c.as_expr()) if hasattr(c, "as_expr") else str(c) for c in cof],
            "kernel_identity_w_=_lambda_v": kernel,
            "Nc": WHY_NC,
            "n": WHY_N,
        },
        summary=(
            f"Groebner basis of (s1, s2, s3, s4 - 1) = {{{', '.join(gb)}}} and s_4 = c_1 s_1 + c_2 s_2 + c_3 s_3 "
            f"identically in Q[v, w] ({'checked' if identity else 'NOT checked'} by expansion): no complex, hence "
            f"no real, sequence of {WHY_NC} moves reaches (0, 0, 0, 1) (s is linear in w, so d = 1 covers every "
            f"d != 0)"
        ),
    )
    inference = Part(
        "inference",
        "'that is why': the reason is that the lateral motion requires θ = ±π/2, where (8) is singular",
        "fails" if (held_differ and certified and image_ok) else "unresolved",
        "validated" if (held_differ and certified and image_ok) else None,
        "continuum",
        numbers={
            "premise_false": certified,
            "max_abs_theta_upper": None if not val else val["max_abs_theta_upper"],
            "held_moves_differ": held_differ,
            "chained_image_of_target": [str(e) for e in image],
        },
        summary=(
            "the premise is false (R3-lateral's validated counterexample: max|θ| <= "
            f"{val['max_abs_theta_upper'] if val else '?'} < π/2; its chained image goes from 0 to "
            f"({', '.join(str(e) for e in image)}) inside the chart), and held (u1, u2) moves are not held (v, w) "
            f"moves under (8) (dv/dt = -u1² sin θ tan φ, exact)"
        ),
    )
    correction = None
    if conclusion_ok:
        correction = (
            f"The lateral motion is impossible for the chained form (9) with Nc = {WHY_NC} because Nc = {WHY_NC} "
            f"< n = {WHY_N} (Proposition 1), whatever θ does: {conclusion.summary}"
        )
    summary = (
        f"conclusion: {conclusion.status} ({conclusion.summary}); inference: {inference.status} ({inference.summary})"
    )
    return Claim(
        id="R3-why",
        ref="Remark 3 (the inference to the chained form (6))",
        statement="That is why this motion is impossible to achieve for the car modeled in the chained form (6) with "
        "Nc = 3.",
        reading="'this motion' = the pure lateral motion, in chained coordinates (8) the target (0, 0, 0, d); two "
        "parts: "
        "the conclusion (no three held (v, w) moves of (9) reach (0,0,0,d)) and the inference (the natural-coordinate "
        "fact that a lateral 3-move motion requires θ = ±π/2, where (8) is singular, is the reason). The claim holds "
        "only if both do; corrected when the conclusion holds for another reason",
        correction=correction,
        scope="continuum",
        scope_words="'impossible': no control sequence of 3 moves at all",
        method="(i) exact symbolic Lie derivatives of the feedback (8) along (7) with (u1, u2) held, and of u1 along "
        "(9) "
        "with (v, w) held, evaluated at exact points; (ii) Groebner basis over QQ and the node-polynomial identity "
        "(liealg.chained.unreachability, expanded) for n = 4, Nc = 3; (iii) the validated counterexample of R3-lateral "
        "(Krawczyk) and the exact chained image of its endpoint",
        sizes={"n": WHY_N, "Nc": [WHY_NC], "d": str(LATERAL_D)},
        evidence={
            "summary": summary,
            "parts": [conclusion.to_json(), inference.to_json()],
            "conclusion_chained_impossible": {
                "groebner_basis_n4_nc3": gb,
                "holds": conclusion_ok,
                "node_polynomial_identity": identity,
                "reason": f"Proposition 1: Nc = {WHY_NC} < n = {WHY_N} held (v, w) moves "
                "cannot make s surjective; no role for θ (the chained system (9) is global)",
            },
            "held_moves_differ": {
                "dv_dt_along_held_u": str(fb["dv_dt"]),
                "closed_form -u1**2*sin(theta)*tan(phi) holds": fb["dv_dt_closed_form_holds"],
                "dv_dt_at_theta=phi=pi/4,u1=1": str(dv_at),
                "dw_dt_at_theta=0,phi=pi/4,u1=1,u2=0": str(dw_at),
                "du1_dt_along_held_vw": str(back["du1_dt"]),
                "closed_form_holds": back["closed_form_holds"],
                "consequence": "a natural 3-move sequence is a chained sequence with non-constant (v, w) and "
                "conversely, "
                "so the natural-coordinate statement (whatever its truth) is about other input sequences than the "
                "chained one",
            },
            "premise_false": {
                "lateral_counterexample_certified": certified,
                "max_abs_theta_upper": None if not val else val["max_abs_theta_upper"],
                "chained_image_of_target": [str(e) for e in image],
            },
        },
    )
