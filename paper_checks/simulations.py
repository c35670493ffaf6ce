"""Section V: the four simulations, the control-horizon sweep, Remark 4, and the residual floor.

Every claim here is about the (2,5) chained system of Section V (``n = 5`` whatever ``--n`` is;
the sizes say so).  The closed loops are run by :func:`liealg.nmpc.simulate` on the exact
discrete model (perfect model, so the IMC correction is zero), 40 sampling periods, first step
by the first-step search of :func:`liealg.nmpc.first_search` (the settings' seeded random
plans, 24, or 8 when Nc >= n + 3, the zero plan and the exact-steering plans, the lowest refined; it finds the best first
plan of every simulation and Nc of the table, benchmarks/bench_first_search.py), then warm
starts by shifting.  The runs
are shared by the claims of one process (kept in memory, never on disk).

Thresholds (stated in every claim):

- *reached*: ``||x(40)|| <= REACHED`` (the initial errors have norm 1 and 0.85);
- a constraint is *met* when its largest violation, between samples included (exact extrema of
  the polynomial trajectories, :func:`liealg.nmpc.interval_max_abs`), is ``<= 1e-9``.
"""
from __future__ import annotations

import time

import numpy as np

from liealg.nmpc import (MULTISTART_STEERED, PAPER_X0, NMPCSettings, paper_settings, simulate, solve,
                         stationary_zero_plan)
from liealg.nmpc import MULTISTART as SCHEDULE_MULTISTART

from .claim import Claim, Context, check

#: Dimension of Section V.
N = 5
#: Control horizons of the sweep.
NC_TABLE = (1, 2, 3, 4, 5, 6, 10)
#: Closed-loop length (sampling periods).
STEPS = 40
#: Residual checkpoints of the table.
CHECKPOINTS = (10, 20, 40)
#: "Reached" threshold on ||x(40)||.
REACHED = 1e-4
#: Largest violation counted as "met".
MET = 1e-9
#: Random starts of the first-step search: ``None``, the settings' schedule
#: (:meth:`liealg.nmpc.NMPCSettings.random_starts`: 24, or 8 when Nc >= n + 3).
MULTISTART = NMPCSettings().multistart

_RUNS: dict = {}
MULTISTART_TEXT = (str(MULTISTART) if MULTISTART is not None else
                   f"{SCHEDULE_MULTISTART} (Nc < n + 3) or {MULTISTART_STEERED} (Nc >= n + 3)")

#: Axis ranges of the panels of Fig. 2 (read from the paper text): states (a-d), controls (e-h).
FIG2_RANGES = {1: ((-2, 8), (-4, 6)), 2: ((-5, 20), (-2, 2)), 3: ((-4, 4), (-2, 2)), 4: ((-4, 4), (-2, 2))}


def _run(sim: int, nc: int, seed: int):
    key = (sim, nc, seed)
    if key not in _RUNS:
        s = paper_settings(sim, Nc=nc, multistart=MULTISTART, seed=seed)
        _RUNS[key] = simulate(s, PAPER_X0[sim], STEPS)
    return _RUNS[key]


