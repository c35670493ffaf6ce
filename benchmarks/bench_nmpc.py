"""Speed of one NMPC solve, side by side, on the four simulations of Section V (Remark 4).

Run by hand: ``python benchmarks/bench_nmpc.py [--problems K] [--repeat R] [--baseline-problems B] [--sims 1,2,3,4]
[--skip sqp,sqp-tight] [--sqp-sims 1,2] [--engine auto|compiled|numpy] [--before FILE] [--json FILE]``.

``--engine`` chooses this controller's inner loop (``NMPCSettings.engine``: ``auto`` is the compiled
one when numba is installed); when it is not the numpy one, a row "numpy" times the same controller
on its pure-numpy reference loop side by side (``--skip numpy`` leaves it out).

``--before PATH`` adds a column for an earlier version of the solver, e.g. the one of the last
commit: ``git worktree add /tmp/before HEAD`` then ``--before /tmp/before`` (a checkout, whose
``liealg`` is imported apart from this one), or a single-file ``liealg/nmpc.py`` of before the
package ``liealg.nmpc`` (``git show <commit>:liealg/nmpc.py > /tmp/nmpc_before.py``).

# ---- the problems ---------------------------------------------------------------------------
Each simulation is run once in closed loop with this controller; the NMPC problems of steps
1..K (the transient; step 0 is the multistart, not timed) are recorded with their warm start
(the shifted previous plan).  Every solver then solves exactly these problems from exactly these
warm starts, and its final plan is scored with the same exact cost (liealg.nmpc.cost) and checked
against the same constraints (samples and 4 points per interval).

# ---- the timing ----------------------------------------------------------------------------
Each problem is timed two ways: "warm", the best of R back-to-back repeats of the same solve
(timeit style), and "interleaved", the best of R rounds in which every solver solves it once in
turn (the order rotates from round to round).  On this machine a numpy-based solve is up to 2x slower when other code
ran just before (even a 0.3 ms pure-Python loop), a compiled one much less: the two columns bracket what a
control loop sees.

# ---- the solvers ----------------------------------------------------------------------------
- this controller: liealg.nmpc.solve (projected LM, analytic Jacobian; SLSQP when state bounds bind), on
  the engine of ``--engine``;
- numpy: the same solve on the pure-numpy reference loop (``engine="numpy"``), when "this" is compiled;
- before (optional): the ``solve`` of the file given with ``--before``, same problems, same warm starts;
- CasADi + IPOPT on the same exact discrete model (SX expressions of the group-law flow), exact Hessian,
  at tolerance 1e-10 ("ipopt") and 1e-14 ("ipopt-tight");
- CasADi sqpmethod (qrqp) with the exact Hessian, CasADi's fastest configuration for this size, at
  tolerance 1e-10 ("sqp") and 1e-14 ("sqp-tight").  CasADi's tolerances are absolute (KKT error):
  at 1e-10 both stop at 0 iterations on nearly converged warm starts whose cost is still up to 1e-5
  (relative) above the minimum; the tight rows reach this controller's cost (its tolerance is
  1e-10 relative) and are the comparison at equal cost.  Every row says on how many problems its
  final cost is worse / better than this controller's (relative 1e-8).  sqpmethod runs on
  simulations 1 and 2 by default (``--sqp-sims``): with the state bounds of simulations 3-4 its
  QP iterations take tens of seconds per solve;
- paper-like baseline: scipy BFGS (L-BFGS-B with bounds, SLSQP with state bounds) with finite-difference
  gradients on the *continuous* model integrated by solve_ivp (RK45, rtol 1e-8), which is what
  Remark 4's "2 s per optimisation" corresponds to; only B problems per simulation (it is slow).

CasADi is optional (``pip install casadi``); without it those columns say n/a.
"""

from __future__ import annotations

# ---- imports ----------------------------------------------------------------------------------
import argparse
import dataclasses
import os
import statistics
import sys
import time

import numpy as np

from liealg.nmpc import PAPER_X0, cost, paper_settings, predict_with_jacobian, simulate, solve  # pip install -e .


def record_problems(sim: int, k: int):
    """(settings, start state, y_d, warm start) of steps 1..k of the closed loop of simulation ``sim``."""
    s = paper_settings(sim, multistart=4)
    cl = simulate(s, PAPER_X0[sim], k + 1)
    problems = []
    for step in range(1, k + 1):
        prev = cl.reports[step - 1].u
        warm = np.vstack([prev[1:], prev[-1:]])
        problems.append((s, cl.x[step].copy(), np.zeros(s.n), warm))
    return problems


