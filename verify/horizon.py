"""Which control horizons Nc reach what, for the (2,n) chained system, with a certificate per row.

For Nc = 1..n+1: the generic rank of the Jacobian of the endpoint map, whether the hardest target
e_n = (0,...,0,1) is reachable, whether the map is onto, and the certificate with its strength
(unreachable: the node-polynomial identity s_n = sum c_k s_k expanded exactly in python-flint, or
at exact random points with the Schwartz-Zippel bound when too large, plus Groebner bases {1} for
n <= 8; onto: exact full-rank witnesses and an exact control sequence reaching e_n, replayed).
"""

from __future__ import annotations

import argparse
import sys
import time

from .cli import positive_int
from .errors import UsageError
from .report import table, write_json


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--n", type=positive_int(2, "--n"), default=5, help="dimension of the (2,n) chained system (default 5)"
    )
    from .budget import NC_LIMIT
    from .numbers import SEED_LIMIT, integer, real

    parser.add_argument(
        "--nc-max",
        type=integer("--nc-max", 1, NC_LIMIT),
        default=None,
        help="largest control horizon of the table (default n+1)",
    )
    parser.add_argument(
        "--seed", type=integer("--seed", 0, SEED_LIMIT - 1), default=0, help="seed of the random points (default 0)"
    )
    parser.add_argument(
        "--budget",
        type=real("--budget"),
        default=120.0,
        help="refuse a table estimated to take longer than this many seconds (default 120)",
    )
    parser.add_argument("--json", metavar="FILE", default=None, help="write the table as JSON (- for stdout)")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    # your own system (verify/horizon_system.py): given as `growth` takes it
    parser.add_argument("--vars", default=None, help="your system: comma-separated coordinate names (then --field)")
    parser.add_argument(
        "--field",
        action="append",
        default=None,
        help="your system: a vector field as comma-separated components (repeat for each field)",
    )
    parser.add_argument(
        "--at",
        default=None,
        help='your system: start point, e.g. "theta=0,x=1"; coordinates left out are 0 (default: the origin)',
    )
    parser.add_argument(
        "--target",
        action="append",
        default=None,
        help='your system: a target state, e.g. "0,0.5,0,0" (repeatable; default: exp(Y)(z0) for each '
        "top-layer bracket field Y of the filtration at the point)",
    )


def _certificate_text(row) -> str:
    from paper_checks.horizon_prose import certificate_json

    cert = certificate_json(row.certificate)
    if cert["kind"] in ("groebner+nullstellensatz", "nullstellensatz"):
        ns = cert.get("nullstellensatz", {})
        parts = []
        if "groebner_basis" in cert:
            parts.append("GB={" + ",".join(cert["groebner_basis"]) + "}")
            f5b = cert.get("groebner_basis_f5b")
            if f5b is not None:
                parts.append("F5B={" + ",".join(f5b) + "}")
        if ns.get("route") == "points":
            chk = ns.get("check", {})
            parts.append(
                f"s_n = sum c_k s_k at {chk.get('points')} random points "
                + ("holds" if ns.get("holds") else "FAILS")
                + f" (error <= {chk.get('error_bound', 0):.0e})"
            )
        else:
            parts.append("s_n = sum c_k s_k " + ("expanded to 0" if ns.get("expanded_to_zero") else "NOT checked"))
        if "groebner_basis" not in cert:
            parts.append("GB skipped")
        return ", ".join(parts) + f" [{cert.get('strength') or 'undecided'}]"
    if cert["kind"] == "full-rank-in-w":
        return (
            f"A(v) rank n-1 at sum v = 0 and 1 (minors {cert['sum0']['minor']['det']}, "
            f"{cert['sum1']['minor']['det']}) + dilation [exact]"
        )
    return "none: undecided"


def _yes_no(value) -> str:
    return {True: "yes", False: "no", None: "?"}[value]


def run(args: argparse.Namespace) -> int:
    if args.vars is not None or args.field:
        from .horizon_system import run_system

        return run_system(args)
    from liealg.chained.reachability import horizon_table
    from paper_checks.horizon_prose import RANK_EXPLANATION, row_json

    from .budget import BudgetExceeded, Deadline, check_budget, horizon_estimate, refuse_over

    n = args.n
    nc_max = n + 1 if args.nc_max is None else args.nc_max
    budget = check_budget(args.budget)
    estimate = horizon_estimate(n, nc_max)
    if not estimate <= budget:
        cheap = max((m for m in range(1, min(nc_max, 200) + 1) if horizon_estimate(n, m) <= budget), default=None)
        offer = f"--nc-max {cheap} (rows Nc = 1..{cheap} fit)" if cheap else "a smaller --n"
        refuse_over(estimate, budget, f"horizon --n {n} with Nc up to {nc_max}", offer)

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"  … {message}", file=sys.stderr, flush=True)

    import random

    start = time.perf_counter()
    deadline = Deadline(budget, f"horizon --n {n}")
    try:
        with deadline:
            rows = horizon_table(n, nc_max, random.Random(f"{args.seed}:horizon:{n}"), progress=progress)
    except BudgetExceeded:
        raise UsageError(deadline.message()) from None
    total = time.perf_counter() - start

    lines = []
    for r in rows:
        witness = "-" if r.witness is None else f"v={r.witness['v']} w={r.witness['w']}"
        lines.append(
            (
                r.nc,
                f"{r.jacobian_rank}" + ("" if r.jacobian["certified"] else " (lower bound)"),
                _yes_no(r.hardest_reachable),
                _yes_no(r.surjective),
                _certificate_text(r),
                witness,
                f"{r.seconds:.2f}s",
            )
        )
    print(f"(2,{n}) chained system, endpoint map s of Nc held moves (Te = 1), hardest target e_{n} = (0,...,0,1)")
    print(
        table(
            ("Nc", "rank ds/dnu", f"e_{n} reached", "onto", "certificate", "witness reaching e_n (replayed)", "time"),
            lines,
            max_width=90,
        )
    )
    print()
    print("What the rank shows: " + RANK_EXPLANATION)
    decided = all(r.surjective is not None for r in rows)
    minimal = next((r.nc for r in rows if r.surjective), None)
    print(
        f"\nSmallest onto horizon: Nc = {minimal if minimal is not None else '?'} (paper: Nc = p + 1 = {n}); "
        f"{len(rows)} rows in {total:.1f} s"
    )
    if args.json:
        write_json(
            args.json,
            {
                "n": n,
                "seed": args.seed,
                "rows": [row_json(r) for r in rows],
                "rank_explanation": RANK_EXPLANATION,
                "seconds": round(total, 3),
            },
        )
    return 0 if decided else 1
