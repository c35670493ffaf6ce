"""Run one of the four NMPC simulations of Section V, or the same NMPC on the user's own model.

Examples: ``python -m verify nmpc --sim 1``, ``python -m verify nmpc --sim 3 --nc 4 --steps 20
--plot s3.png --json s3.json``.  The default settings are the paper's (n = 5, Te = 1, Np = 10,
Nc = 5, alpha = 5, Q(1) = I; simulation 2 adds |v|, |w| <= 2, simulations 3-4 also |x_i| <= 4).

The user's model (:mod:`verify.nmpc_model`): ``python -m verify nmpc --vars x,y,theta,phi --field
'cos(theta),sin(theta),tan(phi),0' --field '0,0,0,1' --x0 0,0.5,0,0 --xmax phi=1.2``.
"""

from __future__ import annotations

import argparse
import sys

from .errors import UsageError

#: Largest state dimension, horizons, steps and multistart count ``nmpc`` accepts (the budget may refuse less).
N_LIMIT, NP_LIMIT, STEPS_LIMIT, MULTISTART_LIMIT = 30, 200, 10**9, 64
#: Largest weight alpha^(Np-1) of eq. (14): beyond it the cost overflows double precision.
WEIGHT_LIMIT = 1e100
#: The error below which ``--finish`` (given without a value) hands over to exact steering.
FINISH_RADIUS = 1e-2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from .budget import NC_LIMIT
    from .numbers import MAGNITUDE, SEED_LIMIT, bounds, integer, real, vector

    parser.add_argument(
        "--sim",
        type=int,
        choices=(1, 2, 3, 4),
        default=None,
        help="simulation of Section V (1..4); or give your own model with --vars and --field",
    )
    parser.add_argument("--vars", default=None, help="your model: comma-separated state names (then --field, --x0)")
    parser.add_argument(
        "--field",
        action="append",
        default=None,
        metavar="EXPRS",
        help="one input field of your model, comma-separated components (repeat per input)",
    )
    parser.add_argument(
        "--target",
        type=vector("--target", MAGNITUDE, N_LIMIT),
        default=None,
        metavar="T",
        help="your model: the reference state, comma-separated numbers (default the origin)",
    )
    parser.add_argument(
        "--n",
        type=integer("--n", 2, N_LIMIT),
        default=None,
        help="dimension of the chained system (default 5; other n need --x0)",
    )
    parser.add_argument("--nc", type=integer("--nc", 1, NC_LIMIT), default=None, help="control horizon Nc (default 5)")
    parser.add_argument(
        "--np",
        dest="np_",
        type=integer("--np", 1, NP_LIMIT),
        default=None,
        help=f"prediction horizon Np >= Nc (default 10, at most {NP_LIMIT})",
    )
    parser.add_argument(
        "--alpha",
        type=real("--alpha", 1.0, MAGNITUDE),
        default=None,
        help="weight growth alpha >= 1 of eq. (14) (default 5)",
    )
    parser.add_argument(
        "--x0",
        type=vector("--x0", MAGNITUDE, N_LIMIT),
        default=None,
        help=f"initial state, comma-separated finite numbers, |x_i| <= {MAGNITUDE:g} (default: the paper's)",
    )
    parser.add_argument(
        "--umax",
        type=bounds("--umax"),
        default=None,
        help="bound on every |u_i| (|v| and |w|), or one per input, comma-separated "
        "(default: the simulation's; none for your model)",
    )
    parser.add_argument(
        "--xmax",
        type=bounds("--xmax", named=True),
        default=None,
        help="bound on every |x_i|, or NAME=VALUE pairs for some states (e.g. phi=1.2), "
        "comma-separated (default: the simulation's; none for your model)",
    )
    parser.add_argument(
        "--steps",
        type=integer("--steps", 1, STEPS_LIMIT),
        default=40,
        help="sampling periods (default 40; the budget bounds it)",
    )
    parser.add_argument(
        "--multistart",
        type=integer("--multistart", 0, MULTISTART_LIMIT),
        default=None,
        help="random starts of the first-step search (default: the settings' multistart)",
    )
    parser.add_argument(
        "--seed", type=integer("--seed", 0, SEED_LIMIT - 1), default=0, help="seed of the first-step search (default 0)"
    )
    parser.add_argument(
        "--finish",
        type=real("--finish", 0.0, MAGNITUDE, strict_low=True),
        default=None,
        nargs="?",
        const=FINISH_RADIUS,
        metavar="R",
        help="terminal mode: exact n-move steering once ||x - target|| < R (default R = "
        f"{FINISH_RADIUS:g}), the fix of the residual floor; for your model, through its "
        "chained form (constructed, or given with --transform/--inputs)",
    )
    parser.add_argument(
        "--transform",
        default=None,
        metavar="X",
        help="your model, with --finish: its chained coordinates x1..xn, as chained --transform takes "
        "them (needs --inputs)",
    )
    parser.add_argument(
        "--inputs",
        default=None,
        metavar="VW",
        help="your model, with --finish: the chained inputs v, w in the states and u1, u2, as chained "
        "--inputs takes them",
    )
    parser.add_argument(
        "--budget",
        type=real("--budget"),
        default=120.0,
        help="refuse a run estimated (steps x cost per step) longer than this many seconds, and "
        "stop one that runs longer (default 120)",
    )
    parser.add_argument("--plot", metavar="FILE.png", default=None, help="draw states and controls like Fig. 2")
    parser.add_argument("--json", metavar="FILE", default=None, help="write the run as JSON (- for stdout)")