def violation(s, x0, u) -> float:
    if s.x_max is None and s.u_max is None:
        return 0.0
    v = 0.0
    if s.u_max is not None:
        v = max(v, float(np.max(np.abs(u) - np.asarray(s.u_max))))
    if s.x_max is not None:
        X, _ = predict_with_jacobian(x0, u, s, substeps=4)
        v = max(v, float(np.max(np.abs(X) - s.x_max_vector())))
    return max(v, 0.0)


# ---- this controller ----------------------------------------------------------------------------
def ours(problem, solver=solve, engine=None):
    s, x0, yd, warm = problem
    if engine is not None:
        s = _with_engine(s, engine)
    t = time.perf_counter()
    rep = solver(x0, yd, s, guess=warm)
    return time.perf_counter() - t, rep.u


_ENGINE_SETTINGS: dict = {}


def _with_engine(s, engine: str):
    """``s`` with ``engine`` (built once per settings, so that the solver's per-settings constants are reused)."""
    key = (s, engine)
    if key not in _ENGINE_SETTINGS:
        _ENGINE_SETTINGS[key] = dataclasses.replace(s, engine=engine)
    return _ENGINE_SETTINGS[key]


def _import_checkout(root: str):
    """``liealg.nmpc`` of the checkout ``root``, imported beside this one (``sys.modules`` restored)."""
    import importlib

    saved = {k: v for k, v in sys.modules.items() if k == "liealg" or k.startswith("liealg.")}
    for k in saved:
        del sys.modules[k]
    sys.path.insert(0, root)
    try:
        return importlib.import_module("liealg.nmpc")
    finally:
        sys.path.remove(root)
        for k in [k for k in sys.modules if k == "liealg" or k.startswith("liealg.")]:
            del sys.modules[k]
        sys.modules.update(saved)


