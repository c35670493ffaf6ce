"""Which control horizons Nc reach what, for the (2,n) chained system, with a certificate per row.

For Nc = 1..n+1: the generic rank of the Jacobian of the endpoint map, whether the hardest target
e_n = (0,...,0,1) is reachable, whether the map is onto, and the certificate (Groebner basis {1}
plus an expanded Nullstellensatz identity when unreachable; exact full-rank witnesses and an
exact control sequence reaching e_n, replayed, when onto).
"""
from __future__ import annotations

import argparse
import sys
import time

from .cli import positive_int
from .errors import UsageError
from .report import table, write_json


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--n", type=positive_int(2, "--n"), default=5, help="dimension of the (2,n) chained system (default 5)")
    parser.add_argument("--nc-max", type=positive_int(1, "--nc-max"), default=None,
                        help="largest control horizon of the table (default n+1)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random points (default 0)")
    parser.add_argument("--budget", type=float, default=120.0,
                        help="refuse a table estimated to take longer than this many seconds (default 120)")
    parser.add_argument("--json", metavar="FILE", default=None, help="write the table as JSON (- for stdout)")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    # your own system (verify/horizon_system.py): given as `growth` takes it
    parser.add_argument("--vars", default=None, help="your system: comma-separated coordinate names (then --field)")
    parser.add_argument("--field", action="append", default=None,
                        help="your system: a vector field as comma-separated components (repeat for each field)")
    parser.add_argument("--at", default=None, help='your system: start point, e.g. "theta=0,x=1" (default: the origin)')
    parser.add_argument("--target", action="append", default=None,
                        help='your system: a target state, e.g. "0,0.5,0,0" (repeatable; default: the top layer of the filtration)')


def _certificate_text(row) -> str:
    cert = row.certificate
    if cert["kind"] == "groebner+nullstellensatz":
        ns = cert.get("nullstellensatz", {})
        f5b = cert.get("groebner_basis_f5b")
        parts = ["GB={" + ",".join(cert["groebner_basis"]) + "}"]
        if f5b is not None:
            parts.append("F5B={" + ",".join(f5b) + "}")
        parts.append("Nullstellensatz " + ("expanded to 0" if ns.get("expanded_to_zero") else "NOT checked"))
        return ", ".join(parts)
    if cert["kind"] == "full-rank-in-w":
        return (f"A(v) rank n-1 at sum v = 0 and 1 (minors {cert['sum0']['minor']['det']}, "
                f"{cert['sum1']['minor']['det']}) + dilation")
    return "none: undecided"


def _yes_no(value) -> str:
    return {True: "yes", False: "no", None: "?"}[value]


def run(args: argparse.Namespace) -> int:
    if args.vars is not None or args.field:
        from .horizon_system import run_system

        return run_system(args)
    from liealg.reachability import RANK_EXPLANATION, estimate_seconds, horizon_table

    n = args.n
    nc_max = n + 1 if args.nc_max is None else args.nc_max
    if args.budget <= 0:
        raise UsageError(f"--budget must be positive, got {args.budget}")
    estimate = estimate_seconds(n, nc_max)
    if estimate > args.budget:
        cheap = max((m for m in range(1, nc_max + 1) if estimate_seconds(n, m) <= args.budget), default=None)
        offer = f"; or --nc-max {cheap} (rows Nc = 1..{cheap} fit)" if cheap else ""
        raise UsageError(
            f"--n {n} with Nc up to {nc_max} is estimated at {estimate:.0f} s, over the budget of "
            f"{args.budget:.0f} s: raise it with --budget {estimate * 1.5:.0f}{offer}"
        )

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"  … {message}", file=sys.stderr, flush=True)

    import random

    start = time.perf_counter()
    rows = horizon_table(n, nc_max, random.Random(f"{args.seed}:horizon:{n}"), progress=progress)
    total = time.perf_counter() - start

    lines = []
    for r in rows:
        witness = "-" if r.witness is None else f"v={r.witness['v']} w={r.witness['w']}"
        lines.append((r.nc, f"{r.jacobian_rank}" + ("" if r.jacobian["certified"] else " (lower bound)"),
                      _yes_no(r.hardest_reachable), _yes_no(r.surjective), _certificate_text(r), witness,
                      f"{r.seconds:.2f}s"))
    print(f"(2,{n}) chained system, endpoint map s of Nc held moves (Te = 1), hardest target e_{n} = (0,...,0,1)")
    print(table(("Nc", "rank ds/dnu", f"e_{n} reached", "onto", "certificate", "witness reaching e_n (replayed)", "time"),
                lines, max_width=90))
    print()
    print("What the rank shows: " + RANK_EXPLANATION)
    decided = all(r.surjective is not None for r in rows)
    minimal = next((r.nc for r in rows if r.surjective), None)
    print(f"\nSmallest onto horizon: Nc = {minimal if minimal is not None else '?'} (paper: Nc = p + 1 = {n}); "
          f"{len(rows)} rows in {total:.1f} s")
    if args.json:
        write_json(args.json, {"n": n, "seed": args.seed, "rows": [r.to_json() for r in rows],
                               "rank_explanation": RANK_EXPLANATION, "seconds": round(total, 3)})
    return 0 if decided else 1