def _settings(args):
    import numpy as np

    from liealg.nmpc import PAPER_X0, paper_settings

    for option in ("field", "target", "transform", "inputs"):
        if getattr(args, option) is not None:
            raise UsageError(f"--{option} needs --vars (your model); --sim runs the paper's chained system")
    if isinstance(args.xmax, dict):
        raise UsageError("--xmax NAME=VALUE needs --vars (your model); with --sim give one number")
    for option, value in (("--umax", args.umax), ("--xmax", args.xmax)):
        if value is not None and len(value) not in (1, 2 if option == "--umax" else len(value)):
            raise UsageError(f"{option}: give one number or one per input (v, w), got {len(value)}")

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
        changes["u_max"] = args.umax * 2 if len(args.umax) == 1 else args.umax
    if args.xmax is not None:
        changes["x_max"] = args.xmax[0] if len(args.xmax) == 1 else args.xmax
    if args.multistart is not None and args.multistart < 0:
        raise UsageError(f"--multistart must be >= 0, got {args.multistart}")
    try:
        s = paper_settings(args.sim, **changes)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    import math

    if (s.Np - 1) * math.log10(s.alpha) > math.log10(WEIGHT_LIMIT):
        raise UsageError(
            f"--alpha {s.alpha:g} with --np {s.Np}: the weight alpha^(Np-1) of eq. (14) exceeds "
            f"{WEIGHT_LIMIT:.0e} (the cost would overflow); choose a smaller --np or --alpha"
        )
    if s.x_max is not None and np.any(np.abs(np.asarray(x0)) > s.x_max_vector()):
        raise UsageError(f"infeasible: x0 = {tuple(x0)} is outside the state bounds |x_i| <= {s.x_max}")
    if args.finish is not None and not args.finish > 0:
        raise UsageError(f"--finish must be positive, got {args.finish}")
    return s, x0


