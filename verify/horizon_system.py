"""``verify horizon --vars ... --field ...``: the horizon profile of the user's own driftless system.

Reads the system as ``growth`` does, the point (``--at``, default the origin; coordinates not
given are 0) and the targets (``--target``, full states), asks :mod:`liealg.profile.horizon` for
the rows and prints them (no mathematics here).

Exit status: 0 when the smallest Nc reaching every target is found with certified witnesses
(exact or validated), 1 otherwise (some target stays undecided or only numerical), 2 on bad input.
"""

from __future__ import annotations

import sys
import time

import sympy as sp

from .errors import UsageError
from .messages import one_input_warning, plain
from .parsing import parse_expression, parse_field, parse_vars, point_text, resolve_point, split_top_level
from .report import table, write_json


def _number(expr: sp.Expr, what: str) -> sp.Expr:
    expr = sp.nsimplify(expr) if expr.is_Float else expr
    if expr.free_symbols or expr.has(sp.zoo, sp.oo, -sp.oo, sp.nan) or not expr.is_finite:
        raise UsageError(f"{what}: {expr} is not a finite number")
    if sp.im(sp.N(expr)) != 0:
        raise UsageError(f"{what}: {expr} is not real")
    return expr


def parse_target(text: str, n: int, index: int) -> list:
    """``"0,0.5,0,0"`` -> exact numbers (decimals read as rationals); length must be ``n``."""
    parts = split_top_level(text)
    if len(parts) != n:
        raise UsageError(f"--target {index}: {len(parts)} component(s) but --vars names {n} variable(s)")
    return [
        _number(parse_expression(p, (), f"--target {index}, component {k}"), f"--target {index}, component {k}")
        for k, p in enumerate(parts, 1)
    ]


def _cell(result) -> str:
    if result.reached is None:
        return "? (searched)"
    strength = result.strength or "-"
    return f"{'yes' if result.reached else 'no'} ({strength})"


def _evidence(result) -> str:
    if result.reached and result.witness is not None:
        u = "; ".join("(" + ", ".join(m) + ")" for m in result.witness["u"])
        cert = result.certificate or {}
        if cert.get("kind") == "krawczyk":
            how = f"Krawczyk: one exact solution within {cert['radius']:g} of these moves"
        elif result.witness.get("strength") == "exact":
            how = "exact rational moves, replayed exactly"
        elif result.witness.get("replayed"):
            how = (
                f"residual {result.witness.get('residual')} in the replay by {result.witness['replayed']}, no "
                "existence proof"
            )
        else:
            how = f"residual {result.witness.get('residual')}, no existence proof"
        return f"u = {u}  [{how}]"
    if result.reached is False:
        cert = result.certificate or {}
        if "groebner_basis" in cert:
            extra = ""
            ns = cert.get("nullstellensatz")
            if isinstance(ns, dict) and ns.get("expanded_to_zero"):
                extra = " + Nullstellensatz identity expanded to 0"
            return f"{cert.get('kind')}: Groebner basis {{{', '.join(map(str, cert['groebner_basis']))}}}{extra}"
        return str(cert.get("kind"))
    if result.search is not None:
        return _search_text(result.search)
    return result.coverage or "-"


