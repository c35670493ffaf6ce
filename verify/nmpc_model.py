"""``verify nmpc --vars ... --field ... --x0 X0``: the paper's NMPC on the user's own driftless model.

Reads the model as ``growth`` and ``horizon`` do (:mod:`verify.parsing`: no text is evaluated),
builds its prediction model (:class:`liealg.flows.field_model.FieldModel`: exact flows where the fields
are polynomial and triangular, else a fixed-step Runge-Kutta scheme of order 8 with its Jacobian),
runs :func:`liealg.nmpc.simulate` with it and prints the run; ``--json`` writes the keys of the
simulations (``x``, ``u``, ``residual``, ``cost``, ``max_abs_u``, ``max_abs_x``, ``max_violation``,
``solve_ms``, ``failures``) and ``replay``: the reported states against ``solve_ivp`` (DOP853,
``rtol = atol = 1e-13``) along the reported moves, an integrator independent of the model's.

``--finish R`` (2 fields): the model's transformation to the (2,n) chained form (constructed by
:func:`liealg.chained_form.equivalence.chained_form`, regular at the target if one is, or given with
``--transform/--inputs`` and checked exactly) is found first; after the first step where
``||x - target|| < R`` the closed loop hands over to exact steering through it
(:func:`liealg.nmpc.model_steering.steer_model`: ``n`` held ``(v, w)`` moves, applied as the state
feedback ``u = G(z)^-1 (v, w)``); ``x``, ``u`` and the other keys are the NMPC's steps up to the
hand-over, ``finish`` the steering (its states, moves, final error and replay).
"""

from __future__ import annotations

import math
import sys

from .errors import UsageError
from .messages import one_input_warning, plain

__all__ = ["run_model"]

#: Checkpoints of the residual ``||x(k) - target||`` (as for the simulations).
CHECKPOINTS = (10, 20, 40)


def _model(args):
    from liealg.flows.field_model import FieldModel
    from liealg.lie.fields import DriftlessSystem

    from .parsing import parse_field, parse_vars

    if not args.field:
        raise UsageError("--vars needs at least one --field (one per input of your model)")
    coords = parse_vars(args.vars)
    fields = tuple(parse_field(text, coords, k) for k, text in enumerate(args.field, 1))
    try:
        system = DriftlessSystem(coords, fields, name="user model")
        return system, FieldModel(system)
    except (ValueError, ImportError) as exc:
        raise UsageError(plain(exc)) from None


def _vector(values: tuple, n: int, what: str) -> tuple:
    """A parsed ``--x0`` / ``--target`` (finite numbers, :func:`verify.numbers.vector`) of length ``n``."""
    if len(values) != n:
        raise UsageError(f"{what} has {len(values)} number(s) but --vars names {n} state(s)")
    return values


def _settings(args, model):
    from liealg.nmpc import model_settings

    names = model.names
    changes = {"seed": args.seed}
    for key, value in (("Nc", args.nc), ("Np", args.np_), ("alpha", args.alpha), ("multistart", args.multistart)):
        if value is not None:
            changes[key] = value
    if args.umax is not None:
        if len(args.umax) not in (1, model.m):
            raise UsageError(f"--umax: give one number or {model.m} (one per input), got {len(args.umax)}")
        changes["u_max"] = args.umax * model.m if len(args.umax) == 1 else args.umax
    if isinstance(args.xmax, dict):
        unknown = [k for k in args.xmax if k not in names]
        if unknown:
            raise UsageError(f"--xmax: {unknown[0]!r} is not one of the states ({', '.join(names)})")
        changes["x_max"] = tuple(args.xmax.get(k, math.inf) for k in names)
    elif args.xmax is not None:
        if len(args.xmax) not in (1, model.n):
            raise UsageError(f"--xmax: give one number, {model.n} (one per state) or NAME=VALUE pairs")
        changes["x_max"] = args.xmax[0] if len(args.xmax) == 1 else args.xmax
    if args.n is not None:
        raise UsageError("--n is the chained system's dimension; your model's is the number of --vars")
    try:
        s = model_settings(model, **changes)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    from .nmpc import WEIGHT_LIMIT

    if (s.Np - 1) * math.log10(s.alpha) > math.log10(WEIGHT_LIMIT):
        raise UsageError(
            f"--alpha {s.alpha:g} with --np {s.Np}: the weight alpha^(Np-1) of eq. (14) exceeds "
            f"{WEIGHT_LIMIT:.0e} (the cost would overflow); choose a smaller --np or --alpha"
        )
    return s


