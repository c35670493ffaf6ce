"""Section V: the four simulations, the control-horizon sweep, Remark 4, and Section IV, point 6.

Every claim here is about the (2,5) chained system of Section V (``n = 5`` whatever ``--n`` is;
the sizes say so).  The closed loops are run by :func:`liealg.nmpc.simulate` on the exact
discrete model (perfect model, so the IMC correction is zero), 40 sampling periods, first step
by the first-step search of :func:`liealg.nmpc.first_search` (the settings' seeded random
plans, the zero plan and the exact-steering plans, the lowest refined), then warm starts by
shifting.  The runs are shared by the claims of one process (a bounded in-memory cache, never on
disk).

A sentence that asserts several things is split into parts (``evidence["parts"]``, see
:func:`paper_checks.claim.compose`); a claim holds only if every part does.  Thresholds are part
of the reading, and each part says over which thresholds its verdict stands:

- *reached*: ``||x(40)|| <= REACHED`` (the initial errors have norm 1 and 0.85), reported over
  :data:`REACHED_RANGE`;
- a constraint is *met* when its largest violation, between samples included (exact extrema of
  the polynomial trajectories, :func:`liealg.nmpc.interval_max_abs`), is ``<= MET``, reported over
  :data:`MET_RANGE`;
- Remark 4's *about 3*: a ratio in ``[3/R4_BAND, 3 R4_BAND]``, reported over :data:`R4_BAND_RANGE`.
"""

from __future__ import annotations

import functools
import math
import time
from fractions import Fraction

import numpy as np

from liealg.chained.group import trajectory
from liealg.chained.steering import steer
from liealg.nmpc import MULTISTART as SCHEDULE_MULTISTART
from liealg.nmpc import (
    MULTISTART_STEERED,
    PAPER_X0,
    NMPCSettings,
    first_search,
    paper_settings,
    predict,
    simulate,
    solve,
    stationary_zero_plan,
)

from .claim import Claim, Context, Part, check

#: Dimension of Section V.
N = 5
#: Control horizons of the sweep.
NC_TABLE = (1, 2, 3, 4, 5, 6, 10)
#: Closed-loop length (sampling periods).
STEPS = 40
#: Residual checkpoints of the table.
CHECKPOINTS = (10, 20, 40)
#: "Reached" threshold on ||x(40)||, and the range of thresholds over which each verdict is reported.
REACHED = 1e-4
REACHED_RANGE = (1e-5, 1e-3)
#: Largest violation counted as "met", and its reported range.
MET = 1e-9
MET_RANGE = (1e-12, 1e-6)
#: "Converged" for the time of convergence (S2's "a bit longer"), and the thresholds it is also read at.
CONVERGED = 1e-2
CONVERGED_RANGE = (1e-1, 1e-2, 1e-3)
#: Random starts of the first-step search: ``None``, the settings' schedule
#: (:meth:`liealg.nmpc.NMPCSettings.random_starts`: 24, or 8 when Nc >= n + 3).
MULTISTART = NMPCSettings().multistart

MULTISTART_TEXT = (
    str(MULTISTART)
    if MULTISTART is not None
    else f"{SCHEDULE_MULTISTART} (Nc < n + 3) or {MULTISTART_STEERED} (Nc >= n + 3)"
)

#: Axis ranges of the panels of Fig. 2 (read from the paper text): states (a-d), controls (e-h).
FIG2_RANGES = {1: ((-2, 8), (-4, 6)), 2: ((-5, 20), (-2, 2)), 3: ((-4, 4), (-2, 2)), 4: ((-4, 4), (-2, 2))}


@functools.lru_cache(maxsize=48)
def _run(sim: int, nc: int, seed: int):
    """The closed loop of simulation ``sim`` with control horizon ``nc`` (cached: the claims share it)."""
    s = paper_settings(sim, Nc=nc, multistart=MULTISTART, seed=seed)
    return simulate(s, PAPER_X0[sim], STEPS)


def _steps_to(cl, tol: float):
    return next((k for k in range(len(cl.x)) if cl.residual(k) <= tol), None)


def _summary(cl) -> dict:
    return {
        "residual": {str(k): float(f"{cl.residual(k):.3e}") for k in CHECKPOINTS},
        "steps_to_1e-2": _steps_to(cl, 1e-2),
        "max_abs_u": round(float(np.max(np.abs(cl.u))), 4),
        "max_abs_x_between_samples": round(float(np.max(cl.between_samples_max_abs())), 4),
        "max_violation": float(f"{cl.max_violation():.3e}"),
        "failures": len(cl.failures()),
        "failed_steps": [f["step"] for f in cl.failures()],
        "median_solve_ms": round(1e3 * float(np.median([r.seconds for r in cl.reports])), 3),
        "first_cost": float(f"{cl.reports[0].cost:.6g}"),
    }


def _table(ctx: Context, sim: int) -> dict:
    out = {}
    for nc in NC_TABLE:
        ctx.progress(f"simulation {sim}, Nc = {nc}")
        out[str(nc)] = _summary(_run(sim, nc, ctx.seed))
    return out


def _sizes(ctx: Context) -> dict:
    return {"n": N, "n_asked": ctx.n, "Np": 10, "Nc": list(NC_TABLE), "steps": STEPS}


# ------------------------------------------------------------------------------------------------
# thresholds: a part "value <= threshold" and the thresholds over which its verdict stands
# ------------------------------------------------------------------------------------------------


def at_most(value: float, threshold: float, stated: tuple) -> dict:
    """Numbers of the test ``value <= threshold`` with its sensitivity to the threshold.

    The test holds for every threshold ``>= value``; over the ``stated`` range ``(lo, hi)`` its
    verdict at ``threshold`` stands when ``value`` is not inside ``(lo, hi]``.

    Examples
    --------
    >>> r = at_most(3.9e-7, 1e-4, (1e-5, 1e-3))
    >>> r["holds"], r["holds_for_thresholds_from"], r["stands_over_stated_range"]
    (True, 3.9e-07, True)
    >>> at_most(6.5e-5, 1e-4, (1e-5, 1e-3))["stands_over_stated_range"]
    False
    """
    lo, hi = stated
    return {
        "value": value,
        "threshold": threshold,
        "holds": bool(value <= threshold),
        "holds_for_thresholds_from": value,
        "stated_range": [lo, hi],
        "stands_over_stated_range": bool(not (lo < value <= hi)),
    }


