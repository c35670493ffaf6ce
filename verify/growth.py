"""Growth vector, degree of nonholonomy and rank condition of a driftless system given on the command line.

Example: ``python -m verify growth --vars x,y,theta --field "cos(theta),sin(theta),0" --field "0,0,1" --at "theta=0"``
"""

from __future__ import annotations

import sys
import time

from .budget import BudgetExceeded, Deadline, check_budget, clock_start
from .errors import UsageError
from .messages import not_rational, one_input_warning, plain
from .numbers import SEED_LIMIT, integer, real
from .parsing import parse_field, parse_vars, point_text, resolve_point
from .report import write_json

#: Most fields ``growth`` accepts (more than the dimension is allowed, but bounded).
MAX_FIELDS = 40
#: Longest bracket ``--max-length`` may ask for.
MAX_LENGTH = 200


def add_arguments(parser) -> None:
    parser.add_argument("--vars", required=True, help="comma-separated coordinate names, e.g. x,y,theta")
    parser.add_argument(
        "--field",
        action="append",
        required=True,
        help="a vector field as comma-separated components (repeat for each field)",
    )
    parser.add_argument(
        "--at", default=None, help='a point, e.g. "theta=pi/2,x=1"; coordinates left out are 0 (default: generic)'
    )
    parser.add_argument(
        "--max-length",
        type=integer("--max-length", 1, MAX_LENGTH),
        default=None,
        help=f"longest bracket to try at a point (default 3n, at most {MAX_LENGTH})",
    )
    parser.add_argument(
        "--seed",
        type=integer("--seed", 0, SEED_LIMIT - 1),
        default=0,
        help="seed of the exact random points (default 0)",
    )
    parser.add_argument(
        "--budget",
        type=real("--budget"),
        default=30.0,
        help="seconds the computation may take; stopped with a one-line error beyond (default 30)",
    )
    parser.add_argument("--json", metavar="FILE", default=None, help="write the result as JSON (- for stdout)")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")


def run(args) -> int:
    from liealg.lie.charts import NotRational
    from liealg.lie.fields import DriftlessSystem
    from liealg.lie.filtration import filtration_at, generic_filtration

    budget = check_budget(args.budget)
    coords = parse_vars(args.vars)
    if len(args.field) > MAX_FIELDS:
        raise UsageError(f"--field: {len(args.field)} fields, more than the limit of {MAX_FIELDS}")

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"  … {message}", file=sys.stderr, flush=True)

    start = time.perf_counter()
    deadline = Deadline(budget, "growth", progress=progress, start=clock_start())  # the command's one clock
    try:
        with deadline:
            fields = [parse_field(text, coords, k) for k, text in enumerate(args.field, 1)]
            point = resolve_point(args.at, coords) if args.at is not None else None
            system = DriftlessSystem(coords, tuple(fields))
            warning = one_input_warning(len(fields), len(coords))  # said with the result, not before a refusal
            generic = generic_filtration(system, seed=args.seed)
            result = (
                generic if point is None else filtration_at(system, point, max_length=args.max_length, seed=args.seed)
            )
    except BudgetExceeded:
        raise UsageError(deadline.message()) from None
    except NotRational as exc:
        if deadline.expired:
            raise UsageError(deadline.message()) from None
        raise UsageError(not_rational(exc, "growth")) from None
    except (ValueError, ZeroDivisionError, ArithmeticError, TypeError) as exc:
        if deadline.expired:
            raise UsageError(deadline.message()) from None
        raise UsageError(f"cannot compute the filtration: {plain(exc)}") from None
    seconds = time.perf_counter() - start

    shown = None if point is None else {str(k): str(v) for k, v in result.point.items()}
    where = "generic point" if point is None else "point " + point_text(result.point)
    if warning:
        print(warning, file=sys.stderr)
    print(f"system: {len(fields)} field(s) on ({', '.join(map(str, coords))}), at a {where}")
    for k, d in enumerate(result.dims, 1):
        print(f"  dim g_{k} = {d}")
    print(f"growth vector: ({', '.join(map(str, result.growth))})")
    print(f"degree of nonholonomy p: {result.degree if result.degree is not None else 'none (rank condition fails)'}")
    print(f"Lie algebra rank condition: {'holds' if result.larc else 'fails'}")
    regular = None
    if point is not None:
        regular = result.growth == generic.growth
        print(
            f"regular point: {'yes' if regular else 'no'} (generic growth vector "
            f"({', '.join(map(str, generic.growth))}))"
        )
    if not result.complete:
        print(f"note: stopped at bracket length {len(result.dims)} before the dimension became final")
    print(f"method: {result.method}; ended: {result.stopped}; {seconds:.2f} s")
    for note in result.notes:
        print(f"  {note}")
    if args.json:
        write_json(
            args.json,
            {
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
            },
        )
    return 0