def _finish_transform(args, system, target):
    """The exact transformation to chained form ``--finish`` steers through, and how it was obtained.

    Given (``--transform/--inputs``, checked exactly) or constructed (at the target); refused in one
    line when there is none, or when it is singular at the target.
    """
    import sympy as sp

    from liealg.chained_form import chained_form
    from liealg.chained_form.transform import verify_transform
    from liealg.nmpc.model_steering import ChainedChart

    from .parsing import parse_transform

    if system.inputs != 2:
        raise UsageError(
            f"--finish steers through the (2,n) chained form: it needs 2 fields, your model has {system.inputs}"
        )
    given = parse_transform(args.transform, args.inputs, system.coords)
    try:
        if given is not None:
            phi, feedback, inputs = given
            t = verify_transform(system, phi, feedback, inputs, "given")
            if not t.exact:
                raise UsageError(
                    "--transform/--inputs: not a transformation to the chained form (the exact check "
                    "fails; see python -m verify chained with the same options)"
                )
            how = "given (--transform/--inputs), verified exactly"
        else:
            point = {c: sp.Rational(repr(float(v))) for c, v in zip(system.coords, target)}
            report = chained_form(system, point=point, construct=True)
            t = report.transform
            if report.convertible is False:
                raise UsageError(
                    f"--finish: no transformation to chained form for your model: it is not "
                    f"feedback-equivalent to the (2,{system.dimension}) chained form ({plain(report.reason)})"
                )
            if t is None or not t.exact:
                why = plain(report.construction or report.reason) or "none found"
                raise UsageError(
                    f"--finish: no transformation to chained form for your model ({why}); give one "
                    f"with --transform/--inputs"
                )
            how = plain(report.construction)
        chart = ChainedChart(system, t)
    except ValueError as exc:
        raise UsageError(f"--finish: {plain(exc)}") from None
    if not chart.regular(target):
        raise UsageError(
            f"--finish: the transformation to chained form is singular at the target "
            f"({_numbers(target)}): give a regular one with --transform/--inputs"
        )
    return t, chart, how