def _range_words(t: dict) -> str:
    lo, hi = t["stated_range"]
    if t["stands_over_stated_range"]:
        return f"stands for every threshold in [{lo:g}, {hi:g}]"
    return f"changes at {t['value']:.2g}, inside [{lo:g}, {hi:g}]"


def _converges_part(sim: int, row: dict) -> Part:
    r = row["residual"]["40"]
    t = at_most(r, REACHED, REACHED_RANGE)
    return Part(
        "converges",
        f"the state converges to the target (read: ||x(40)|| <= {REACHED:g})",
        "holds" if t["holds"] else "fails",
        "numerical",
        "instance",
        numbers={**t, "residual": row["residual"], "failed_solves": row["failures"]},
        summary=f"||x(10)|| = {row['residual']['10']:.1e}, ||x(40)|| = {r:.1e} "
        f"({'reached' if t['holds'] else 'NOT reached'} at {REACHED:g}; {_range_words(t)})",
    )


def _met_part(row: dict) -> Part:
    t = at_most(row["max_violation"], MET, MET_RANGE)
    return Part(
        "constraints",
        f"the constraints are satisfied (read: largest violation, between samples too, <= {MET:g})",
        "holds" if t["holds"] else "fails",
        "numerical",
        "instance",
        numbers=t,
        summary=f"largest violation {row['max_violation']:.1e} ({'met' if t['holds'] else 'VIOLATED'} at "
        f"{MET:g}; {_range_words(t)})",
    )


_METHOD = (
    "closed loop of the NMPC (liealg.nmpc.simulate) on the exact discrete model: "
    "Levenberg-Marquardt with analytic Jacobian (steps exact on the box of the bounds on v, w), "
    "SLSQP with analytic gradients where state bounds "
    f"bind; first step by the first-step search (liealg.nmpc.first_search: zero plan, exact-steering plans "
    f"when Nc >= 5, {MULTISTART_TEXT} seeded random plans, the lowest refined); residual ||x(k)||_2"
)


def _reading(sim: int) -> str:
    constraints = {
        1: "no constraints",
        2: "|v|, |w| <= 2",
        3: "|v|, |w| <= 2 and |x_i| <= 4 (also between samples)",
        4: "|v|, |w| <= 2 and |x_i| <= 4 (also between samples)",
    }[sim]
    return (
        f"x0 = {PAPER_X0[sim]}, target 0, Te = 1, Np = 10, Nc = 5, alpha = 5, Q(1) = I, {constraints}; "
        f"moves after Nc held at the last free move. Converges := ||x(40)|| <= {REACHED:g} (verdict also "
        f"reported over [{REACHED_RANGE[0]:g}, {REACHED_RANGE[1]:g}]); constraints met := largest violation "
        f"<= {MET:g} (reported over [{MET_RANGE[0]:g}, {MET_RANGE[1]:g}]). Each assertion of the sentence is a "
        f"part; the claim holds only if every part holds."
    )


def _holds_instead(parts: list[Part], primary: tuple) -> str | None:
    """What holds instead of a sentence some of whose secondary parts fail (``None`` if a primary part fails)."""
    if any(p.status != "holds" for p in parts if p.name in primary) or all(p.status == "holds" for p in parts):
        return None
    held = [p.summary for p in parts if p.status == "holds"]
    instead = [p.numbers["instead"] for p in parts if p.status != "holds"]
    return "; ".join(instead) + "; what holds: " + "; ".join(held)


def _sim_claim(ctx: Context, sim: int, statement: str, scope_words: str, extra_parts=None) -> Claim:
    table = _table(ctx, sim)
    row = table["5"]
    parts = [_converges_part(sim, row)]
    if sim >= 2:
        parts.append(_met_part(row))
    if extra_parts:
        parts += extra_parts(table)
    correction = _holds_instead(parts, ("converges", "constraints"))
    floor = row["residual"]["40"]
    summary = (
        "Nc = 5: "
        + "; ".join(f"{p.name}: {p.status} ({p.summary})" for p in parts)
        + f"; {row['failures']} failed solve(s); the residual stalls at a floor ~{floor:.0e} (claim IV.6-floor)"
    )
    evidence = {
        "summary": summary,
        "parts": [p.to_json() for p in parts],
        "nc5": row,
        "table": table,
        "fig2_axis_ranges_paper": {"states": FIG2_RANGES[sim][0], "controls": FIG2_RANGES[sim][1]},
    }
    return Claim(
        id=f"S{sim}",
        ref=f"Section V, simulation {sim}, Fig. 2({'abcd'[sim - 1]}),({'efgh'[sim - 1]})",
        statement=statement,
        reading=_reading(sim),
        scope="instance",
        scope_words=scope_words,
        correction=correction,
        method=_METHOD,
        sizes=_sizes(ctx),
        evidence=evidence,
    )


@check("S1")
def check_s1(ctx: Context) -> Claim:
    return _sim_claim(
        ctx,
        1,
        "With Nc = 5, in accordance with Proposition 1, the control strategy is able to "
        "determine a control sequence such that the full-state converges to the desired full-state.",
        "one simulation from a given initial state: 'the initial state is (0, 0, 0, 0, 1)'",
    )


def _s2_parts(ctx: Context):
    def parts(table):
        s1, s2 = _run(1, 5, ctx.seed), _run(2, 5, ctx.seed)
        by_tol = {f"{tol:g}": {"S1": _steps_to(s1, tol), "S2": _steps_to(s2, tol)} for tol in CONVERGED_RANGE}
        longer = {k: (v["S2"] or math.inf) > (v["S1"] or math.inf) for k, v in by_tol.items()}
        main = by_tol[f"{CONVERGED:g}"]
        ok = longer[f"{CONVERGED:g}"]
        stands = len(set(longer.values())) == 1
        steps_words = f"{main['S2']} steps to {CONVERGED:g} against {main['S1']} in S1"
        slower = Part(
            "a_bit_longer",
            f"the time of convergence is a bit longer (read: more steps than S1 to ||x|| <= {CONVERGED:g})",
            "holds" if ok else "fails",
            "numerical",
            "instance",
            numbers={
                "threshold": CONVERGED,
                "steps_to_threshold": by_tol,
                "longer_at": longer,
                "stands_over_thresholds": stands,
                "S1_steps_to_1e-2": main["S1"],
                "S2_steps_to_1e-2": main["S2"],
                "instead": f"the convergence is not longer ({steps_words})",
            },
            summary=f"{steps_words} (the same verdict at every threshold of {list(CONVERGED_RANGE)}: {stands})",
        )
        x1, x2 = (table_row["max_abs_x_between_samples"] for table_row in (_summary(s1), table["5"]))
        u1 = _summary(s1)["max_abs_u"]
        larger = Part(
            "state_amplitude_greater",
            "the amplitude of the state evolution is also greater (read: max_t |x_i(t)| "
            "over the run, between samples, above S1's)",
            "holds" if x2 > x1 else "fails",
            "numerical",
            "instance",
            numbers={
                "S1_max_abs_x": x1,
                "S2_max_abs_x": x2,
                "S1_max_abs_u": u1,
                "instead": f"the state amplitude is {'not greater' if x2 == x1 else 'smaller'} (max|x| {x2} against "
                f"{x1} in S1, whose first-step optimum has |v| up to {u1})",
            },
            summary=f"max|x| {x2} against {x1} in S1",
        )
        return [slower, larger]

    return parts


