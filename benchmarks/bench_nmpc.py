"""Speed of one NMPC solve, side by side, on the four simulations of Section V (Remark 4).

Run by hand: ``python benchmarks/bench_nmpc.py [--problems K] [--repeat R] [--baseline-problems B] [--sims 1,2,3,4]
[--skip sqp] [--before FILE]``.

``--before FILE`` adds a column for an earlier version of the solver, e.g. the one of the last
commit: ``git show HEAD:liealg/nmpc.py > /tmp/nmpc_before.py`` then ``--before /tmp/nmpc_before.py``
(the file is imported as a module of its own; it imports nothing else from the package).

# ---- the problems ---------------------------------------------------------------------------
Each simulation is run once in closed loop with this controller; the NMPC problems of steps
1..K (the transient; step 0 is the multistart, not timed) are recorded with their warm start
(the shifted previous plan).  Every solver then solves exactly these problems from exactly these
warm starts, and its final plan is scored with the same exact cost (liealg.nmpc.cost) and checked
against the same constraints (samples and 4 points per interval).

# ---- the solvers ----------------------------------------------------------------------------
- this controller: liealg.nmpc.solve (projected LM, analytic Jacobian; SLSQP when state bounds bind);
- before (optional): the ``solve`` of the file given with ``--before``, same problems, same warm starts;
- CasADi + IPOPT on the same exact discrete model (SX expressions of the group-law flow), exact Hessian;
- CasADi sqpmethod (qrqp) with the exact Hessian, CasADi's fastest configuration for this size;
- paper-like baseline: scipy BFGS (L-BFGS-B with bounds, SLSQP with state bounds) with finite-difference
  gradients on the *continuous* model integrated by solve_ivp (RK45, rtol 1e-8), which is what
  Remark 4's "2 s per optimisation" corresponds to; only B problems per simulation (it is slow).

CasADi is optional (``pip install casadi``); without it those columns say n/a.
"""
from __future__ import annotations

# ---- imports ----------------------------------------------------------------------------------
import argparse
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
def ours(problem, solver=solve):
    s, x0, yd, warm = problem
    t = time.perf_counter()
    rep = solver(x0, yd, s, guess=warm)
    return time.perf_counter() - t, rep.u