def run_model(args) -> int:
    """The ``nmpc`` command on the user's model (``args`` from :func:`verify.nmpc.add_arguments`)."""
    import dataclasses

    import numpy as np

    from liealg.flows.field_model import ModelDomainError
    from liealg.flows.independent_replay import replay
    from liealg.nmpc import simulate
    from liealg.nmpc.model_steering import SingularPath, first_within, steer_model

    from .budget import BudgetExceeded, Deadline, check_budget, model_nmpc_estimate, refuse_over
    from .report import table, write_json

    budget = check_budget(args.budget)
    if args.finish is None and (args.transform is not None or args.inputs is not None):
        raise UsageError("--transform/--inputs are the chained form --finish steers through: give --finish too")
    system, model = _model(args)
    if args.x0 is None:
        raise UsageError("your model needs --x0 (the initial state, one number per --vars name)")
    x0 = np.array(_vector(args.x0, model.n, "--x0"), dtype=float)
    target = np.array(_vector(args.target, model.n, "--target") if args.target is not None else (0.0,) * model.n)
    s = _settings(args, model)
    if s.x_max is not None and np.any(np.abs(x0) > s.x_max_vector()):
        raise UsageError(f"infeasible: x0 = {tuple(x0)} is outside the state bounds {s.x_max}")
    try:
        model.predict(x0, np.zeros((1, model.m)))
    except ModelDomainError as exc:
        raise UsageError(f"--x0 is outside the domain of the fields: {plain(exc)}") from None
    starts = s.multistart if s.multistart is not None else None
    estimate = model_nmpc_estimate(args.steps, model.kind, s.n, s.m, s.Np, s.Nc, starts)
    refuse_over(
        estimate,
        budget,
        f"nmpc on your model, --steps {args.steps} (Np = {s.Np}, Nc = {s.Nc}, {model.kind} flows)",
        "fewer --steps, a smaller --np/--nc or fewer --multistart"
        + (
            ", or install CasADi, pip install 'chained-nmpc[model]': its flows are about 60 times faster"
            if model.kind == "scipy-dop853"
            else ""
        ),
    )
    warning = one_input_warning(model.m, model.n)  # said once every refusal is past
    if warning:
        print(warning, file=sys.stderr)
    deadline = Deadline(budget, f"nmpc on your model, --steps {args.steps}")
    steering = handover = None
    try:
        with deadline, np.errstate(all="ignore"):
            if args.finish is not None:  # the chained form first: a refusal comes before the closed loop
                transform, chart, how = _finish_transform(args, system, target)
            cl = simulate(s, x0, args.steps, y_ref=target, model=model)
            if args.finish is not None:
                # the first step after the first move within the radius hands over to exact steering
                k = first_within(cl.x[1:], target, args.finish)
                if k is not None:
                    handover = k + 1
                    cl = dataclasses.replace(
                        cl,
                        x=cl.x[: handover + 1],
                        y=cl.y[: handover + 1],
                        u=cl.u[:handover],
                        reports=cl.reports[:handover],
                    )
                    steering = steer_model(system, transform, cl.x[-1], target, s.Te, chart=chart)
            check = replay(system, x0, cl.u, s.Te)
    except BudgetExceeded:
        raise UsageError(deadline.message()) from None
    except ModelDomainError as exc:
        raise UsageError(
            f"nmpc: the closed loop left the domain of the fields ({plain(exc)}); add state bounds "
            f"(--xmax NAME=VALUE) away from it"
        ) from None
    except SingularPath as exc:
        raise UsageError(
            f"--finish: {plain(exc)}; give another transformation with --transform/--inputs or a smaller --finish"
        ) from None
    if not (np.all(np.isfinite(cl.x)) and np.all(np.isfinite(cl.u))):
        raise UsageError("nmpc: the closed loop left double precision (non-finite states or moves)")

    steps = len(cl.u)
    checkpoints = [k for k in CHECKPOINTS if k <= steps]
    shown = checkpoints + ([steps] if steps not in checkpoints else [])
    failures = cl.failures()
    solve_ms = [round(1e3 * r.seconds, 4) for r in cl.reports]
    max_x = cl.between_samples_max_abs()
    err = float(np.max(np.abs(check["x"] - cl.x)))
    out = sys.stderr if args.json == "-" else sys.stdout
    names = ", ".join(model.names)
    print(
        f"your model: {model.m} input(s) on ({names}), {model.kind} flows; Np = {s.Np}, Nc = {s.Nc}, "
        f"alpha = {s.alpha:g}, u_max = {s.u_max}, x_max = {_bounds_text(s, model)}",
        file=out,
    )
    print(f"from x0 = ({_numbers(x0)}) to ({_numbers(target)})", file=out)
    print(table(("step", "||x - target||"), [(str(k), f"{cl.residual(k):.3e}") for k in shown]), file=out)
    print(
        f"max |u| = {np.max(np.abs(cl.u)):.4g}, max |x_i| (between samples, {cl.CHECK_POINTS} points a period) = "
        f"{', '.join(f'{n}: {v:.4g}' for n, v in zip(model.names, max_x))}; max violation = {cl.max_violation():.2e}",
        file=out,
    )
    later = solve_ms[1:] or solve_ms
    print(
        f"solve time: median {np.median(later):.2f} ms after the first step, first {solve_ms[0]:.0f} ms "
        f"(first-step search); failed solves: {len(failures)}",
        file=out,
    )
    print(f"replay: the states against {check['method']} along the moves: max |difference| = {err:.1e}", file=out)
    if args.finish is not None:
        _print_finish(out, args.finish, handover, steering, how, model.names, target, s, args.steps)
    for f in failures:
        print(
            f"  step {f['step']}: {f['status']} (cost {f['cost']:.4g}, violation {f['violation']:.1e})", file=sys.stderr
        )
    if args.json:
        fs = cl.first_search
        write_json(
            args.json,
            {
                "vars": list(model.names),
                "fields": [[str(c) for c in Z] for Z in system.fields],
                "flows": model.kind,
                "n": s.n,
                "m": s.m,
                "np": s.Np,
                "nc": s.Nc,
                "alpha": s.alpha,
                "u_max": s.u_max,
                "x_max": None if s.x_max is None else [None if not math.isfinite(v) else v for v in s.x_max_vector()],
                "x0": x0.tolist(),
                "target": target.tolist(),
                "x": cl.x.tolist(),
                "u": cl.u.tolist(),
                "residual": {str(k): cl.residual(k) for k in shown},
                "max_abs_u": float(np.max(np.abs(cl.u))),
                "max_abs_x": float(np.max(max_x)),
                "max_abs_x_by_state": dict(zip(model.names, map(float, max_x))),
                "max_violation": cl.max_violation(),
                "solve_ms": solve_ms,
                "cost": [float(c) if math.isfinite(c) else None for c in cl.costs()],  # None: off the domain
                "first_search": None
                if fs is None
                else {
                    "starts": fs.starts,
                    "distinct_minima": fs.distinct_minima,
                    "best_cost": fs.best_cost,
                    "seconds": fs.seconds,
                },
                "failures": failures,
                "replay": {"method": check["method"], "max_abs_difference": err},
                **(
                    {}
                    if args.finish is None
                    else {"finish": _finish_json(args.finish, handover, steering, how, transform, model.names, s)}
                ),
            },
        )
    if args.plot:
        from .nmpc import write_plot
        from .plots import plot_model_loop

        write_plot(
            lambda: plot_model_loop(cl, args.plot, names=model.names, title=f"Your model (Nc = {s.Nc})"), args.plot, out
        )
    return 0