@check("S2")
def check_s2(ctx: Context) -> Claim:
    return _sim_claim(
        ctx,
        2,
        "Controls constrained to +-2: the convergence is still obtained while the control "
        "constraints are satisfied; the time of convergence is a bit longer and the amplitude "
        "of the state evolution is also greater.",
        "one simulation from a given initial state ('simulation 2'), compared with simulation 1",
        _s2_parts(ctx),
    )


@check("S3")
def check_s3(ctx: Context) -> Claim:
    return _sim_claim(
        ctx,
        3,
        "The state variables are also constrained to +-4. The control objective is always achieved.",
        "one simulation from a given initial state ('in Fig. 2(c) and 2(g)')",
    )


@check("S4")
def check_s4(ctx: Context) -> Claim:
    return _sim_claim(
        ctx,
        4,
        "From a different initial state (0.2, -0.6, 0.25, -0.3, 0.5), the control strategy "
        "finds a control sequence satisfying the same constraints and the task.",
        "one simulation from a given initial state: 'from a different initial state (0.2, ...)'",
    )


def short_verdict_by_threshold(r_short: dict, r5: float) -> dict:
    """S1-short against the threshold: it holds iff no Nc < 5 reaches it, i.e. for thresholds below the
    smallest short-horizon residual; the paper's contrast with Nc = 5 (reached) holds in between.

    Examples
    --------
    >>> short_verdict_by_threshold({"3": 2.6e-4, "4": 6.5e-5}, 3.9e-7)["holds_below"]
    6.5e-05
    """
    m = min(r_short.values())
    return {"holds_below": m, "corrected_from": m, "contrast_with_nc5_holds_in": [r5, m] if r5 < m else None}


@check("S1-short")
def check_s1_short(ctx: Context) -> Claim:
    table = {sim: _table(ctx, sim) for sim in (1, 2, 3, 4)}
    short = [nc for nc in NC_TABLE if nc < 5]
    r1 = {nc: table[1][str(nc)]["residual"]["40"] for nc in NC_TABLE}
    reached = {sim: [nc for nc in short if table[sim][str(nc)]["residual"]["40"] <= REACHED] for sim in table}
    far = {sim: [nc for nc in short if table[sim][str(nc)]["residual"]["40"] > 1e-2] for sim in table}
    floor5 = {sim: table[sim]["5"]["residual"]["40"] for sim in table}
    parts = []
    for nc in short:
        t = at_most(r1[nc], REACHED, REACHED_RANGE)
        parts.append(
            Part(
                f"Nc={nc}",
                f"with Nc = {nc} the final position is not reached (read: ||x(40)|| > {REACHED:g})",
                "fails" if t["holds"] else "holds",
                "numerical",
                "instance",
                numbers=t,
                summary=f"||x(40)|| = {r1[nc]:.1e}",
            )
        )
    by_tau = short_verdict_by_threshold({str(nc): r1[nc] for nc in short}, r1[5])
    above5 = all(r1[nc] > r1[5] for nc in short)
    instead = Part(
        "instead: floors above Nc = 5",
        "every Nc < 5 ends with a larger residual than Nc = 5",
        "holds" if above5 else "fails",
        "numerical",
        "instance",
        numbers={"residual_40": {str(nc): r1[nc] for nc in NC_TABLE}},
        summary=", ".join(f"{r1[nc]:.1e} (Nc={nc})" for nc in short) + f" against {r1[5]:.1e} with Nc = 5",
    )
    correction = None
    if reached[1] and above5:
        lo_hi = by_tau["contrast_with_nc5_holds_in"]
        correction = (
            f"With Nc < 5 the receding-horizon loop still approaches the target: in simulation 1, "
            f"||x(40)|| = {instead.summary}; Nc in {reached[1]} reach {REACHED:g}"
            + (f", Nc in {far[1]} stay above 1e-2" if far[1] else "")
            + (
                f". 'Not reached' holds with a threshold below {by_tau['holds_below']:.2g}, and the paper's "
                f"contrast (Nc = 5 reaches, Nc < 5 does not) for thresholds in [{lo_hi[0]:.2g}, {lo_hi[1]:.2g})"
                if lo_hi
                else ""
            )
            + " (one optimisation cannot reach the target with Nc < 5: claim P1-necessary)"
        )
    rows = "; ".join(
        f"Nc={nc}: " + ", ".join(f"{table[1][str(nc)]['residual'][str(k)]:.1e}" for k in CHECKPOINTS) for nc in NC_TABLE
    )
    return Claim(
        id="S1-short",
        ref="Section V, simulation 1",
        statement="With Nc < 5, the final position is not reached.",
        reading=(
            f"simulation 1 (and, as evidence, 2-4) with Nc in {short}, one part per Nc: not reached := "
            f"||x(40)|| > {REACHED:g}; holds if no Nc < 5 reaches it in simulation 1. The verdict against the "
            f"threshold: holds below {by_tau['holds_below']:.2g}, corrected from there on"
        ),
        correction=correction,
        scope="instance",
        scope_words="'with Nc < 5' in simulation 1: the control horizons 1..4 of one given simulation",
        method=_METHOD,
        sizes=_sizes(ctx),
        evidence={
            "summary": (
                f"S1 residual after 10, 20, 40 steps: {rows}. "
                + (f"Nc = {reached[1]} reach {REACHED:g} (the claim fails for them); " if reached[1] else "")
                + f"Nc = {far[1]} stay above 1e-2; the verdict holds for "
                f"thresholds below {by_tau['holds_below']:.2g} and is corrected from there on"
            ),
            "parts": [p.to_json() for p in parts + [instead]],
            "threshold": REACHED,
            "verdict_by_threshold": by_tau,
            "reached_1e-4": {str(k): v for k, v in reached.items()},
            "above_1e-2": {str(k): v for k, v in far.items()},
            "floor_nc5": {str(k): v for k, v in floor5.items()},
            "table": {f"S{sim}": {nc: table[sim][nc]["residual"] for nc in table[sim]} for sim in table},
        },
    )