def _search_text(search: dict) -> str:
    """What a witness search covered, from its record (caps, boxes, starts, homotopies, time, why it stopped)."""
    by_box = (
        ", ".join(
            f"{n} from [-{k}, {k}]^(m Nc)" if k != "given" else f"{n} from given starts"
            for k, n in search.get("runs_by_box", {}).items()
        )
        or "no run"
    )
    parts = [
        f"searched: {search.get('runs', 0)} of {search.get('runs_planned')} Levenberg-Marquardt runs "
        f"({search.get('passes')}; {by_box}; <= {search.get('max_iterations')} iterations, "
        f"|u| <= {search.get('move_limit', 0):g})"
    ]
    if search.get("dilations"):
        parts.append(
            f"{search.get('dilation_runs', 0)} runs on dilated targets z0 + k (target - z0), k = "
            f"{', '.join(search['dilations'])} ({search.get('dilations_solved', 0)} solved, "
            f"{search.get('dilations_followed', 0)} followed back to the target)"
        )
    if search.get("homotopies_planned"):
        parts.append(f"{search.get('homotopies', 0)} of {search['homotopies_planned']} target homotopies")
    elif search.get("deficient_rank"):
        parts.append("no homotopy (rank < n)")
    parts.append(
        f"{search.get('evaluations', 0)} flow evaluations in {search.get('seconds', 0):g} s "
        f"(cap {search.get('cap_seconds', 0):g} s), ended: {search.get('stopped')}"
    )
    best = search.get("best_residual")
    parts.append(f"best residual {best:.3g}" if best is not None else "no start in the domain of the fields")
    if search.get("continued_from_targets"):
        parts.append(
            "continuation in the target from the witness(es) of target(s) "
            + ", ".join(map(str, search["continued_from_targets"]))
            + " of the row"
        )
    if search.get("replay_residual") is not None:
        parts.append(f"its solve_ivp replay {search['replay_residual']:.3g}")
    if search.get("groebner"):
        parts.append(search["groebner"])
    return "; ".join(parts)


def _source_text(source: dict) -> str:
    if source.get("kind") != "top-layer bracket flow":
        return "given (--target)"
    text = f"exp({source['s']} Y)(z0), Y = {source['bracket']} (level {source['level']})"
    if source.get("flow") == "exact":
        return text + f", exact ({source.get('method')})"
    est = source.get("error_estimate")
    return text + f", {source.get('method')}" + (f", error estimate {est:.1g}" if est is not None else "")