def run(args) -> int:
    import numpy as np

    from liealg.nmpc import simulate

    if args.vars is not None:
        if args.sim is not None:
            raise UsageError("give --sim (the paper's simulations) or --vars/--field (your model), not both")
        from .nmpc_model import run_model

        return run_model(args)
    if args.sim is None:
        raise UsageError("nmpc needs --sim 1..4 (the paper's simulations) or --vars and --field (your model)")

    from .budget import BudgetExceeded, Deadline, check_budget, nmpc_estimate, refuse_over
    from .report import table, write_json

    budget = check_budget(args.budget)
    s, x0 = _settings(args)
    estimate = nmpc_estimate(args.steps, s.n, s.Np, s.Nc, s.random_starts())
    refuse_over(
        estimate,
        budget,
        f"nmpc --steps {args.steps} (Np = {s.Np}, Nc = {s.Nc}, n = {s.n})",
        "fewer --steps or a smaller --np/--nc",
    )
    deadline = Deadline(budget, f"nmpc --steps {args.steps}")
    try:
        with deadline, np.errstate(all="ignore"):
            cl = simulate(s, x0, args.steps, finish=args.finish)
    except BudgetExceeded:
        raise UsageError(deadline.message()) from None
    if not (np.all(np.isfinite(cl.x)) and np.all(np.isfinite(cl.u))):
        raise UsageError(
            f"nmpc: the closed loop left double precision (non-finite states or controls) from "
            f"x0 = {tuple(x0)}; choose a smaller --x0, --alpha or --np"
        )
    checkpoints = [k for k in (10, 20, 40) if k <= args.steps]
    failures = cl.failures()
    solve_ms = [round(1e3 * r.seconds, 4) for r in cl.reports]
    out = sys.stderr if args.json == "-" else sys.stdout  # --json -: stdout is the JSON alone
    rows = [
        (str(k), f"{cl.residual(k):.3e}") for k in checkpoints + ([args.steps] if args.steps not in checkpoints else [])
    ]
    print(
        f"simulation {args.sim}: n = {s.n}, Np = {s.Np}, Nc = {s.Nc}, alpha = {s.alpha:g}, "
        f"u_max = {s.u_max}, x_max = {s.x_max}, x0 = {tuple(x0)}",
        file=out,
    )
    print(table(("step", "||x - target||"), rows), file=out)
    print(
        f"max |u| = {np.max(np.abs(cl.u)):.4g}, max |x| (between samples) = "
        f"{np.max(cl.between_samples_max_abs()):.4g}, "
        f"max violation = {cl.max_violation():.2e}",
        file=out,
    )
    fs = cl.first_search
    print(
        f"solve time: median {np.median(solve_ms):.3f} ms, first {solve_ms[0]:.1f} ms (first-step search), "
        f"max {max(solve_ms):.1f} ms; failed solves: {len(failures)}",
        file=out,
    )
    if fs is not None:
        print(
            f"first-step search: {fs.starts} starts, {fs.distinct_minima} distinct minima, "
            f"best cost {fs.best_cost:.10g}, {fs.seconds:.3f} s",
            file=out,
        )
    for f in failures:
        print(
            f"  step {f['step']}: {f['status']} (cost {f['cost']:.4g}, violation {f['violation']:.1e})", file=sys.stderr
        )
    if args.json:
        write_json(
            args.json,
            {
                "sim": args.sim,
                "n": s.n,
                "np": s.Np,
                "nc": s.Nc,
                "alpha": s.alpha,
                "u_max": s.u_max,
                "x_max": s.x_max,
                "x": cl.x.tolist(),
                "u": cl.u.tolist(),
                "residual": {str(k): cl.residual(k) for k in checkpoints},
                "max_abs_u": float(np.max(np.abs(cl.u))),
                "max_abs_x": float(np.max(cl.between_samples_max_abs())),
                "max_violation": cl.max_violation(),
                "solve_ms": solve_ms,
                "cost": [c if np.isfinite(c) else None for c in cl.costs()],  # None: a steering (terminal mode) step
                "first_search": None
                if fs is None
                else {
                    "starts": fs.starts,
                    "distinct_minima": fs.distinct_minima,
                    "best_cost": fs.best_cost,
                    "seconds": fs.seconds,
                },
                "failures": failures,
            },
        )
    if args.plot:
        from .plots import plot_closed_loop

        write_plot(
            lambda: plot_closed_loop(
                cl, args.plot, title=f"Simulation {args.sim} (Nc = {s.Nc})", sim=args.sim if s.n == 5 else None
            ),
            args.plot,
            out,
        )
    return 0


def write_plot(draw, path: str, out) -> None:
    """Run ``draw()`` (which writes ``path``), turning a missing matplotlib or an unwritable file into one line."""
    try:
        draw()
    except ImportError as exc:
        raise UsageError(f"--plot needs matplotlib (pip install chained-nmpc[plot]): {exc}") from None
    except OSError as exc:
        raise UsageError(f"--plot: cannot write {path!r}: {exc.strerror or type(exc).__name__}") from None
    print(f"figure written to {path}", file=out)
