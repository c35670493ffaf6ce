"""Benchmark: the unreachability certificate of the row Nc = n-1 against n, route by route, with the fitted growth.

Run by hand: ``python benchmarks/bench_certificates.py [--quick] [--json FILE]`` (record it with
``python docs/_measurements/record.py benchmarks/bench_certificates.py``).

Routes (all for the hardest row ``Nc = n - 1``, where each is most expensive):

- ``flint-exact``: the node-polynomial identity ``s_n = sum c_k s_k`` expanded in python-flint over
  ``Q[Y, w]`` (:func:`liealg.chained.certificate.check_exact`), while its term products stay under
  ``--max-exact-terms``;
- ``points``: the same identity at 3 exact random integer points (:func:`liealg.chained.certificate.check_points`);
- ``sympy-derivation``: cofactors derived in sympy over ``Q[v, w]`` (``c_1`` by exact division) and the
  identity expanded (:func:`liealg.chained.reachability.nullstellensatz_certificate`), while ``s_n`` has at
  most ``--max-sympy-terms`` terms;
- ``groebner``: the reduced Groebner basis of ``(s_1..s_{n-1}, s_n - 1)`` by Buchberger, up to ``--groebner-max-n``;
- ``horizon-table``: the whole ``verify horizon`` table (Nc = 1..n+1) for a few n.

Each time is the median of ``--repeat`` runs (one run above 2 s).  Growth: least-squares fits of
``log t`` against ``n`` (rate per unit of n) and against ``log n`` (power), over the times above 1 ms.
"""

from __future__ import annotations

import argparse
import json
import math
import random
import statistics
import time

from liealg.chained import certificate as cert
from liealg.chained.reachability import (
    check_nullstellensatz,
    groebner_certificate,
    horizon_table,
    nullstellensatz_certificate,
    sympy_route_terms,
)


def median_time(func, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
        if times[-1] > 2.0:
            break
    return statistics.median(times)


def fit(points: list[tuple[int, float]]) -> dict | None:
    """Least squares of log t on n (exponential rate) and on log n (power law), for t > 1 ms."""
    pts = [(n, t) for n, t in points if t > 0.001]
    if len(pts) < 3:
        return None

    def slope(xs, ys):
        mx, my = statistics.fmean(xs), statistics.fmean(ys)
        sxx = sum((x - mx) ** 2 for x in xs)
        return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx

    ns = [n for n, _ in pts]
    logt = [math.log(t) for _, t in pts]
    rate = slope(ns, logt)
    power = slope([math.log(n) for n in ns], logt)
    return {"n_range": [min(ns), max(ns)], "factor_per_n": round(math.exp(rate), 3), "power_of_n": round(power, 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="n = 4..12, one repeat")
    parser.add_argument("--repeat", type=int, default=3, help="repeats per size (median; default 3)")
    parser.add_argument("--max-exact-terms", type=int, default=10_000_000, help="largest flint expansion timed")
    parser.add_argument("--max-sympy-terms", type=int, default=30_000, help="largest sympy expansion timed")
    parser.add_argument("--groebner-max-n", type=int, default=7, help="largest n of the Groebner route (n = 8: ~20 s)")
    parser.add_argument("--json", metavar="FILE", default=None, help="write the rows and fits as JSON")
    args = parser.parse_args()
    nmax = 12 if args.quick else 20
    repeat = 1 if args.quick else args.repeat
    routes: dict[str, list] = {
        "flint-exact": [],
        "points": [],
        "sympy-derivation": [],
        "groebner": [],
        "horizon-table": [],
    }
    rows = []
    print("== the certificate of the row Nc = n-1 (seconds, median), route by route")
    print(f"{'n':>3} {'term products':>14} {'flint-exact':>12} {'points':>8} {'sympy':>8} {'groebner':>9}")
    for n in range(4, nmax + 1):
        nc = n - 1
        row = {"n": n, "nc": nc, "term_products": cert.expansion_terms(n, nc), "sympy_terms": sympy_route_terms(n, nc)}
        if row["term_products"] <= args.max_exact_terms:
            assert cert.check_exact(n, nc)["holds"]
            row["flint-exact"] = median_time(lambda: cert.check_exact(n, nc), repeat)
        rng = random.Random(n)
        assert cert.check_points(n, nc, rng)["holds"]
        row["points"] = median_time(lambda: cert.check_points(n, nc, rng), repeat)
        if row["sympy_terms"] <= args.max_sympy_terms:

            def sympy_route():
                R, c = nullstellensatz_certificate(n, nc)
                assert check_nullstellensatz(n, nc, c, R)

            row["sympy-derivation"] = median_time(sympy_route, repeat)
        if n <= args.groebner_max_n:
            row["groebner"] = median_time(lambda: groebner_certificate(n, nc, "buchberger"), 1 if n >= 7 else repeat)
        for key in ("flint-exact", "points", "sympy-derivation", "groebner"):
            if key in row:
                routes[key].append((n, row[key]))
        cells = [
            f"{row[k]:.4f}" if k in row else "-" for k in ("flint-exact", "points", "sympy-derivation", "groebner")
        ]
        print(f"{n:>3} {row['term_products']:>14} {cells[0]:>12} {cells[1]:>8} {cells[2]:>8} {cells[3]:>9}", flush=True)
        rows.append(row)

    print("\n== the whole table: python -m verify horizon --n N (Nc = 1..N+1; Groebner for N <= 8)")
    table = []
    for n in (4, 8, 12) if args.quick else (4, 8, 12, 16, 20):
        start = time.perf_counter()
        got = horizon_table(n, rng=random.Random(0))
        seconds = time.perf_counter() - start
        strengths = sorted({str(r.certificate.get("strength")) for r in got})
        decided = all(r.surjective is not None for r in got)
        table.append({"n": n, "seconds": round(seconds, 3), "decided": decided, "strengths": strengths})
        routes["horizon-table"].append((n, seconds))
        print(f"  n = {n:>2}: {seconds:7.2f} s, every row decided: {decided}, strengths {strengths}", flush=True)

    print("\n== fitted growth of the time (least squares over the times above 1 ms)")
    fits = {}
    for key, pts in routes.items():
        f = fit(pts)
        fits[key] = f
        if f:
            print(
                f"  {key:>17}: x{f['factor_per_n']:.2f} per unit of n, ~ n^{f['power_of_n']:.1f} "
                f"(n = {f['n_range'][0]}..{f['n_range'][1]})"
            )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"rows": rows, "horizon_table": table, "fits": fits}, fh, indent=1)


if __name__ == "__main__":
    main()