# ------------------------------------------------------------------------------------------------
# Remark 4: the load with Nc = Np against Nc = p + 1 = 5
# ------------------------------------------------------------------------------------------------
R4_STEPS = 12
#: States of the cold reading: x(1..R4_COLD) of the Nc = 5 closed loop (the transient, where the
#: solves are long; each cold BFGS solve from the zero plan costs thousands of evaluations).
R4_COLD = 6
#: "About 3": a ratio in [3/R4_BAND, 3 R4_BAND]; the verdict is reported for every band factor in R4_BAND_RANGE.
R4_BAND = 1.5
R4_BAND_RANGE = (1.25, 2.0)
R4_LOW, R4_HIGH = 3 / R4_BAND, 3 * R4_BAND


def _bfgs_fd(nc: int, x, plan):
    """One paper-like solve: scipy BFGS with 2-point finite differences on the exact discrete model."""
    from scipy.optimize import minimize

    from liealg.nmpc.solver import Problem

    s = paper_settings(1, Nc=nc)
    scale = float(s.weights()[-1])
    # the cost (1) by the controller's two-product evaluation (the same values as liealg.nmpc.cost,
    # tested against it; the general evaluation would make this baseline ten times slower)
    prob = Problem(np.array(x, dtype=float), np.zeros(N), s)

    def f(z):
        return prob.cost_of(np.asarray(z, dtype=float)) / scale

    t0 = time.perf_counter()
    res = minimize(f, np.asarray(plan, dtype=float).ravel(), method="BFGS", options={"gtol": 1e-6, "maxiter": 400})
    return res, time.perf_counter() - t0


def _bfgs_fd_loop(nc: int, steps: int, seed: int = 0):
    """Paper-like baseline along its own warm-started closed loop (first plan: the controller's search)."""
    from liealg.nmpc import flow_float

    x = np.array(PAPER_X0[1])
    plan = _run(1, nc, seed).reports[0].u.copy()  # same first plan as the controller (the search is not timed)
    nfev = nit = 0
    seconds = 0.0
    for _ in range(steps):
        res, sec = _bfgs_fd(nc, x, plan)
        seconds += sec
        nfev += res.nfev
        nit += res.nit
        u = res.x.reshape(nc, 2)
        x = flow_float(x, *u[0])
        plan = np.vstack([u[1:], u[-1:]])
    return {
        "nfev": nfev,
        "iterations": nit,
        "nfev_per_iteration": round(nfev / max(nit, 1), 2),
        "seconds": round(seconds, 4),
        "residual": float(f"{np.linalg.norm(x):.3e}"),
    }


def _ours(reports) -> dict:
    return {
        "flops": int(sum(r.flops for r in reports)),
        "jacobians": int(sum(r.njev for r in reports)),
        "evaluations": int(sum(r.nfev for r in reports)),
        "iterations": int(sum(r.iterations for r in reports)),
        "seconds": round(sum(r.seconds for r in reports), 5),
        "not_converged": int(sum(not r.success for r in reports)),
    }


def band_factor_needed(ratio: float) -> float:
    """The smallest band factor ``b`` with ``ratio`` in ``[3/b, 3b]`` (``max(3/r, r/3)``).

    Examples
    --------
    >>> round(band_factor_needed(2.89), 3), round(band_factor_needed(6.0), 1)
    (1.038, 2.0)
    """
    return max(3 / ratio, ratio / 3) if ratio > 0 else math.inf


def _reading_ratios(ours: dict, base: dict) -> dict:
    """The ratios Nc = 10 over Nc = 5 of one reading (``ratio``: the paper-like solver's evaluations)."""
    ratio = base[10]["nfev"] / base[5]["nfev"]
    return {
        "ratio": round(ratio, 3),
        "holds": bool(R4_LOW <= ratio <= R4_HIGH),
        "band": [round(R4_LOW, 4), round(R4_HIGH, 4)],
        "holds_for_band_factor_from": round(band_factor_needed(ratio), 4),
        "ratio_bfgs_time": round(base[10]["seconds"] / base[5]["seconds"], 3),
        "ratio_ours_flops": round(ours[10]["flops"] / ours[5]["flops"], 3),
        "ratio_ours_jacobians": round(ours[10]["jacobians"] / ours[5]["jacobians"], 3),
        "ratio_ours_time": round(ours[10]["seconds"] / ours[5]["seconds"], 3),
        "bfgs_fd": {str(k): v for k, v in base.items()},
        "this_controller": {str(k): v for k, v in ours.items()},
    }


def r4_warm(seed: int, steps: int = R4_STEPS, progress=lambda message: None) -> dict:
    """Warm reading of Remark 4: steps 1..``steps`` of each horizon's own closed loop, each solve
    warm-started by the shifted plan (the first plan from the first-step search, not counted)."""
    ours = {nc: _ours(_run(1, nc, seed).reports[1 : steps + 1]) for nc in (5, 10)}
    progress("Remark 4, warm reading: BFGS with finite differences along its closed loop, Nc = 5 and Nc = 10")
    base = {nc: _bfgs_fd_loop(nc, steps, seed) for nc in (5, 10)}
    return _reading_ratios(ours, base)


def r4_cold(seed: int, steps: int = R4_COLD, progress=lambda message: None) -> dict:
    """Cold reading of Remark 4: the states x(1..``steps``) of the Nc = 5 closed loop, each solved
    by both horizons from the zero plan (a fixed initial guess, no warm start)."""
    states = _run(1, 5, seed).x[1 : steps + 1]
    progress("Remark 4, cold reading: every state solved from the zero plan, Nc = 5 and Nc = 10")
    ours, base = {}, {}
    for nc in (5, 10):
        s = paper_settings(1, Nc=nc)
        ours[nc] = _ours([solve(x, np.zeros(N), s, guess=np.zeros((nc, 2))) for x in states])
        runs = [_bfgs_fd(nc, x, np.zeros((nc, 2))) for x in states]
        nfev, nit = sum(r.nfev for r, _ in runs), sum(r.nit for r, _ in runs)
        base[nc] = {
            "nfev": int(nfev),
            "iterations": int(nit),
            "nfev_per_iteration": round(nfev / max(nit, 1), 2),
            "seconds": round(sum(t for _, t in runs), 4),
            "not_converged": int(sum(not r.success for r, _ in runs)),
        }
    return _reading_ratios(ours, base)