def _violation(max_abs_x, s) -> float:
    """Largest excess of ``max |x_i|`` along the steering over the state bounds (0 without bounds)."""
    if s.x_max is None:
        return 0.0
    import numpy as np

    return float(max(0.0, np.max(np.asarray(max_abs_x) - s.x_max_vector())))


def _print_finish(out, radius, handover, steering, how, names, target, s, steps) -> None:
    if steering is None:
        print(f"finish: ||x - target|| stayed >= {radius:g} for {steps} steps: no exact steering", file=out)
        return
    n = len(steering.moves)
    print(
        f"finish: from step {handover} (||x - target|| < {radius:g}), exact steering through the chained form "
        f"({how}): {n} held (v, w) moves, applied as u = G(z)^-1 (v, w)",
        file=out,
    )
    print(
        f"  final state (step {handover + n}): ({_numbers(steering.x[-1])}); ||x - target|| = "
        f"{steering.final_error:.1e}",
        file=out,
    )
    print(
        f"  max |u| = {steering.max_abs_u:.4g}, max |x_i| along it = "
        f"{', '.join(f'{k}: {v:.4g}' for k, v in zip(names, steering.max_abs_x))}; max violation = "
        f"{_violation(steering.max_abs_x, s):.2e}",
        file=out,
    )
    print(
        f"  replay: chained coordinates of the states ({steering.method}) against the exact chained flow of the "
        f"moves: max |difference| = {steering.replay_error:.1e}",
        file=out,
    )


def _finish_json(radius, handover, steering, how, transform, names, s) -> dict:
    out = {
        "radius": radius,
        "from_step": handover,
        "transform": {
            "source": transform.source,
            "how": how,
            "coordinates": [str(e) for e in transform.coordinates],
            "inputs": {"v": str(transform.feedback[0]), "w": str(transform.feedback[1])},
        },
    }
    if steering is None:
        return out
    out.update(
        {
            "moves": steering.moves.tolist(),
            "x": steering.x.tolist(),
            "chained": steering.chained.tolist(),
            "u_first": steering.u_first.tolist(),
            "final": steering.x[-1].tolist(),
            "final_error": steering.final_error,
            "max_abs_u": steering.max_abs_u,
            "max_abs_x_by_state": dict(zip(names, map(float, steering.max_abs_x))),
            "max_violation": _violation(steering.max_abs_x, s),
            "replay": {
                "method": steering.method + ", chained coordinates against the exact chained flow",
                "max_abs_difference": steering.replay_error,
            },
        }
    )
    return out


def _numbers(values) -> str:
    return ", ".join(f"{float(v):g}" for v in values)


def _bounds_text(s, model) -> str:
    if s.x_max is None:
        return "None"
    pairs = [f"{n}: {v:g}" for n, v in zip(model.names, s.x_max_vector()) if math.isfinite(v)]
    return "{" + ", ".join(pairs) + "}"