def load_before(path: str):
    """``solve`` of an earlier version: a checkout directory, or a single-file liealg/nmpc.py."""
    import importlib.util
    import os

    if os.path.isdir(path):
        mod = _import_checkout(path)
    else:
        spec = importlib.util.spec_from_file_location("nmpc_before", path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules["nmpc_before"] = mod  # dataclasses look their module up there
        spec.loader.exec_module(mod)

    def run(x0, yd, s, guess=None):
        key = ("before", s)
        if key not in _ENGINE_SETTINGS:
            known = mod.NMPCSettings.__dataclass_fields__  # an earlier version may lack newer fields
            fields = {k: getattr(s, k) for k in s.__dataclass_fields__ if k in known and getattr(s, k) is not None}
            _ENGINE_SETTINGS[key] = mod.NMPCSettings(**fields)
        return mod.solve(x0, yd, _ENGINE_SETTINGS[key], guess=guess)

    return run


# ---- CasADi -------------------------------------------------------------------------------------
_CASADI = {}

#: CasADi's tolerance per configuration.  At 1e-10 (absolute, on the KKT error) IPOPT and
#: sqpmethod stop at 0 iterations on nearly converged warm starts whose cost is still up to 1e-5
#: (relative) above the minimum; at 1e-14 they reach this controller's cost (relative tol 1e-10)
#: or lower.  Both are timed: the "-tight" rows are the comparison at equal cost ("ipopt-tight"
#: also keeps the bounds exact: bound_relax_factor 0).
TOLERANCES = {"ipopt": 1e-10, "ipopt-tight": 1e-14, "sqp": 1e-10, "sqp-tight": 1e-14}


def casadi_solver(s, kind: str):
    """An nlpsol for the exact discrete problem with parameters (x0, y_d), built once per settings."""
    import casadi as ca

    key = (s, kind)
    if key in _CASADI:
        return _CASADI[key]
    n, Np, Nc, T = s.n, s.Np, s.Nc, s.Te
    z = ca.SX.sym("z", 2 * Nc)
    p = ca.SX.sym("p", 2 * n)
    x = [p[i] for i in range(n)]
    yd = [p[n + i] for i in range(n)]
    scale = float(s.weights()[-1])
    J = 0
    g = []
    sub = 4 if s.x_max is not None else 1

    def flow(x, v, w, t):
        out = [x[0] + v * t, x[1] + w * t]
        for k in range(2, n):
            acc = x[k]
            c = 1.0
            for m in range(1, k):
                c = c * (v * t) / m
                acc = acc + c * x[k - m]
            # v^{k-1} w t^k / k!
            term = w * t
            for m in range(1, k):
                term = term * (v * t) / (m + 1)
            out.append(acc + term)
        return out

    for j in range(Np):
        i = min(j, Nc - 1)
        v, w = z[2 * i], z[2 * i + 1]
        if sub > 1:
            for m in range(1, sub):
                g.extend(flow(x, v, w, T * m / sub))
        x = flow(x, v, w, T)
        if sub > 1:
            g.extend(x)
        wj = s.weights()[j] / scale
        J = J + wj * sum((x[k] - yd[k]) ** 2 for k in range(n))
    nlp = {"x": z, "p": p, "f": J}
    if g:
        nlp["g"] = ca.vertcat(*g)
    tol = TOLERANCES[kind]
    if kind.startswith("ipopt"):
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": tol, "ipopt.max_iter": 500}
        if kind == "ipopt-tight":
            # IPOPT relaxes every bound by 1e-8 (relative) by default and then reports costs below the
            # true minimum at a 2e-8 violation; the tight configuration solves the same problem exactly
            opts["ipopt.bound_relax_factor"] = 0.0
        solver = ca.nlpsol("ipopt_nmpc", "ipopt", nlp, opts)
    else:
        opts = {
            "qpsol": "qrqp",
            "hessian_approximation": "exact",
            "print_time": False,
            "print_header": False,
            "print_iteration": False,
            "print_status": False,
            "max_iter": 50,
            "tol_du": tol,
            "tol_pr": tol,
            "qpsol_options": {"print_iter": False, "print_header": False, "print_info": False, "error_on_fail": False},
            "error_on_fail": False,
        }
        solver = ca.nlpsol("sqp_nmpc", "sqpmethod", nlp, opts)
    _CASADI[key] = (solver, len(g))
    return _CASADI[key]


def casadi_solve(problem, kind: str):
    s, x0, yd, warm = problem
    solver, ng = casadi_solver(s, kind)
    lb, ub = s.bounds()
    args = {"x0": warm.ravel(), "p": np.concatenate([x0, yd]), "lbx": lb, "ubx": ub}
    if ng:
        xm = float(s.x_max_vector().max())
        args["lbg"] = -xm
        args["ubg"] = xm
    t = time.perf_counter()
    sol = solver(**args)
    dt = time.perf_counter() - t
    return dt, np.array(sol["x"]).ravel().reshape(s.Nc, 2)


# ---- paper-like baseline: FD quasi-Newton on the continuous model ------------------------------
def continuous_cost(s, x0, yd, z):
    from scipy.integrate import solve_ivp

    u = z.reshape(s.Nc, 2)
    x = np.array(x0, dtype=float)
    J = 0.0
    scale = float(s.weights()[-1])
    xs = []
    for j in range(s.Np):
        v, w = u[min(j, s.Nc - 1)]

        def rhs(t, y, v=v, w=w):
            dy = np.empty_like(y)
            dy[0] = v
            dy[1] = w
            dy[2:] = y[1:-1] * v
            return dy

        sol = solve_ivp(rhs, (0.0, s.Te), x, rtol=1e-8, atol=1e-10)
        x = sol.y[:, -1]
        xs.append(x)
        J += s.weights()[j] / scale * float(np.sum((x - yd) ** 2))
    return J, np.array(xs)


def baseline(problem):
    from scipy.optimize import minimize

    s, x0, yd, warm = problem

    def f(z):
        return continuous_cost(s, x0, yd, z)[0]

    t = time.perf_counter()
    if s.x_max is not None:
        xm = float(s.x_max_vector().max())
        cons = {"type": "ineq", "fun": lambda z: xm - np.abs(continuous_cost(s, x0, yd, z)[1]).ravel()}
        lb, ub = s.bounds()
        res = minimize(
            f, warm.ravel(), method="SLSQP", bounds=list(zip(lb, ub)), constraints=[cons], options={"maxiter": 200}
        )
    elif s.u_max is not None:
        lb, ub = s.bounds()
        res = minimize(f, warm.ravel(), method="L-BFGS-B", bounds=list(zip(lb, ub)), options={"maxiter": 400})
    else:
        res = minimize(f, warm.ravel(), method="BFGS", options={"maxiter": 400, "gtol": 1e-6})
    return time.perf_counter() - t, res.x.reshape(s.Nc, 2)


# ---- the table ----------------------------------------------------------------------------------
#: A solver's final cost is "worse" than this controller's when above it by more than this (relative).
COST_RTOL = 1e-8


def compare_costs(costs: list, ours: list) -> dict:
    """Worse / better counts (relative COST_RTOL) and the largest cost ratio against this controller."""
    ratio = [c / max(o, 1e-300) for c, o in zip(costs, ours)]
    return {
        "worse": sum(r > 1 + COST_RTOL for r in ratio),
        "better": sum(r < 1 - COST_RTOL for r in ratio),
        "max_cost_ratio": max(ratio),
        "min_cost_ratio": min(ratio),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=12, help="recorded NMPC problems per simulation (default 12)")
    ap.add_argument("--repeat", type=int, default=3, help="timing repeats per problem, the minimum is kept (default 3)")
    ap.add_argument("--baseline-problems", type=int, default=2, help="problems per simulation for the slow baseline")
    ap.add_argument("--sims", default="1,2,3,4", help="simulations to run, comma-separated (default 1,2,3,4)")
    ap.add_argument(
        "--skip",
        default="",
        help="solvers to leave out, comma-separated (e.g. sqp,sqp-tight: CasADi's "
        "sqpmethod can take tens of seconds on a simulation-3 problem)",
    )
    ap.add_argument(
        "--sqp-sims",
        default="1,2",
        help="simulations on which CasADi's sqpmethod rows run (default 1,2: "
        "on simulation 3 a trial run took 35-50 s per solve and diverged)",
    )
    ap.add_argument(
        "--engine",
        default="auto",
        choices=("auto", "compiled", "numpy"),
        help="this controller's inner loop (default auto: compiled when numba is installed)",
    )
    ap.add_argument(
        "--before", default=None, help="an earlier checkout (or single-file liealg/nmpc.py) to time side by side"
    )
    ap.add_argument("--json", default=None, help="write the rows of the table to this file")
    args = ap.parse_args()
    try:
        import casadi  # noqa: F401

        have_casadi = True
    except ImportError:
        have_casadi = False
    import scipy.linalg.lapack  # noqa: F401
    import scipy.optimize  # noqa: F401  (import time is not solve time)

    from liealg.nmpc.engine import resolve_engine

    compiled = resolve_engine(args.engine) is not None
    solvers = [("this", lambda p: ours(p, engine=args.engine))]
    if compiled:
        solvers.append(("numpy", lambda p: ours(p, engine="numpy")))
    if args.before:
        before = load_before(args.before)
        solvers.append(("before", lambda p: ours(p, before)))
    if have_casadi:
        solvers += [(kind, lambda p, kind=kind: casadi_solve(p, kind)) for kind in TOLERANCES]
    skip = {k for k in args.skip.split(",") if k}
    solvers = [(name, fn) for name, fn in solvers if name == "this" or name not in skip]
    names = [name for name, _ in solvers]
    print(
        f"this = liealg.nmpc.solve on the {'compiled' if compiled else 'numpy'} engine (--engine {args.engine}); "
        f"load average at the start {os.getloadavg()[0]:.2f}"
    )
    print(
        f"median over the problems of the ms per solve, each problem timed two ways: warm = best of "
        f"{args.repeat} back-to-back repeats of that solve (timeit style); interleaved = best of {args.repeat} "
        f"rounds in which every solver solves the problem once in turn (each solve follows other code, as in a "
        f"control loop); ratio = solver / this in each way;\n"
        f"cost against this: worse / better = problems where the final cost is above / below this "
        f"controller's by more than {COST_RTOL:g} (relative), and the range of cost / this cost - 1"
    )
    rows = []
    all_solvers, all_names = solvers, names
    sqp_sims = {int(k) for k in args.sqp_sims.split(",") if k}
    for sim in [int(k) for k in args.sims.split(",")]:
        solvers = [(nm, fn) for nm, fn in all_solvers if sim in sqp_sims or not nm.startswith("sqp")]
        names = [nm for nm, _ in solvers]
        if len(names) < len(all_names):
            print(f"sim {sim}: sqpmethod rows not run (--sqp-sims {args.sqp_sims})")
        problems = record_problems(sim, args.problems)
        warm = {name: np.empty((len(problems), args.repeat)) for name in names}
        times = {name: np.empty((len(problems), args.repeat)) for name in names}
        costs = {name: [0.0] * len(problems) for name in names}
        viol = {name: 0.0 for name in names}
        for i, prob in enumerate(problems):
            s, x0, yd, _ = prob
            for name, fn in solvers:
                for rep in range(args.repeat):
                    dt, u = fn(prob)
                    warm[name][i, rep] = dt
                costs[name][i] = cost(x0, u, yd, s)
                viol[name] = max(viol[name], violation(s, x0, u))
        for rep in range(args.repeat):
            order = solvers[rep % len(solvers) :] + solvers[: rep % len(solvers)]  # each solver leads in turn
            for i, prob in enumerate(problems):
                for name, fn in order:
                    times[name][i, rep] = fn(prob)[0]
        btimes, bcosts, bours = [], [], []
        for prob in problems[: args.baseline_problems]:
            s, x0, yd, _ = prob
            dt, u = baseline(prob)
            btimes.append(dt)
            bcosts.append(cost(x0, u, yd, s))
            bours.append(cost(x0, solve(x0, yd, _with_engine(s, args.engine), guess=prob[3]).u, yd, s))
        loop = simulate(paper_settings(sim, multistart=4, engine=args.engine), PAPER_X0[sim], 40)
        loop_med = 1e3 * statistics.median(r.seconds for r in loop.reports)
        med = {k: 1e3 * float(np.median(v.min(axis=1))) for k, v in times.items()}
        wmed = {k: 1e3 * float(np.median(v.min(axis=1))) for k, v in warm.items()}
        this, wthis = med["this"], wmed["this"]
        print(f"sim {sim} ({len(problems)} problems)       warm ms  ratio | interleaved ms  ratio | cost against this")
        for name in names:
            cmp = compare_costs(costs[name], costs["this"])
            print(
                f"  {name:>11}: {wmed[name]:9.3f} {wmed[name] / wthis:6.2f} | {med[name]:14.3f} "
                f"{med[name] / this:6.2f} | "
                f"worse {cmp['worse']:2d} better {cmp['better']:2d}  relative {cmp['min_cost_ratio'] - 1:+.1e} .. "
                f"{cmp['max_cost_ratio'] - 1:+.1e}  max viol {viol[name]:.1e}"
            )
            rows.append(
                {
                    "sim": sim,
                    "solver": name,
                    "problems": len(problems),
                    "warm_ms": wmed[name],
                    "warm_ratio": wmed[name] / wthis,
                    "interleaved_ms": med[name],
                    "interleaved_ratio": med[name] / this,
                    **cmp,
                    "max_violation": viol[name],
                }
            )
        if btimes:
            bm = 1e3 * statistics.median(btimes)
            cmp = compare_costs(bcosts, bours)
            print(
                f"      BFGS-FD: {bm:9.1f} {bm / wthis:6.0f} | (timed once, {len(btimes)} problem(s))     | "
                f"worse {cmp['worse']:2d} better {cmp['better']:2d}  relative {cmp['min_cost_ratio'] - 1:+.1e} .. "
                f"{cmp['max_cost_ratio'] - 1:+.1e}"
            )
            rows.append(
                {
                    "sim": sim,
                    "solver": "BFGS-FD",
                    "problems": len(btimes),
                    "warm_ms": bm,
                    "warm_ratio": bm / wthis,
                    "interleaved_ms": None,
                    "interleaved_ratio": None,
                    **cmp,
                    "max_violation": None,
                }
            )
        print(f"  this, all 40 closed-loop steps (first-step multistart included): median {loop_med:.3f} ms")
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    if not have_casadi:
        print("CasADi not installed (pip install casadi): no IPOPT / sqpmethod rows")
    if args.json:
        import json

        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(
                {
                    "columns": list(rows[0]) if rows else [],
                    "rows": rows,
                    "cost_rtol": COST_RTOL,
                    "tolerances": TOLERANCES,
                },
                fh,
                indent=1,
            )


if __name__ == "__main__":
    main()