def load_before(path: str):
    """``solve`` of an earlier copy of liealg/nmpc.py, imported from ``path`` as a separate module."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("nmpc_before", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["nmpc_before"] = mod          # dataclasses look their module up there
    spec.loader.exec_module(mod)

    def run(x0, yd, s, guess=None):
        fields = {k: getattr(s, k) for k in s.__dataclass_fields__}
        return mod.solve(x0, yd, mod.NMPCSettings(**fields), guess=guess)

    return run


# ---- CasADi -------------------------------------------------------------------------------------
_CASADI = {}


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
    if kind == "ipopt":
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-10,
                "ipopt.max_iter": 500}
        solver = ca.nlpsol("ipopt_nmpc", "ipopt", nlp, opts)
    else:
        opts = {"qpsol": "qrqp", "hessian_approximation": "exact", "print_time": False, "print_header": False,
                "print_iteration": False, "print_status": False, "max_iter": 50, "tol_du": 1e-10, "tol_pr": 1e-10,
                "qpsol_options": {"print_iter": False, "print_header": False, "print_info": False,
                                  "error_on_fail": False}, "error_on_fail": False}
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
    f = lambda z: continuous_cost(s, x0, yd, z)[0]
    t = time.perf_counter()
    if s.x_max is not None:
        xm = float(s.x_max_vector().max())
        cons = {"type": "ineq", "fun": lambda z: xm - np.abs(continuous_cost(s, x0, yd, z)[1]).ravel()}
        lb, ub = s.bounds()
        res = minimize(f, warm.ravel(), method="SLSQP", bounds=list(zip(lb, ub)), constraints=[cons],
                       options={"maxiter": 200})
    elif s.u_max is not None:
        lb, ub = s.bounds()
        res = minimize(f, warm.ravel(), method="L-BFGS-B", bounds=list(zip(lb, ub)), options={"maxiter": 400})
    else:
        res = minimize(f, warm.ravel(), method="BFGS", options={"maxiter": 400, "gtol": 1e-6})
    return time.perf_counter() - t, res.x.reshape(s.Nc, 2)


# ---- the table ----------------------------------------------------------------------------------
def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=12, help="recorded NMPC problems per simulation (default 12)")
    ap.add_argument("--repeat", type=int, default=3, help="timing repeats per problem, the minimum is kept (default 3)")
    ap.add_argument("--baseline-problems", type=int, default=2, help="problems per simulation for the slow baseline")
    ap.add_argument("--sims", default="1,2,3,4", help="simulations to run, comma-separated (default 1,2,3,4)")
    ap.add_argument("--skip", default="", help="solvers to leave out, comma-separated (e.g. sqp: CasADi's sqpmethod "
                    "can take tens of seconds on a simulation-3 problem)")
    ap.add_argument("--before", default=None, help="a copy of an earlier liealg/nmpc.py to time side by side")
    args = ap.parse_args()
    try:
        import casadi  # noqa: F401
        have_casadi = True
    except ImportError:
        have_casadi = False
    import scipy.optimize  # noqa: F401  (import time is not solve time)

    solvers = [("this", ours)]
    if args.before:
        before = load_before(args.before)
        solvers.append(("before", lambda p: ours(p, before)))
    if have_casadi:
        solvers += [("ipopt", lambda p: casadi_solve(p, "ipopt")), ("sqp", lambda p: casadi_solve(p, "sqp"))]
    skip = {k for k in args.skip.split(",") if k}
    solvers = [(name, fn) for name, fn in solvers if name == "this" or name not in skip]
    names = [name for name, _ in solvers]
    print(f"median ms per solve (best of {args.repeat} repeats per problem), [spread: min-max over the repeats of the "
          f"median over the problems], ratio = solver / this; cost X/this: median and min over the problems")
    for sim in [int(k) for k in args.sims.split(",")]:
        problems = record_problems(sim, args.problems)
        times = {name: np.empty((len(problems), args.repeat)) for name in names}
        costs = {name: [] for name in names}
        viol = {name: 0.0 for name in names}
        for i, prob in enumerate(problems):
            s, x0, yd, _ = prob
            for name, fn in solvers:
                for rep in range(args.repeat):
                    dt, u = fn(prob)
                    times[name][i, rep] = dt
                costs[name].append(cost(x0, u, yd, s))
                viol[name] = max(viol[name], violation(s, x0, u))
        btimes, bratio = [], []
        for prob in problems[: args.baseline_problems]:
            s, x0, yd, _ = prob
            dt, u = baseline(prob)
            btimes.append(dt)
            bratio.append(cost(x0, u, yd, s) / max(cost(x0, solve(x0, yd, s, guess=prob[3]).u, yd, s), 1e-300))
        loop = simulate(paper_settings(sim, multistart=4), PAPER_X0[sim], 40)
        loop_med = 1e3 * statistics.median(r.seconds for r in loop.reports)
        med = {k: 1e3 * float(np.median(v.min(axis=1))) for k, v in times.items()}
        spread = {k: (1e3 * float(np.median(v, axis=0).min()), 1e3 * float(np.median(v, axis=0).max()))
                  for k, v in times.items()}
        this = med["this"]
        print(f"sim {sim} ({len(problems)} problems)")
        for name in names:
            r = [c / max(o, 1e-300) for c, o in zip(costs[name], costs["this"])]
            lo, hi = spread[name]
            print(f"  {name:>7}: {med[name]:8.3f} ms [{lo:7.3f}-{hi:7.3f}]  ratio {med[name] / this:6.2f}  "
                  f"cost/this median {statistics.median(r):.6f} min {min(r):.6f}  max viol {viol[name]:.1e}")
        bm = 1e3 * statistics.median(btimes) if btimes else float("nan")
        print(f"  BFGS-FD: {bm:8.1f} ms ({len(btimes)} problem(s))  ratio {bm / this:6.0f}  cost/this median "
              f"{statistics.median(bratio) if bratio else float('nan'):.4f}")
        print(f"  this, all 40 closed-loop steps (first-step multistart included): median {loop_med:.3f} ms")
    if not have_casadi:
        print("CasADi not installed (pip install casadi): no IPOPT / sqpmethod columns")


if __name__ == "__main__":
    main()