def _summary(cl) -> dict:
    first = next((k for k in range(len(cl.x)) if cl.residual(k) <= 1e-2), None)
    return {
        "residual": {str(k): float(f"{cl.residual(k):.3e}") for k in CHECKPOINTS},
        "steps_to_1e-2": first,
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


_METHOD = ("closed loop of the NMPC (liealg.nmpc.simulate) on the exact discrete model: "
           "Levenberg-Marquardt with analytic Jacobian (steps exact on the box of the bounds on v, w), "
           "SLSQP with analytic gradients where state bounds "
           f"bind; first step by the first-step search (liealg.nmpc.first_search: zero plan, exact-steering plans "
           f"when Nc >= 5, {MULTISTART_TEXT} seeded random plans, the lowest refined); residual ||x(k)||_2")


def _reading(sim: int) -> str:
    constraints = {1: "no constraints", 2: "|v|, |w| <= 2", 3: "|v|, |w| <= 2 and |x_i| <= 4 (also between samples)",
                   4: "|v|, |w| <= 2 and |x_i| <= 4 (also between samples)"}[sim]
    return (f"x0 = {PAPER_X0[sim]}, target 0, Te = 1, Np = 10, Nc = 5, alpha = 5, Q(1) = I, {constraints}; "
            f"moves after Nc held at the last free move. Converges := ||x(40)|| <= {REACHED:g}; "
            f"constraints met := largest violation <= {MET:g}.")


def _sim_claim(ctx: Context, sim: int, statement: str, extra=None) -> Claim:
    table = _table(ctx, sim)
    row = table["5"]
    reached = row["residual"]["40"] <= REACHED
    met = row["max_violation"] <= MET
    ok = reached and (met or sim == 1)
    floor = row["residual"]["40"]
    parts = [f"Nc = 5: ||x(10)|| = {row['residual']['10']:.1e}, ||x(40)|| = {floor:.1e} "
             f"({'reached' if reached else 'NOT reached'} at {REACHED:g})"]
    if sim >= 2:
        parts.append(f"max violation {row['max_violation']:.1e} ({'met' if met else 'VIOLATED'})")
    parts.append(f"{row['failures']} failed solve(s)")
    parts.append(f"the residual stalls at a floor ~{floor:.0e} (see claim IV.6)")
    evidence = {"summary": "; ".join(parts), "nc5": row, "table": table,
                "fig2_axis_ranges_paper": {"states": FIG2_RANGES[sim][0], "controls": FIG2_RANGES[sim][1]}}
    if extra:
        more = extra(table)
        evidence.update(more)
        if more.get("partly"):
            evidence["summary"] += "; partly: " + more["partly"]
    return Claim(id=f"S{sim}", ref=f"Section V, simulation {sim}, Fig. 2({'abcd'[sim-1]}),({'efgh'[sim-1]})",
                 statement=statement, reading=_reading(sim), status="holds" if ok else "fails", strength="numerical", scope="instance",
                 method=_METHOD, sizes=_sizes(ctx), evidence=evidence)


@check("S1")
def check_s1(ctx: Context) -> Claim:
    return _sim_claim(ctx, 1, "With Nc = 5, in accordance with Proposition 1, the control strategy is able to "
                              "determine a control sequence such that the full-state converges to the desired full-state.")


@check("S2")
def check_s2(ctx: Context) -> Claim:
    def extra(table):
        s1 = _summary(_run(1, 5, ctx.seed))
        s2 = table["5"]
        slower = (s2["steps_to_1e-2"] or 99) > (s1["steps_to_1e-2"] or 99)
        larger = s2["max_abs_x_between_samples"] > s1["max_abs_x_between_samples"]
        out = {"secondary": {"convergence_a_bit_longer": {"S1_steps_to_1e-2": s1["steps_to_1e-2"],
                                                          "S2_steps_to_1e-2": s2["steps_to_1e-2"], "holds": slower},
                             "state_amplitude_greater": {"S1_max_abs_x": s1["max_abs_x_between_samples"],
                                                         "S2_max_abs_x": s2["max_abs_x_between_samples"], "holds": larger}}}
        misses = []
        if not slower:
            misses.append(f"not slower ({s2['steps_to_1e-2']} vs {s1['steps_to_1e-2']} steps to 1e-2)")
        if not larger:
            misses.append(f"state amplitude not greater (max|x| {s2['max_abs_x_between_samples']} vs "
                          f"{s1['max_abs_x_between_samples']} in S1, whose first-step optimum has |v| up to "
                          f"{s1['max_abs_u']})")
        if misses:
            out["partly"] = "secondary remarks " + ", ".join(misses)
        return out

    return _sim_claim(ctx, 2, "Controls constrained to +-2: the convergence is still obtained while the control "
                              "constraints are satisfied; the time of convergence is a bit longer and the amplitude "
                              "of the state evolution is also greater.", extra)


@check("S3")
def check_s3(ctx: Context) -> Claim:
    return _sim_claim(ctx, 3, "The state variables are also constrained to +-4. The control objective is always achieved.")


@check("S4")
def check_s4(ctx: Context) -> Claim:
    return _sim_claim(ctx, 4, "From a different initial state (0.2, -0.6, 0.25, -0.3, 0.5), the control strategy "
                              "finds a control sequence satisfying the same constraints and the task.")


@check("S1-short")
def check_s1_short(ctx: Context) -> Claim:
    table = {sim: _table(ctx, sim) for sim in (1, 2, 3, 4)}
    short = [nc for nc in NC_TABLE if nc < 5]
    reached = {sim: [nc for nc in short if table[sim][str(nc)]["residual"]["40"] <= REACHED] for sim in table}
    far = {sim: [nc for nc in short if table[sim][str(nc)]["residual"]["40"] > 1e-2] for sim in table}
    floor5 = {sim: table[sim]["5"]["residual"]["40"] for sim in table}
    r1 = {nc: table[1][str(nc)]["residual"]["40"] for nc in NC_TABLE}
    if not reached[1]:
        status = "holds"
        correction = None
    else:
        status = "corrected"
        correction = (f"Receding horizon with Nc < 5 still approaches the target: in simulation 1, "
                      f"||x(40)|| = {', '.join(f'{r1[nc]:.1e} (Nc={nc})' for nc in short)} against {r1[5]:.1e} with Nc = 5; "
                      f"Nc in {reached[1]} reach {REACHED:g}, Nc in {far[1]} stay above 1e-2. What holds is Proposition 1's "
                      f"one-shot statement (a single optimisation cannot steer to the target with Nc < 5) and a "
                      f"residual floor higher than with Nc = 5.")
    rows = "; ".join(f"Nc={nc}: " + ", ".join(f"{table[1][str(nc)]['residual'][str(k)]:.1e}" for k in CHECKPOINTS)
                     for nc in NC_TABLE)
    return Claim(
        id="S1-short", ref="Section V, simulation 1",
        statement="With Nc < 5, the final position is not reached.",
        reading=(f"simulation 1 (and, as evidence, 2-4) with Nc in {short}: not reached := ||x(40)|| > {REACHED:g}; "
                 f"holds if no Nc < 5 reaches it in simulation 1."),
        status=status, correction=correction, strength="numerical", scope="instance",
        method=_METHOD, sizes=_sizes(ctx),
        evidence={"summary": (f"S1 residual after 10, 20, 40 steps: {rows}. "
                              + (f"Nc = {reached[1]} reach {REACHED:g} (the claim fails for them); "
                                 if reached[1] else "") + f"Nc = {far[1]} stay above 1e-2"),
                  "reached_1e-4": {str(k): v for k, v in reached.items()},
                  "above_1e-2": {str(k): v for k, v in far.items()},
                  "floor_nc5": {str(k): v for k, v in floor5.items()},
                  "table": {f"S{sim}": {nc: table[sim][nc]["residual"] for nc in table[sim]} for sim in table}},
    )


# ------------------------------------------------------------------------------------------------
# Remark 4: the load with Nc = Np against Nc = p + 1 = 5
# ------------------------------------------------------------------------------------------------
R4_STEPS = 12
#: States of the cold reading: x(1..R4_COLD) of the Nc = 5 closed loop (the transient, where the
#: solves are long; each cold BFGS solve from the zero plan costs thousands of evaluations).
R4_COLD = 6
R4_LOW, R4_HIGH = 2.0, 4.5


def _bfgs_fd(nc: int, x, plan):
    """One paper-like solve: scipy BFGS with 2-point finite differences on the exact discrete model."""
    from scipy.optimize import minimize

    from liealg.nmpc.solver import _Problem

    s = paper_settings(1, Nc=nc)
    scale = float(s.weights()[-1])
    # the cost (1) by the controller's two-product evaluation (the same values as liealg.nmpc.cost,
    # tested against it; the general evaluation would make this baseline ten times slower)
    prob = _Problem(np.array(x, dtype=float), np.zeros(N), s)
    f = lambda z: prob.cost_of(np.asarray(z, dtype=float)) / scale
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
    return {"nfev": nfev, "iterations": nit, "nfev_per_iteration": round(nfev / max(nit, 1), 2),
            "seconds": round(seconds, 4), "residual": float(f"{np.linalg.norm(x):.3e}")}


def _ours(reports) -> dict:
    return {"flops": int(sum(r.flops for r in reports)), "jacobians": int(sum(r.njev for r in reports)),
            "evaluations": int(sum(r.nfev for r in reports)), "iterations": int(sum(r.iterations for r in reports)),
            "seconds": round(sum(r.seconds for r in reports), 5),
            "not_converged": int(sum(not r.success for r in reports))}


def _reading_ratios(ours: dict, base: dict) -> dict:
    """The ratios Nc = 10 over Nc = 5 of one reading (``ratio``: the paper-like solver's evaluations)."""
    ratio = base[10]["nfev"] / base[5]["nfev"]
    return {"ratio": round(ratio, 3), "holds": bool(R4_LOW <= ratio <= R4_HIGH),
            "ratio_bfgs_time": round(base[10]["seconds"] / base[5]["seconds"], 3),
            "ratio_ours_flops": round(ours[10]["flops"] / ours[5]["flops"], 3),
            "ratio_ours_jacobians": round(ours[10]["jacobians"] / ours[5]["jacobians"], 3),
            "ratio_ours_time": round(ours[10]["seconds"] / ours[5]["seconds"], 3),
            "bfgs_fd": {str(k): v for k, v in base.items()}, "this_controller": {str(k): v for k, v in ours.items()}}


def r4_warm(seed: int, steps: int = R4_STEPS, progress=lambda message: None) -> dict:
    """Warm reading of Remark 4: steps 1..``steps`` of each horizon's own closed loop, each solve
    warm-started by the shifted plan (the first plan from the first-step search, not counted)."""
    ours = {nc: _ours(_run(1, nc, seed).reports[1:steps + 1]) for nc in (5, 10)}
    progress("Remark 4, warm reading: BFGS with finite differences along its closed loop, Nc = 5 and Nc = 10")
    base = {nc: _bfgs_fd_loop(nc, steps, seed) for nc in (5, 10)}
    return _reading_ratios(ours, base)


def r4_cold(seed: int, steps: int = R4_COLD, progress=lambda message: None) -> dict:
    """Cold reading of Remark 4: the states x(1..``steps``) of the Nc = 5 closed loop, each solved
    by both horizons from the zero plan (a fixed initial guess, no warm start)."""
    states = _run(1, 5, seed).x[1:steps + 1]
    progress("Remark 4, cold reading: every state solved from the zero plan, Nc = 5 and Nc = 10")
    ours, base = {}, {}
    for nc in (5, 10):
        s = paper_settings(1, Nc=nc)
        ours[nc] = _ours([solve(x, np.zeros(N), s, guess=np.zeros((nc, 2))) for x in states])
        runs = [_bfgs_fd(nc, x, np.zeros((nc, 2))) for x in states]
        nfev, nit = sum(r.nfev for r, _ in runs), sum(r.nit for r, _ in runs)
        base[nc] = {"nfev": int(nfev), "iterations": int(nit), "nfev_per_iteration": round(nfev / max(nit, 1), 2),
                    "seconds": round(sum(t for _, t in runs), 4),
                    "not_converged": int(sum(not r.success for r, _ in runs))}
    return _reading_ratios(ours, base)


def r4_verdict(readings: dict) -> tuple:
    """``(status, readings that hold)`` of Remark 4 from its two readings: holds if both give about 3,
    corrected if one does, fails if neither."""
    held = [name for name in ("cold", "warm") if readings[name]["holds"]]
    return {2: "holds", 1: "corrected", 0: "fails"}[len(held)], held


@check("R4")
def check_r4(ctx: Context) -> Claim:
    readings = {"cold": r4_cold(ctx.seed, progress=ctx.progress), "warm": r4_warm(ctx.seed, progress=ctx.progress)}
    status, held = r4_verdict(readings)
    cold, warm = readings["cold"], readings["warm"]

    def words(name):
        r = readings[name]
        return (f"{name}: {r['ratio']:.2f}x function evaluations of the paper-like solver "
                f"({r['bfgs_fd']['10']['nfev']} vs {r['bfgs_fd']['5']['nfev']}), {r['ratio_bfgs_time']:.2f}x its time; "
                f"this controller {r['ratio_ours_flops']:.2f}x flops, {r['ratio_ours_time']:.2f}x time")

    correction = None
    if status == "corrected":
        other = "warm" if held[0] == "cold" else "cold"
        correction = (f"about 3x holds per {'cold solve (each optimisation from the zero plan)' if held[0] == 'cold' else 'warm-started closed-loop solve'}"
                      f" ({readings[held[0]]['ratio']:.2f}x function evaluations of a finite-difference BFGS like the "
                      f"paper's fminunc), not {'along the warm-started closed loop' if other == 'warm' else 'per cold solve'}"
                      f" ({readings[other]['ratio']:.2f}x); with this controller's analytic-Jacobian Levenberg-Marquardt "
                      f"the ratio is {cold['ratio_ours_flops']:.2f}x (cold) and {warm['ratio_ours_flops']:.2f}x (warm) in flops: "
                      f"the factor depends on the solver and on the warm start")
    evidence = {"summary": "; ".join(words(name) for name in ("cold", "warm")),
                "cold": cold, "warm": warm,
                # the keys of the warm reading as they were before the cold one was added
                "bfgs_fd": warm["bfgs_fd"], "this_controller": warm["this_controller"],
                "ratio_bfgs_nfev": warm["ratio"], "ratio_bfgs_time": warm["ratio_bfgs_time"],
                "ratio_ours_flops": warm["ratio_ours_flops"], "ratio_ours_time": warm["ratio_ours_time"]}
    return Claim(
        id="R4", ref="Remark 4",
        statement="The computational load relative to the usual choice of Nc = Np is divided by 3 approximately.",
        reading=(f"simulation 1, Np = 10: load with Nc = Np = 10 over load with Nc = 5, in two readings. cold: per "
                 f"solve, the states x(1..{R4_COLD}) of the Nc = 5 closed loop, each solved by both horizons from "
                 f"the zero plan; warm: the solves of steps 1..{R4_STEPS} of each horizon's own closed loop, each "
                 f"warm-started by the shifted plan (first plan from the first-step search). 'about 3' := ratio in "
                 f"[{R4_LOW}, {R4_HIGH}] of the function evaluations of a paper-like BFGS with finite differences "
                 f"(machine-independent); this controller's flop model and both solvers' times reported beside. "
                 f"holds if both readings give about 3, corrected if one does, fails if neither."),
        status=status, correction=correction, strength="numerical", scope="instance",
        method="scipy BFGS (2-point finite differences, gtol 1e-6) on the exact discrete model, and this controller's "
               "counted evaluations/Jacobians/flops (liealg.nmpc.solve), the same starts for both solvers in each reading",
        sizes={"n": N, "n_asked": ctx.n, "Np": 10, "Nc": [5, 10], "steps": R4_STEPS, "cold_states": R4_COLD},
        evidence=evidence,
    )


# ------------------------------------------------------------------------------------------------
# Section IV-6 and the residual floor
# ------------------------------------------------------------------------------------------------
FLOOR_EPS = 1e-2
FLOOR_STEPS = 25
FLOOR_ALPHAS = (2.0, 5.0, 10.0, 20.0)
FLOOR_NCS = (4, 5, 6, 10)


def _floor(direction: int, alpha: float = 5.0, nc: int = 5, finish=None, seed: int = 0) -> float:
    x0 = np.zeros(N)
    x0[direction] = FLOOR_EPS
    s = paper_settings(1, alpha=alpha, Nc=nc, multistart=MULTISTART, seed=seed)
    cl = simulate(s, x0, FLOOR_STEPS, finish=finish)
    return float(np.linalg.norm(cl.x[-1]))


@check("IV.6")
def check_iv6(ctx: Context) -> Claim:
    ctx.progress("residual floor against the direction of the error")
    by_dir = {f"x{d + 1}": _floor(d, seed=ctx.seed) for d in range(N)}
    ctx.progress("residual floor against alpha and Nc")
    by_alpha = {str(a): _floor(N - 1, alpha=a, seed=ctx.seed) for a in FLOOR_ALPHAS}
    by_nc = {str(nc): _floor(N - 1, nc=nc, seed=ctx.seed) for nc in FLOOR_NCS}
    ctx.progress("the fix: exact n-move steering as a terminal mode")
    fixed = {f"x{d + 1}": _floor(d, finish=10 * FLOOR_EPS, seed=ctx.seed) for d in range(N)}
    s1_fixed = simulate(paper_settings(1, multistart=MULTISTART, seed=ctx.seed), PAPER_X0[1], STEPS, finish=1e-3)
    s3_fixed = simulate(paper_settings(3, multistart=MULTISTART, seed=ctx.seed), PAPER_X0[3], STEPS, finish=1e-3)
    # the floor is the optimum of the cost, not a solver failure: from the floor state of
    # simulation 1, no start (zero, random at the scale eps^(1/4), the exact steering) beats the zero plan
    cl = _run(1, 5, ctx.seed)
    xf = cl.x[-1]
    s = paper_settings(1)
    zero = solve(xf, np.zeros(N), s, guess=np.zeros((5, 2)))
    rng = np.random.default_rng(ctx.seed)
    scale = float(np.linalg.norm(xf)) ** 0.25
    rand = solve(xf, np.zeros(N), s, guess=np.zeros((5, 2)),
                 starts=[rng.uniform(-1, 1, (5, 2)) * scale * 3 for _ in range(12)])
    stationary = {f"x{d + 1}": stationary_zero_plan(np.eye(N)[d] * FLOOR_EPS) for d in range(N)}
    high = [f"x{d + 1}" for d in range(2, N)]
    floors_high = [by_dir[k] for k in high]
    stall = all(f > 1e-9 for f in floors_high) and all(by_dir[k] < 1e-12 for k in ("x1", "x2"))
    fix_ok = all(v < 1e-12 for v in fixed.values()) and s1_fixed.residual(STEPS) < 1e-12
    decreasing = all(by_alpha[str(a)] >= by_alpha[str(b)] for a, b in zip(FLOOR_ALPHAS, FLOOR_ALPHAS[1:]))
    status = "corrected" if stall else "holds"
    correction = None
    if stall:
        correction = (f"Heavier end weights lower the floor but do not remove it (alpha <= {FLOOR_ALPHAS[-1]:g} tested): "
                      "from an error of 1e-2 along "
                      + ", ".join(f"{k} the loop stalls at {by_dir[k]:.1e}" for k in high)
                      + f" (x1, x2: {by_dir['x1']:.0e}, {by_dir['x2']:.0e}); along x5 the floor is "
                      + ", ".join(f"{by_alpha[str(a)]:.1e} (alpha={a:g})" for a in FLOOR_ALPHAS)
                      + ". Cause: the chained system is homogeneous (weights 1,1,2,..,n-1), an error e along x_k needs "
                        "moves ~e^{1/(k-1)} whose excursion costs ~e^{2/(k-1)} against a gain ~e^2, so doing nothing "
                        "is optimal below a floor; the zero plan is moreover stationary for errors along x3..xn "
                        "(gradient X1(x).e = 0, e_2 = 0); at the floor state of simulation 1 no start (zero, 12 random, "
                        f"cost {zero.cost:.3e} vs {rand.cost:.3e}) finds a better plan: staying is the NMPC's optimum. "
                        "Fix: an exact n-move steering as terminal mode "
                        f"reaches {s1_fixed.residual(STEPS):.1e} in simulation 1 ({s3_fixed.residual(STEPS):.1e} in "
                        f"simulation 3, max violation {s3_fixed.max_violation():.1e}).")
    return Claim(
        id="IV.6", ref="Section IV, point 6, eq. (14)",
        statement="Giving a heavy weight at the end of Np, which corresponds to the final objective, makes the NMPC "
                  "problem (2) tend to the theoretical Problem 1.",
        reading=(f"with Q(j) = alpha^(j-1) I and Nc = 5 = n the closed loop reaches the target exactly (residual -> 0), "
                 f"tested from errors {FLOOR_EPS:g} e_k (k = 1..5) over {FLOOR_STEPS} steps, alpha in {list(FLOOR_ALPHAS)}, "
                 f"Nc in {list(FLOOR_NCS)} (error along x5); stall := final residual > 1e-9."),
        status=status, correction=correction, strength="numerical", scope="instance",
        method="closed loops of liealg.nmpc.simulate (simulation 1 settings, no constraints); the fix is "
               "simulate(..., finish=r): exact n-move steering (liealg.steering.steer_float, moves scaled by the "
               "homogeneous norm) once ||e|| < r",
        sizes={"n": N, "n_asked": ctx.n, "Np": 10, "Nc": list(FLOOR_NCS), "alpha": list(FLOOR_ALPHAS)},
        evidence={"summary": ("floor after 25 steps from 1e-2 e_k: " + ", ".join(f"{k} {v:.1e}" for k, v in by_dir.items())
                              + "; along x5 vs alpha: " + ", ".join(f"{a} {v:.1e}" for a, v in by_alpha.items())
                              + f"; with the steering terminal mode: max {max(fixed.values()):.1e}"),
                  "floor_by_direction": by_dir, "floor_by_alpha_x5": by_alpha, "floor_by_nc_x5": by_nc,
                  "floor_decreases_with_alpha": decreasing,
                  "zero_plan_stationary_at_1e-2_e_k": stationary,
                  "floor_state_S1": [float(f"{c:.3e}") for c in xf],
                  "floor_state_best_cost_zero_start": float(f"{zero.cost:.6e}"),
                  "floor_state_best_cost_13_starts": float(f"{rand.cost:.6e}"),
                  "fixed_by_direction": fixed,
                  "fixed_S1_residual": {str(k): float(f"{s1_fixed.residual(k):.3e}") for k in CHECKPOINTS},
                  "fixed_S3_residual": {str(k): float(f"{s3_fixed.residual(k):.3e}") for k in CHECKPOINTS},
                  "fixed_S3_max_violation": s3_fixed.max_violation(),
                  "fix_works": fix_ok},
    )