def r4_verdict(readings: dict) -> tuple:
    """``(status, readings that hold)`` of Remark 4 from its two readings: holds if both give about 3,
    corrected if one does, fails if neither."""
    held = [name for name in ("cold", "warm") if readings[name]["holds"]]
    return {2: "holds", 1: "corrected", 0: "fails"}[len(held)], held


def r4_verdict_by_band(readings: dict) -> dict:
    """The band factors over which each verdict of :func:`r4_verdict` holds (from the two ratios)."""
    need = sorted(readings[name]["holds_for_band_factor_from"] for name in ("cold", "warm"))
    lo, hi = R4_BAND_RANGE

    def status_at(b):
        return {2: "holds", 1: "corrected", 0: "fails"}[sum(b >= x for x in need)]

    return {
        "fails_below": need[0],
        "corrected_from": need[0],
        "holds_from": need[1],
        "band_factor": R4_BAND,
        "stated_range": [lo, hi],
        "verdict_at_range_ends": [status_at(lo), status_at(hi)],
        "stands_over_stated_range": status_at(lo) == status_at(hi) == status_at(R4_BAND),
    }


def _r4_part(name: str, r: dict) -> Part:
    words = {"cold": "per solve, each optimisation from the zero plan", "warm": "along the warm-started closed loop"}[
        name
    ]
    return Part(
        name,
        f"the load with Nc = Np = 10 is about 3 times the load with Nc = 5, {words} (read: ratio of the "
        f"function evaluations of a paper-like BFGS in [{R4_LOW:g}, {R4_HIGH:g}])",
        "holds" if r["holds"] else "fails",
        "numerical",
        "instance",
        numbers={
            k: r[k]
            for k in (
                "ratio",
                "band",
                "holds",
                "holds_for_band_factor_from",
                "ratio_bfgs_time",
                "ratio_ours_flops",
                "ratio_ours_time",
            )
        },
        summary=f"{r['ratio']:.2f}x function evaluations of the paper-like solver ({r['bfgs_fd']['10']['nfev']} vs "
        f"{r['bfgs_fd']['5']['nfev']}), {r['ratio_bfgs_time']:.2f}x its time; this controller "
        f"{r['ratio_ours_flops']:.2f}x flops, {r['ratio_ours_time']:.2f}x time",
    )


@check("R4")
def check_r4(ctx: Context) -> Claim:
    readings = {"cold": r4_cold(ctx.seed, progress=ctx.progress), "warm": r4_warm(ctx.seed, progress=ctx.progress)}
    status, held = r4_verdict(readings)
    by_band = r4_verdict_by_band(readings)
    cold, warm = readings["cold"], readings["warm"]
    parts = [_r4_part(name, readings[name]) for name in ("cold", "warm")]
    correction = None
    if status == "corrected":
        good, other = held[0], "warm" if held[0] == "cold" else "cold"
        words = {
            "cold": "per cold solve (each optimisation from the zero plan)",
            "warm": "along the warm-started closed loop",
        }
        correction = (
            f"about 3x holds {words[good]} ({readings[good]['ratio']:.2f}x function evaluations of a "
            f"finite-difference BFGS like the paper's fminunc), not {words[other]} ({readings[other]['ratio']:.2f}x); "
            f"with this controller's analytic-Jacobian Levenberg-Marquardt the ratio is "
            f"{cold['ratio_ours_flops']:.2f}x (cold) and {warm['ratio_ours_flops']:.2f}x (warm) in flops. "
            f"The verdict is corrected for band factors from {by_band['corrected_from']:.3g} to "
            f"{by_band['holds_from']:.3g} (reading: {R4_BAND:g}, band [{R4_LOW:g}, {R4_HIGH:g}])"
        )
    evidence = {
        "summary": "; ".join(f"{p.name}: {p.summary}" for p in parts)
        + f"; verdict by band factor: fails below {by_band['fails_below']:.3g}, corrected from "
        f"{by_band['corrected_from']:.3g}, holds from {by_band['holds_from']:.3g}",
        "parts": [p.to_json() for p in parts],
        "verdict_by_band_factor": by_band,
        "cold": cold,
        "warm": warm,
        # the keys of the warm reading as they were before the cold one was added
        "bfgs_fd": warm["bfgs_fd"],
        "this_controller": warm["this_controller"],
        "ratio_bfgs_nfev": warm["ratio"],
        "ratio_bfgs_time": warm["ratio_bfgs_time"],
        "ratio_ours_flops": warm["ratio_ours_flops"],
        "ratio_ours_time": warm["ratio_ours_time"],
    }
    return Claim(
        id="R4",
        ref="Remark 4",
        statement="The computational load relative to the usual choice of Nc = Np is divided by 3 approximately.",
        reading=(
            f"simulation 1, Np = 10: load with Nc = Np = 10 over load with Nc = 5, in two readings (the parts). cold: "
            f"per solve, the states x(1..{R4_COLD}) of the Nc = 5 closed loop, each solved by both horizons from "
            f"the zero plan; warm: the solves of steps 1..{R4_STEPS} of each horizon's own closed loop, each "
            f"warm-started by the shifted plan (first plan from the first-step search). 'about 3' := ratio in "
            f"[3/b, 3b], b = {R4_BAND:g} (verdict reported for b in [{R4_BAND_RANGE[0]:g}, {R4_BAND_RANGE[1]:g}]), "
            f"of the function evaluations of a paper-like BFGS with finite differences (machine-independent); "
            f"this controller's flop model and both solvers' times reported beside. holds if both readings give "
            f"about 3, corrected if one does, fails if neither."
        ),
        status=status,
        correction=correction,
        strength="numerical",
        scope="instance",
        scope_words="'for all the presented simulations': the computations of Section V",
        method="scipy BFGS (2-point finite differences, gtol 1e-6) on the exact discrete model, and this controller's "
        "counted evaluations/Jacobians/flops (liealg.nmpc.solve), the same starts for both solvers in each reading",
        sizes={"n": N, "n_asked": ctx.n, "Np": 10, "Nc": [5, 10], "steps": R4_STEPS, "cold_states": R4_COLD},
        evidence=evidence,
    )


