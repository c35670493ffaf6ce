r"""Whether a 2-input driftless system is feedback-equivalent to the (2,n) chained form (6), generically and at a point.

Test (Murray 1994; Goursat normal form): the derived flag and the Lie flag of span{g1, g2} both have
growth (2, 3, ..., n). Reports each condition, the singular set, and a change of coordinates and inputs
to chained form: the one given with --transform/--inputs, verified exactly (as claim E1 does for (8)),
or one constructed by Murray and Sastry's method, verified the same way.

Example (the car (7) with the paper's (8)):
  python -m verify chained --vars xc,yc,theta,phi \
    --field "cos(theta),sin(theta),tan(phi),0" --field "0,0,0,1" \
    --transform "x=xc,tan(phi)/cos(theta)**3,tan(theta),yc" \
    --inputs "v=u1*cos(theta),w=u2/(cos(theta)**3*cos(phi)**2)+3*tan(phi)**2*sin(theta)*u1/cos(theta)**4"

Exit status: 0 when the verdict is decided (convertible or not), 1 when it is undecided, 2 on bad usage.
"""

from __future__ import annotations

import sys
import time

from .errors import UsageError
from .messages import not_rational, plain
from .parsing import parse_field, parse_transform, parse_vars, resolve_point
from .report import table, write_json


