"""Growth vector, degree of nonholonomy and rank condition of a driftless system given on the command line.

Example: ``python -m verify growth --vars x,y,theta --field "cos(theta),sin(theta),0" --field "0,0,1" --at "theta=0"``
"""
from __future__ import annotations

import time

from .errors import UsageError
from .parsing import parse_field, parse_point, parse_vars
from .report import write_json


def add_arguments(parser) -> None:
    parser.add_argument("--vars", required=True, help="comma-separated coordinate names, e.g. x,y,theta")
    parser.add_argument("--field", action="append", required=True,
                        help="a vector field as comma-separated components (repeat for each field)")
    parser.add_argument("--at", default=None, help='a point, e.g. "theta=pi/2,x=0" (default: generic)')
    parser.add_argument("--max-length", type=int, default=None, help="longest bracket to try at a point (default 3n)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the exact random points (default 0)")
    parser.add_argument("--json", metavar="FILE", default=None, help="write the result as JSON (- for stdout)")


def run(args) -> int:
    from liealg.fields import DriftlessSystem
    from liealg.filtration import filtration_at, generic_filtration
    from liealg.rational_chart import NotRational

    coords = parse_vars(args.vars)
    fields = [parse_field(text, coords, k) for k, text in enumerate(args.field, 1)]
    point = parse_point(args.at, coords) if args.at else None
    if args.max_length is not None and args.max_length < 1:
        raise UsageError(f"--max-length must be >= 1, got {args.max_length}")
    system = DriftlessSystem(coords, tuple(fields))
    start = time.perf_counter()
    try:
        generic = generic_filtration(system, seed=args.seed)
        result = generic if point is None else filtration_at(system, point, max_length=args.max_length, seed=args.seed)
    except NotRational as exc:
        raise UsageError(f"unsupported fields: {exc}") from None
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    seconds = time.perf_counter() - start

    shown = None if point is None else {str(k): str(v) for k, v in result.point.items()}
    where = "generic point" if point is None else "point " + ", ".join(f"{k}={v}" for k, v in shown.items())
    print(f"system: {len(fields)} field(s) on ({', '.join(map(str, coords))}), at a {where}")
    for k, d in enumerate(result.dims, 1):
        print(f"  dim g_{k} = {d}")
    print(f"growth vector: ({', '.join(map(str, result.growth))})")
    print(f"degree of nonholonomy p: {result.degree if result.degree is not None else 'none (rank condition fails)'}")
    print(f"Lie algebra rank condition: {'holds' if result.larc else 'fails'}")
    regular = None
    if point is not None:
        regular = result.growth == generic.growth
        print(f"regular point: {'yes' if regular else 'no'} (generic growth vector ({', '.join(map(str, generic.growth))}))")
    if not result.complete:
        print(f"note: stopped at bracket length {len(result.dims)} before the dimension became final")
    print(f"method: {result.method}; ended: {result.stopped}; {seconds:.2f} s")
    for note in result.notes:
        print(f"  {note}")
    if args.json:
        write_json(args.json, {
            "growth": list(result.growth),
            "degree": result.degree,
            "larc": result.larc,
            "point": "generic" if point is None else shown,
            "dims": list(result.dims),
            "regular": regular,
            "generic_growth": list(generic.growth),
            "stopped": result.stopped,
            "complete": result.complete,
            "brackets": [w for w, _ in result.brackets],
            "method": result.method,
            "notes": list(result.notes),
            "seconds": round(seconds, 4),
        })
    return 0