# ------------------------------------------------------------------------------------------------
# Section IV, point 6: the heavy end weight makes problem (2) tend to Problem 1
# ------------------------------------------------------------------------------------------------
#: The end weights of the computed trend (IV.6) and of the residual floor (IV.6-floor).
ALPHAS = (2.0, 5.0, 10.0, 20.0)
#: The common v moves tried for the exact plan u* that solves Problem 1 (the smallest bound is used).
STEER_STEPS = (Fraction(1, 4), Fraction(1, 2), Fraction(1), Fraction(2))
#: The initial states of the bound: Section V's (simulations 1-3 share one).
IV6_X0 = (1, 4)


def _exact(x) -> Fraction:
    return Fraction(str(x)) if isinstance(x, float) else Fraction(x)


def problem1_plan(x0, s: NMPCSettings, step) -> tuple[list, list]:
    """An exact plan of problem (2) whose prediction ends exactly at the target 0 (a solution of Problem 1).

    The ``Nc``-move steering of :func:`liealg.chained.steering.steer`, its last move divided by
    ``m = Np - Nc + 1``: held for ``m`` samples (the tail of (2)) it makes the same move.  Returns
    the ``Np`` moves ``(vs, ws)`` of the prediction (exact Fractions).
    """
    vs, ws = steer([_exact(c) for c in x0], [0] * s.n, nc=s.Nc, step=step)
    m = s.Np - s.Nc + 1
    return vs[:-1] + [vs[-1] / m] * m, ws[:-1] + [ws[-1] / m] * m


def terminal_bound(x0, s: NMPCSettings) -> dict:
    """The exact bound behind IV.6: every global minimiser of (2) ends within ``sqrt(S/alpha)`` of the target.

    With ``J(u) = sum_{j=1}^{Np} alpha^{j-1} ||x_j(u)||^2`` and a plan ``u*`` with ``x_Np(u*) = 0``
    (:func:`problem1_plan`), a global minimiser ``u_alpha`` has ``alpha^{Np-1} ||x_Np(u_alpha)||^2 <=
    J(u_alpha) <= J(u*)``, so ``||x_Np(u_alpha)||^2 <= sum_{j<Np} alpha^{j-Np} ||x_j(u*)||^2 <= S/alpha``
    with ``S = sum_{j<Np} ||x_j(u*)||^2`` (``alpha >= 1``): the terminal error tends to 0 as the end
    weight grows.  ``S`` is exact (group law in Fractions); the smallest over :data:`STEER_STEPS`.
    """
    best = None
    for step in STEER_STEPS:
        vs, ws = problem1_plan(x0, s, step)
        xs = trajectory(vs, ws, x0=[_exact(c) for c in x0])[1:]
        S = sum((sum(c * c for c in x) for x in xs[:-1]), Fraction(0))
        ends_at_target = all(c == 0 for c in xs[-1])
        if ends_at_target and (best is None or S < best["S"]):
            best = {"S": S, "step": step, "vs": vs[: s.Nc], "ws": ws[: s.Nc], "states": xs}
    if best is None:
        return {"holds": False}
    S = best["S"]
    return {
        "holds": True,
        "S": S,
        "S_decimal": float(f"{float(S):.6e}"),
        "step": str(best["step"]),
        "plan_v": [str(v) for v in best["vs"]],
        "plan_w": [str(w) for w in best["ws"]],
        "ends_exactly_at_target": True,
        "norms2": [sum(c * c for c in x) for x in best["states"]],
        "J_of_plan": lambda a: sum(
            (Fraction(a) ** j * sum(c * c for c in x) for j, x in enumerate(best["states"])), Fraction(0)
        ),
        "plan_float": np.column_stack([[float(v) for v in best["vs"]], [float(w) for w in best["ws"]]]),
    }


def _tight_bound(b: dict, alpha: float) -> float:
    """``sqrt(sum_{j<Np} alpha^{j-Np} ||x_j(u*)||^2)`` (<= ``sqrt(S/alpha)``), rounded up to a safe float."""
    a = Fraction(str(alpha))
    Np = len(b["norms2"])
    sq = sum((a ** (j + 1 - Np) * r for j, r in enumerate(b["norms2"][:-1])), Fraction(0))
    return math.nextafter(math.sqrt(float(sq)) * (1 + 1e-12), math.inf)