def add_arguments(parser) -> None:
    import argparse

    parser.formatter_class = argparse.RawDescriptionHelpFormatter  # keep the example's lines
    parser.add_argument("--vars", required=True, help="comma-separated coordinate names z, e.g. xc,yc,theta,phi")
    parser.add_argument(
        "--field",
        action="append",
        required=True,
        help="a vector field as comma-separated components; give exactly two (g1, then g2; their inputs are u1, u2)",
    )
    parser.add_argument(
        "--at", default=None, help='a point, e.g. "theta=0,phi=1/2"; coordinates left out are 0 (default: generic only)'
    )
    parser.add_argument(
        "--transform",
        default=None,
        metavar="X",
        help="new coordinates x1..xn as n comma-separated expressions in the variables, optionally "
        'prefixed "x=", e.g. "x=xc,tan(phi)/cos(theta)**3,tan(theta),yc"; needs --inputs. '
        "The target is the chained form x1' = v, x2' = w, xk' = x(k-1) v",
    )
    parser.add_argument(
        "--inputs",
        default=None,
        metavar="VW",
        help="the new inputs v, w in the variables and the original inputs u1, u2, e.g. "
        '"v=u1*cos(theta),w=..." (the names "v=", "w=" are optional)',
    )
    parser.add_argument(
        "--no-construct", action="store_true", help="do not search for a transformation when none is given"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the exact random points (default 0)")
    from .numbers import real

    parser.add_argument(
        "--budget",
        type=real("--budget"),
        default=120.0,
        help="seconds the command may take (wall clock, from its start): stopped with a one-line "
        "error beyond (default 120)",
    )
    parser.add_argument("--json", metavar="FILE", default=None, help="write the result as JSON (- for stdout)")


def _parse_transform(args, coords):
    return parse_transform(args.transform, args.inputs, coords)


#: Longest expression printed whole; longer ones are abbreviated (the JSON has them whole).
SHOWN = 240


def _shown(e, k: int | None = None, n: int | None = None) -> str:
    if e is None:
        rule = f"L_f1 x{k + 1}" if k is not None and 2 <= k < (n or 0) else "exact"
        return f"{rule} (too large to expand readably: exact in the JSON's chart_forms)"
    text = str(e)
    if len(text) <= SHOWN:
        return text
    rule = f"L_f1 x{k + 1}, i.e. " if k is not None and 2 <= k < n else ""
    return f"{rule}{text[:120]}... ({len(text)} characters; whole in --json)"


def _yes(value) -> str:
    return {True: "yes", False: "no", None: "undecided"}[value]


def run(args) -> int:
    from liealg.chained_form import chained_form
    from liealg.lie.charts import NotRational
    from liealg.lie.fields import DriftlessSystem

    coords = parse_vars(args.vars)
    if len(args.field) != 2:
        raise UsageError(f"chained form needs exactly 2 fields, got {len(args.field)}")
    fields = [parse_field(text, coords, k) for k, text in enumerate(args.field, 1)]
    point = resolve_point(args.at, coords) if args.at is not None else None
    transform = _parse_transform(args, coords)
    system = DriftlessSystem(coords, tuple(fields))
    start = time.perf_counter()
    from .budget import clock_start

    # the construction stops trying candidates before the budget ends, so that the verdict is still reported
    deadline = time.perf_counter() + (clock_start() + 0.8 * args.budget - time.monotonic())
    try:
        report = chained_form(
            system, point=point, transform=transform, seed=args.seed, construct=not args.no_construct, deadline=deadline
        )
    except NotRational as exc:
        raise UsageError(not_rational(exc, "chained")) from None
    except ValueError as exc:
        raise UsageError(plain(exc)) from None
    seconds = time.perf_counter() - start
    n = report.n
    stream = sys.stderr if args.json == "-" else sys.stdout  # --json -: stdout is pure JSON

    def say(text=""):
        print(text, file=stream)

    say(f"system: 2 fields on ({', '.join(map(str, coords))}), n = {n}")
    say(
        f"feedback-equivalent to the (2,{n}) chained form (generic): {_yes(report.convertible)} — "
        f"{plain(report.reason)}"
    )
    rows = [
        ("holds" if c.holds else ("fails" if c.holds is False else "-"), c.where, c.name, c.detail)
        for c in report.conditions
    ]
    say(table(("", "where", "condition", "detail"), rows, max_width=(5, 40, 100, 60)))
    if report.singular:
        say("singular set:")
        for s in report.singular:
            say(f"  {s}")
    elif report.convertible:
        say("singular set: none found (the flags are regular wherever the fields are defined)")
    if point is not None:
        where = ", ".join(f"{k}={v}" for k, v in report.point.items())
        say(
            f"at the point {where}: chained form near the point: {_yes(report.convertible_at_point)}; "
            f"singular point: {_yes(report.point_singular)}"
            + (f" (derived flag {report.derived_at.dims}, Lie flag {report.lie_at.dims})" if report.lie_at else "")
        )
    S = report.singular_set
    if S is not None:
        for c in S.components:
            say(f"  checked: {c.zero_set}: E_{c.level} drops there ({c.strength}; {c.how})")
        for c in S.regular:
            say(f"  checked, not singular: {c.zero_set}: E_{c.level} keeps its dimension ({c.how})")
        for r in S.residual:
            if r.polynomials and not r.empty:
                say(
                    f"  E_{r.level} may also drop where {len(r.polynomials)} polynomial(s) vanish together "
                    f"({'exactly that set' if r.exact else 'a set containing it'}; {r.minors} minors; full list in "
                    "--json)"
                )
    t = report.transform
    if t is not None:
        say(f"transformation ({report.construction}):")
        for k, e in enumerate(t.coordinates, 1):
            say(f"  x{k} = {_shown(e, k, len(t.coordinates))}")
        say(f"  v = {_shown(t.feedback[0])}")
        say(f"  w = {_shown(t.feedback[1])}")
        if t.exact:
            say(
                f"  exact: dx/dt = X1(x) v + X2(x) w identically; det dx/dz = {_shown(t.det_jacobian)}; "
                f"det d(v,w)/du = {_shown(t.det_feedback)}"
            )
        else:
            reasons = []
            if any(r != 0 for r in t.residual):
                reasons.append(
                    "residual dx/dt - X1(x) v - X2(x) w = (" + ", ".join(_shown(r) for r in t.residual) + ")"
                )
            if not t.linear_in_inputs:
                reasons.append("(v, w) is not linear in (u1, u2)")
            if t.det_jacobian == 0:
                reasons.append("det dx/dz = 0")
            if t.det_feedback == 0:
                reasons.append("det d(v,w)/du = 0")
            say("  NOT a transformation to chained form: " + "; ".join(reasons))
        if t.singular:
            say("  singular where " + "; ".join(t.singular))
        if report.transform_singular_at_point is not None:
            say(
                f"  at the point: {'singular (not valid near it)' if report.transform_singular_at_point else 'regular'}"
            )
    elif report.construction:
        say(report.construction)
    if report.tried and (t is None or len(report.tried) > 1):
        say(
            f"candidates tried ({len(report.tried)}): "
            + "; ".join(
                f"h1 = {c.h1}" + (f", h2 = {c.h2}" if c.h2 else "") + f": {c.outcome}" for c in report.tried[:6]
            )
            + ("; ..." if len(report.tried) > 6 else "")
        )
    say(
        f"method: exact ranks and zero tests in QQ(z, t) (half-angle tangents t for angles; python-flint); "
        f"{seconds:.2f} s"
    )
    for note in report.notes:
        say(f"  {note}")
    if args.json:
        write_json(args.json, _payload(report, coords, seconds))
    return 0 if report.convertible is not None else 1


def _payload(report, coords, seconds) -> dict:
    t = report.transform
    return {
        "vars": [str(c) for c in coords],
        "n": report.n,
        "point": {str(k): str(v) for k, v in report.point.items()} if report.point is not None else "generic",
        "convertible": report.convertible,
        "reason": plain(report.reason),
        "conditions": [
            {"name": c.name, "holds": c.holds, "where": c.where, "fails_on": list(c.fails_on), "detail": c.detail}
            for c in report.conditions
        ],
        "singular": list(report.singular),
        "transform": None
        if t is None
        else {
            "source": t.source,
            "coordinates": [None if e is None else str(e) for e in t.coordinates],
            "inputs": {
                "v": None if t.feedback[0] is None else str(t.feedback[0]),
                "w": None if t.feedback[1] is None else str(t.feedback[1]),
            },
            "input_symbols": [str(u) for u in t.inputs],
            "chart_forms": t.chart_forms() if any(e is None for e in (*t.coordinates, *t.feedback)) else None,
            "exact": t.exact,
            "residual": [str(r) for r in t.residual],
            "linear_in_inputs": t.linear_in_inputs,
            "det_jacobian": str(t.det_jacobian),
            "det_feedback": str(t.det_feedback),
            "singular": list(t.singular),
            "h1": None if t.h1 is None else str(t.h1),
            "h2": None if t.h2 is None else str(t.h2),
            "singular_at_point": report.transform_singular_at_point,
        },
        "construction": report.construction,
        "at_point": None
        if report.point is None
        else {
            "convertible": report.convertible_at_point,
            "singular": report.point_singular,
            "derived_flag": list(report.derived_at.dims) if report.derived_at else None,
            "lie_flag": list(report.lie_at.dims) if report.lie_at else None,
        },
        "singular_set": None if report.singular_set is None else _singular_json(report.singular_set),
        "tried": [{"h1": c.h1, "h2": c.h2, "outcome": c.outcome} for c in report.tried],
        "derived_flag": list(report.derived.dims) if report.derived else None,
        "lie_flag": list(report.lie.dims) if report.lie else None,
        "notes": list(report.notes),
        "seconds": round(seconds, 4),
    }


def _singular_json(S) -> dict:
    def comp(c):
        return {
            "factor": str(c.factor),
            "zero_set": c.zero_set,
            "level": c.level,
            "drops": c.drops,
            "strength": c.strength,
            "how": c.how,
            "bound": c.bound,
            "point": None if c.point is None else {str(k): str(v) for k, v in c.point.items()},
            "lie_flag_at_point": None if c.lie_dims is None else list(c.lie_dims),
            "derived_flag_at_point": None if c.derived_dims is None else list(c.derived_dims),
        }

    return {
        "components": [comp(c) for c in S.components],
        "not_singular": [comp(c) for c in S.regular],
        "rest": [
            {
                "level": r.level,
                "polynomials": [str(p) for p in r.polynomials],
                "exact": r.exact,
                "minors": r.minors,
                "empty": r.empty,
            }
            for r in S.residual
        ],
        "fields_undefined": list(S.poles),
    }