def run_system(args) -> int:
    from liealg.flows import held_flow
    from liealg.lie.fields import DriftlessSystem
    from liealg.profile.horizon import ProfileSettings, as_chained, estimate_seconds, horizon_profile
    from paper_checks.horizon_prose import profile_row_json

    if not args.field:
        raise UsageError("--vars needs at least one --field")
    if args.vars is None:
        raise UsageError("--field needs --vars")
    coords = parse_vars(args.vars)
    fields = [parse_field(text, coords, k) for k, text in enumerate(args.field, 1)]
    point = {c: _number(v, f"--at {c}") for c, v in resolve_point(args.at, coords).items()}
    targets = [parse_target(t, len(coords), k) for k, t in enumerate(args.target or [], 1)]
    if not (args.budget > 0) or args.budget == float("inf"):
        raise UsageError(f"--budget must be a finite positive number of seconds, got {args.budget}")
    try:
        system = DriftlessSystem(coords, tuple(fields), name="user system")
    except ValueError as exc:
        raise UsageError(plain(exc)) from None
    from liealg.lie.filtration import check_defined

    try:  # a point off the fields' domain is refused, as growth refuses it
        check_defined(system, point)
    except ValueError as exc:
        raise UsageError(f"cannot compute the profile: {plain(exc)}") from None
    warning = one_input_warning(system.inputs, system.dimension)  # said once the profile is under way

    flow, _ = held_flow(system, [point[c] for c in coords])
    chained_n = as_chained(system) if all(v == 0 for v in point.values()) else None
    n, m = system.dimension, system.inputs
    planned = args.nc_max if args.nc_max is not None else n + 1
    estimate = estimate_seconds(flow.kind, n, m, planned, chained_n)
    if estimate > args.budget:
        raise UsageError(
            f"the profile to Nc = {planned} ({flow.kind} flows) is estimated at {estimate:.0f} s, over the "
            f"budget of {args.budget:.0f} s: raise --budget or lower --nc-max"
        )

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"  … {message}", file=sys.stderr, flush=True)

    if warning:
        print(warning, file=sys.stderr)
    start = time.perf_counter()
    settings = ProfileSettings(seed=args.seed)
    prof = horizon_profile(
        system, point, targets, nc_max=args.nc_max, settings=settings, progress=progress, deadline=start + args.budget
    )
    total = time.perf_counter() - start

    names = ", ".join(map(str, coords))
    where = point_text(point)
    print(f"system: {m} field(s) on ({names}), held moves of Te = 1 from ({where})")
    print(f"flows: {prof.flow_kind} ({prof.flow_reason})")
    sources = prof.target_sources or [{}] * len(prof.targets)
    for k, (t, source) in enumerate(zip(prof.targets, sources), 1):
        print(f"  target {k}: ({', '.join(t)})  [{_source_text(source)}]")
    headers = (
        ["Nc", f"rank of ds/du (<= m Nc; n = {n})"]
        + [f"target {k}" for k in range(1, len(prof.targets) + 1)]
        + (["onto"] if any(r.onto is not None for r in prof.rows) else [])
        + ["time"]
    )
    show_onto = any(r.onto is not None for r in prof.rows)
    lines = []
    for r in prof.rows:
        rank = f"{r.jacobian_rank} {r.rank_kind}"
        if r.rank_kind == "numerical" and r.rank.get("singular_values"):
            sv, margin = r.rank["singular_values"], r.rank.get("margin")
            if r.jacobian_rank:
                rank += f", s_r/s_1 = {sv[r.jacobian_rank - 1] / sv[0]:.2g}"
            if margin is not None:
                rank += f", s_r/s_(r+1) = {margin:.3g}"
        elif not r.rank.get("certified"):
            rank += " (lower bound)"
        onto = [{True: "yes", False: "no", None: "?"}[r.onto]] if show_onto else []
        lines.append([r.nc, rank] + [_cell(t) for t in r.targets] + onto + [f"{r.seconds:.2f}s"])
    print(table(headers, lines, max_width=[4, 44] + [18] * len(prof.targets) + [4] * show_onto + [9]))
    print("\nevidence:")
    for r in prof.rows:
        for k, t in enumerate(r.targets, 1):
            print(f"  Nc = {r.nc}, target {k}: {_evidence(t)}")
    mn = prof.minimal_nc
    growth = "(" + ", ".join(map(str, prof.growth)) + ")" if prof.growth else "?"
    full = (
        mn["full_rank"]
        if mn["full_rank"] is not None
        else "?" + (f" (numerically: {mn['full_rank_numerical']})" if mn["full_rank_numerical"] else "")
    )
    print(
        f"\nsmallest Nc of full rank n = {n}: {full}; "
        f"smallest Nc reaching every target (certified): {mn['all_targets'] if mn['all_targets'] is not None else '?'}"
        + (
            f" (numerically: {mn['all_targets_numerical']})"
            if mn["all_targets"] is None and mn["all_targets_numerical"]
            else ""
        )
        + f"; growth vector {growth}, degree of nonholonomy {prof.degree if prof.degree is not None else '?'}; "
        f"{len(prof.rows)} rows in {total:.1f} s"
    )
    if prof.chained_n is not None:
        print(
            f"(the (2,{prof.chained_n}) chained system: ranks, reached and onto as in verify horizon --n "
            f"{prof.chained_n})"
        )
    for note in prof.notes:
        print(f"note: {plain(note)}")
    if args.json:
        write_json(
            args.json,
            {
                "vars": [str(c) for c in coords],
                "point": [str(point[c]) for c in coords],
                "flows": {"kind": prof.flow_kind, "reason": prof.flow_reason},
                "targets": prof.targets,
                "target_sources": prof.target_sources,
                "rows": [profile_row_json(r) for r in prof.rows],
                "minimal_nc": mn,
                "growth": list(prof.growth) if prof.growth else None,
                "degree": prof.degree,
                "chained_n": prof.chained_n,
                "seed": args.seed,
                "notes": [plain(note) for note in prof.notes],
                "seconds": round(total, 3),
            },
        )
    return 0 if mn["all_targets"] is not None else 1