@check("IV.6")
def check_iv6(ctx: Context) -> Claim:
    ctx.progress("IV.6: exact plans of Problem 1 and the bound on the optima of (2)")
    bounds, parts_numbers = {}, {}
    ok = True
    for sim in IV6_X0:
        b = terminal_bound(PAPER_X0[sim], paper_settings(1))
        ok &= b["holds"]
        bounds[sim] = b
        if b["holds"]:
            parts_numbers[str(PAPER_X0[sim])] = {
                "S": str(b["S"]),
                "S_decimal": b["S_decimal"],
                "steering_step": b["step"],
                "plan_v": b["plan_v"],
                "plan_w": b["plan_w"],
                "bound_at_alpha": {f"{a:g}": float(f"{_tight_bound(b, a):.3e}") for a in ALPHAS},
            }
    limit_words = "; ".join(
        f"x0 = {k}: S = {v['S_decimal']:.4g}, so ||x_Np|| <= {math.sqrt(v['S_decimal']):.3g}/sqrt(alpha)"
        for k, v in parts_numbers.items()
    )
    # floating point confirms: the optima the first-step search finds (u* among its starts) respect the bound
    ctx.progress("IV.6: the optima of (2) against alpha")
    trend = {}
    agree = True
    b1 = bounds[1]
    for a in ALPHAS:
        s = paper_settings(1, alpha=a, multistart=MULTISTART, seed=ctx.seed)
        rep, _ = first_search(PAPER_X0[1], np.zeros(N), s, extra=[b1["plan_float"]]) if b1["holds"] else (None, None)
        if rep is None:
            agree = False
            continue
        end = float(np.linalg.norm(predict(PAPER_X0[1], rep.u, s)[-1]))
        j_star = float(b1["J_of_plan"](a))
        bound = _tight_bound(b1, a)
        fine = end <= bound and rep.cost <= j_star * (1 + 1e-9) + 1e-12
        agree &= fine
        trend[f"{a:g}"] = {
            "terminal_error": float(f"{end:.3e}"),
            "bound": float(f"{bound:.3e}"),
            "cost": float(f"{rep.cost:.6e}"),
            "cost_of_problem1_plan": float(f"{j_star:.6e}"),
            "within_bound": fine,
        }
    falls = all(
        trend[f"{a:g}"]["terminal_error"] >= trend[f"{b:g}"]["terminal_error"]
        for a, b in zip(ALPHAS, ALPHAS[1:])
        if f"{a:g}" in trend and f"{b:g}" in trend
    )
    # the exact part stands unless the computation contradicts it (then something is wrong: undecided)
    limit = Part(
        "limit",
        "a heavy weight at the end of Np makes problem (2) tend to Problem 1 (read: as alpha grows, the "
        "prediction of every global minimiser of (2) ends arbitrarily close to the target)",
        "holds" if ok and agree else "unresolved",
        "exact" if ok and agree else None,
        "continuum",
        numbers={
            "bound": "||x_Np(u_alpha)|| <= sqrt(S/alpha) for every alpha >= 1",
            "per_x0": parts_numbers,
            "confirmed_by_the_computed_optima": agree,
        },
        summary=limit_words,
    )
    trend_words = ", ".join(f"{v['terminal_error']:.1e} (alpha={k}, bound {v['bound']:.1e})" for k, v in trend.items())
    summary = (
        f"{limit_words}; exact for every alpha >= 1. Floating point confirms: the optima found from "
        f"x0 = {PAPER_X0[1]} end at {trend_words}"
        + (
            "; every one within its bound"
            if agree
            else "; NOT all within the bound: the computation "
            "contradicts the exact bound (the verdict is left undecided)"
        )
        + f"; the terminal error {'falls' if falls else 'does not fall'} monotonically with alpha"
    )
    return Claim(
        id="IV.6",
        ref="Section IV, point 6, eq. (14)",
        statement="Giving a heavy weight at the end of Np, which corresponds to the final objective, makes the NMPC "
        "problem (2) tend to the theoretical Problem 1.",
        reading=(
            f"a limit as alpha -> infinity (Q(j) = alpha^(j-1) I, Np = 10, Nc = 5 = n, moves after Nc held, no "
            f"constraints): the terminal error of the prediction of every global minimiser of (2) tends to 0, "
            f"i.e. the solutions of (2) become solutions of Problem 1 (which exist: claim P1-sufficient). The "
            f"optima computed at alpha in {list(ALPHAS)} must respect the exact bound, else the verdict is left "
            f"undecided; the closed loop's residual floor is claim IV.6-floor"
        ),
        scope="continuum",
        scope_words="'tend to': a limit as the end weight grows, over every alpha >= 1",
        method="exact: a plan u* solving Problem 1 (liealg.chained.steering.steer, the last move spread over the held "
        "tail) "
        "replayed by the group law in Fractions; then alpha^(Np-1) ||x_Np(u_alpha)||^2 <= J(u_alpha) <= J(u*) "
        "bounds the terminal error of any global minimiser by sqrt(S/alpha), S = sum_{j<Np} ||x_j(u*)||^2; "
        "confirmed in floating point by the optima of liealg.nmpc.first_search (u* among its starts) at the "
        "alphas listed",
        sizes={
            "n": N,
            "n_asked": ctx.n,
            "Np": 10,
            "Nc": [5],
            "alpha": "every alpha >= 1 (bound); " + ", ".join(f"{a:g}" for a in ALPHAS) + " (confirmation)",
            "x0": [list(PAPER_X0[s]) for s in IV6_X0],
        },
        evidence={
            "summary": summary,
            "parts": [limit.to_json()],
            "bound_per_x0": parts_numbers,
            "optima_against_alpha": trend,
            "optima_within_bound": agree,
            "terminal_error_falls_with_alpha": falls,
        },
    )


# ------------------------------------------------------------------------------------------------
# Beyond the paper: the closed loop's residual floor
# ------------------------------------------------------------------------------------------------
FLOOR_EPS = 1e-2
FLOOR_STEPS = 25
FLOOR_ALPHAS = ALPHAS
FLOOR_NCS = (4, 5, 6, 10)
#: A final residual above this is a stall.
STALL = 1e-9


def _floor(direction: int, alpha: float = 5.0, nc: int = 5, finish=None, seed: int = 0) -> float:
    x0 = np.zeros(N)
    x0[direction] = FLOOR_EPS
    s = paper_settings(1, alpha=alpha, Nc=nc, multistart=MULTISTART, seed=seed)
    cl = simulate(s, x0, FLOOR_STEPS, finish=finish)
    return float(np.linalg.norm(cl.x[-1]))


