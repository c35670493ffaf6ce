"""Run one of the four NMPC simulations of Section V (closed loop on the exact discrete model).

Examples: ``python -m verify nmpc --sim 1``, ``python -m verify nmpc --sim 3 --nc 4 --steps 20
--plot s3.png --json s3.json``.  The default settings are the paper's (n = 5, Te = 1, Np = 10,
Nc = 5, alpha = 5, Q(1) = I; simulation 2 adds |v|, |w| <= 2, simulations 3-4 also |x_i| <= 4).
"""
from __future__ import annotations

import argparse
import sys

from .errors import UsageError


def _floats(text: str) -> tuple:
    try:
        return tuple(float(t) for t in text.replace(";", ",").split(",") if t.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from .cli import positive_int

    parser.add_argument("--sim", type=int, choices=(1, 2, 3, 4), required=True, help="simulation of Section V (1..4)")
    parser.add_argument("--n", type=positive_int(2, "--n"), default=None,
                        help="dimension of the chained system (default 5; other n need --x0)")
    parser.add_argument("--nc", type=int, default=None, help="control horizon Nc (default 5)")
    parser.add_argument("--np", dest="np_", type=int, default=None, help="prediction horizon Np (default 10)")
    parser.add_argument("--alpha", type=float, default=None, help="weight growth alpha >= 1 of eq. (14) (default 5)")
    parser.add_argument("--x0", type=_floats, default=None, help="initial state, comma-separated (default: the paper's)")
    parser.add_argument("--umax", type=float, default=None, help="bound on |v| and |w| (default: the simulation's)")
    parser.add_argument("--xmax", type=float, default=None, help="bound on every |x_i| (default: the simulation's)")
    parser.add_argument("--steps", type=positive_int(1, "--steps"), default=40, help="sampling periods (default 40)")
    parser.add_argument("--multistart", type=int, default=None,
                        help="random starts of the first-step search (default: the settings' multistart)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first-step search (default 0)")
    parser.add_argument("--finish", type=float, default=None,
                        help="terminal mode: exact n-move steering once ||x|| < FINISH (the fix of the residual floor)")
    parser.add_argument("--plot", metavar="FILE.png", default=None, help="draw states and controls like Fig. 2")
    parser.add_argument("--json", metavar="FILE", default=None, help="write the run as JSON (- for stdout)")


def _settings(args):
    import numpy as np

    from liealg.nmpc import PAPER_X0, paper_settings

    n = args.n if args.n is not None else 5
    x0 = args.x0 if args.x0 is not None else (PAPER_X0[args.sim] if n == 5 else None)
    if x0 is None:
        raise UsageError(f"--n {n}: give --x0 with {n} numbers (the paper's initial states are for n = 5)")
    if len(x0) != n:
        raise UsageError(f"--x0 has {len(x0)} numbers but n = {n} (set --n for another dimension)")
    changes = {"n": n, "seed": args.seed}
    if args.multistart is not None:
        changes["multistart"] = args.multistart
    if args.nc is not None:
        changes["Nc"] = args.nc
    if args.np_ is not None:
        changes["Np"] = args.np_
    if args.alpha is not None:
        changes["alpha"] = args.alpha
    if args.umax is not None:
        changes["u_max"] = (args.umax, args.umax)
    if args.xmax is not None:
        changes["x_max"] = args.xmax
    if args.multistart is not None and args.multistart < 0:
        raise UsageError(f"--multistart must be >= 0, got {args.multistart}")
    try:
        s = paper_settings(args.sim, **changes)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if s.x_max is not None and np.any(np.abs(np.asarray(x0)) > s.x_max_vector()):
        raise UsageError(f"infeasible: x0 = {tuple(x0)} is outside the state bounds |x_i| <= {s.x_max}")
    if args.finish is not None and not args.finish > 0:
        raise UsageError(f"--finish must be positive, got {args.finish}")
    return s, x0


def run(args) -> int:
    import numpy as np

    from liealg.nmpc import simulate

    from .report import table, write_json

    s, x0 = _settings(args)
    cl = simulate(s, x0, args.steps, finish=args.finish)
    checkpoints = [k for k in (10, 20, 40) if k <= args.steps]
    failures = cl.failures()
    solve_ms = [round(1e3 * r.seconds, 4) for r in cl.reports]
    out = sys.stderr if args.json == "-" else sys.stdout   # --json -: stdout is the JSON alone
    rows = [(str(k), f"{cl.residual(k):.3e}") for k in checkpoints + ([args.steps] if args.steps not in checkpoints else [])]
    print(f"simulation {args.sim}: n = {s.n}, Np = {s.Np}, Nc = {s.Nc}, alpha = {s.alpha:g}, "
          f"u_max = {s.u_max}, x_max = {s.x_max}, x0 = {tuple(x0)}", file=out)
    print(table(("step", "||x - target||"), rows), file=out)
    print(f"max |u| = {np.max(np.abs(cl.u)):.4g}, max |x| (between samples) = {np.max(cl.between_samples_max_abs()):.4g}, "
          f"max violation = {cl.max_violation():.2e}", file=out)
    fs = cl.first_search
    print(f"solve time: median {np.median(solve_ms):.3f} ms, first {solve_ms[0]:.1f} ms (first-step search), "
          f"max {max(solve_ms):.1f} ms; failed solves: {len(failures)}", file=out)
    if fs is not None:
        print(f"first-step search: {fs.starts} starts, {fs.distinct_minima} distinct minima, "
              f"best cost {fs.best_cost:.10g}, {fs.seconds:.3f} s", file=out)
    for f in failures:
        print(f"  step {f['step']}: {f['status']} (cost {f['cost']:.4g}, violation {f['violation']:.1e})", file=sys.stderr)
    if args.json:
        write_json(args.json, {
            "sim": args.sim, "n": s.n, "np": s.Np, "nc": s.Nc, "alpha": s.alpha,
            "u_max": s.u_max, "x_max": s.x_max,
            "x": cl.x.tolist(), "u": cl.u.tolist(),
            "residual": {str(k): cl.residual(k) for k in checkpoints},
            "max_abs_u": float(np.max(np.abs(cl.u))),
            "max_abs_x": float(np.max(cl.between_samples_max_abs())),
            "max_violation": cl.max_violation(),
            "solve_ms": solve_ms,
            "cost": [c if np.isfinite(c) else None for c in cl.costs()],   # None: a steering (terminal mode) step
            "first_search": None if fs is None else {"starts": fs.starts, "distinct_minima": fs.distinct_minima,
                                                     "best_cost": fs.best_cost, "seconds": fs.seconds},
            "failures": failures,
        })
    if args.plot:
        from .plots import plot_closed_loop

        try:
            plot_closed_loop(cl, args.plot, title=f"Simulation {args.sim} (Nc = {s.Nc})", sim=args.sim if s.n == 5 else None)
        except ImportError as exc:
            raise UsageError(f"--plot needs matplotlib (pip install chained-nmpc[plot]): {exc}") from None
        print(f"figure written to {args.plot}", file=out)
    return 0