@check("IV.6-floor")
def check_iv6_floor(ctx: Context) -> Claim:
    """Beyond the paper: does the closed loop reach the target exactly from a small error, in every direction?"""
    ctx.progress("residual floor against the direction of the error")
    by_dir = {f"x{d + 1}": _floor(d, seed=ctx.seed) for d in range(N)}
    ctx.progress("residual floor against alpha and Nc")
    by_alpha = {str(a): _floor(N - 1, alpha=a, seed=ctx.seed) for a in FLOOR_ALPHAS}
    by_nc = {str(nc): _floor(N - 1, nc=nc, seed=ctx.seed) for nc in FLOOR_NCS}
    ctx.progress("the fix: exact n-move steering as a terminal mode")
    fixed = {f"x{d + 1}": _floor(d, finish=10 * FLOOR_EPS, seed=ctx.seed) for d in range(N)}
    s1_fixed = simulate(paper_settings(1, multistart=MULTISTART, seed=ctx.seed), PAPER_X0[1], STEPS, finish=1e-3)
    s3_fixed = simulate(paper_settings(3, multistart=MULTISTART, seed=ctx.seed), PAPER_X0[3], STEPS, finish=1e-3)
    # is the floor the optimum of the cost, or a solver failure? From the floor state of simulation 1,
    # starts at the scale eps^(1/4) (zero, 12 random) against the zero plan
    xf = _run(1, 5, ctx.seed).x[-1]
    s = paper_settings(1)
    zero = solve(xf, np.zeros(N), s, guess=np.zeros((5, 2)))
    rng = np.random.default_rng(ctx.seed)
    scale = float(np.linalg.norm(xf)) ** 0.25
    rand = solve(
        xf, np.zeros(N), s, guess=np.zeros((5, 2)), starts=[rng.uniform(-1, 1, (5, 2)) * scale * 3 for _ in range(12)]
    )
    stationary = {f"x{d + 1}": stationary_zero_plan(np.eye(N)[d] * FLOOR_EPS) for d in range(N)}
    decreasing = all(by_alpha[str(a)] >= by_alpha[str(b)] for a, b in zip(FLOOR_ALPHAS, FLOOR_ALPHAS[1:]))
    fix_ok = all(v < 1e-12 for v in fixed.values()) and s1_fixed.residual(STEPS) < 1e-12
    stalls = [k for k, v in by_dir.items() if v > STALL]
    parts = [
        Part(
            f"from {k}",
            f"from an error {FLOOR_EPS:g} e_{k[1:]} the loop reaches the target (read: ||x({FLOOR_STEPS})|| "
            f"<= {STALL:g})",
            "holds" if v <= STALL else "fails",
            "numerical",
            "instance",
            numbers={"final_residual": v, "threshold": STALL},
            summary=f"{v:.1e}",
        )
        for k, v in by_dir.items()
    ]
    optimum = rand.cost >= zero.cost * (1 - 1e-9)
    instead = [
        Part(
            "instead: the floor falls with alpha",
            f"along x5 the floor decreases as alpha grows over {list(FLOOR_ALPHAS)}",
            "holds" if decreasing else "fails",
            "numerical",
            "instance",
            numbers={"floor_by_alpha_x5": by_alpha},
            summary=", ".join(f"{v:.1e} (alpha={float(a):g})" for a, v in by_alpha.items()),
        ),
        Part(
            "instead: staying is the optimum",
            "at the floor state of simulation 1 no start beats the zero plan",
            "holds" if optimum else "fails",
            "numerical",
            "instance",
            numbers={"cost_zero_start": zero.cost, "cost_13_starts": rand.cost},
            summary=f"cost {zero.cost:.3e} from the zero plan vs {rand.cost:.3e} from 13 starts",
        ),
        Part(
            "instead: the zero plan is stationary",
            "the zero plan is a stationary point of the cost for errors along x3..x5 (X1(x).e = 0, e_2 = 0)",
            "holds" if all(stationary[f"x{d}"] for d in range(3, N + 1)) else "fails",
            "exact",
            "instance",
            numbers={"stationary": stationary},
            summary="stationary along " + ", ".join(k for k, v in stationary.items() if v),
        ),
        Part(
            "instead: the steering terminal mode",
            "exact n-move steering as a terminal mode reaches the target",
            "holds" if fix_ok else "fails",
            "numerical",
            "instance",
            numbers={
                "fixed_by_direction": fixed,
                "S1": s1_fixed.residual(STEPS),
                "S3": s3_fixed.residual(STEPS),
                "S3_max_violation": s3_fixed.max_violation(),
            },
            summary=f"max {max(fixed.values()):.1e} from the errors above, {s1_fixed.residual(STEPS):.1e} in "
            "simulation 1 "
            f"({s3_fixed.residual(STEPS):.1e} in simulation 3, max violation {s3_fixed.max_violation():.1e})",
        ),
    ]
    correction = None
    if stalls:
        correction = (
            f"The loop stalls at a floor from errors along {', '.join(stalls)}: "
            + ", ".join(f"{k} {by_dir[k]:.1e}" for k in stalls)
            + f" after {FLOOR_STEPS} steps ({', '.join(f'{k} {v:.0e}' for k, v in by_dir.items() if k not in stalls)}"
            f" reach it). Along x5 the floor is {instead[0].summary}; with Nc "
            + ", ".join(f"{nc}: {by_nc[str(nc)]:.1e}" for nc in FLOOR_NCS)
            + f". It is the NMPC's optimum, not a solver failure: {instead[1].summary}; {instead[2].summary}. "
            f"Exact n-move steering as a terminal mode removes it: {instead[3].summary}."
        )
    return Claim(
        id="IV.6-floor",
        ref="Section IV, point 6, and Section V (beyond the paper)",
        statement="(not in the paper) With the weights (14), alpha = 5 and Nc = n = 5, the closed loop drives a small "
        "error to zero whatever its direction (the residual tends to 0, not only below a threshold).",
        reading=(
            f"simulation 1 settings (no constraints), from errors {FLOOR_EPS:g} e_k (k = 1..5, one part each) over "
            f"{FLOOR_STEPS} steps; reached := final residual <= {STALL:g}. What holds instead is checked as parts: "
            f"the floor against alpha in {list(FLOOR_ALPHAS)} (and Nc in {list(FLOOR_NCS)}, error along x5), whether "
            f"staying is the optimum, and the steering terminal mode"
        ),
        correction=correction,
        scope="instance",
        scope_words="given computations: errors 1e-2 e_k of one simulation's settings",
        method="closed loops of liealg.nmpc.simulate (simulation 1 settings, no constraints); the fix is "
        "simulate(..., finish=r): exact n-move steering (liealg.chained.steering.steer_float, moves scaled by the "
        "homogeneous norm) once ||e|| < r; the zero plan's stationarity by liealg.nmpc.stationary_zero_plan",
        sizes={"n": N, "n_asked": ctx.n, "Np": 10, "Nc": list(FLOOR_NCS), "alpha": list(FLOOR_ALPHAS)},
        evidence={
            "summary": (
                "floor after 25 steps from 1e-2 e_k: "
                + ", ".join(f"{k} {v:.1e}" for k, v in by_dir.items())
                + "; along x5 vs alpha: "
                + ", ".join(f"{a} {v:.1e}" for a, v in by_alpha.items())
                + f"; with the steering terminal mode: max {max(fixed.values()):.1e}"
            ),
            "parts": [p.to_json() for p in parts + instead],
            "floor_by_direction": by_dir,
            "floor_by_alpha_x5": by_alpha,
            "floor_by_nc_x5": by_nc,
            "floor_decreases_with_alpha": decreasing,
            "zero_plan_stationary_at_1e-2_e_k": stationary,
            "floor_state_S1": [float(f"{c:.3e}") for c in xf],
            "floor_state_best_cost_zero_start": float(f"{zero.cost:.6e}"),
            "floor_state_best_cost_13_starts": float(f"{rand.cost:.6e}"),
            "fixed_by_direction": fixed,
            "fixed_S1_residual": {str(k): float(f"{s1_fixed.residual(k):.3e}") for k in CHECKPOINTS},
            "fixed_S3_residual": {str(k): float(f"{s3_fixed.residual(k):.3e}") for k in CHECKPOINTS},
            "fixed_S3_max_violation": s3_fixed.max_violation(),
            "fix_works": fix_ok,
        },
    )
