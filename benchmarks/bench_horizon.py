"""Benchmark: ``verify horizon`` tables, the Groebner step by algorithm, steering, Remark 3 search.

Run by hand: ``python benchmarks/bench_horizon.py [--quick]``.  Prints medians (seconds) and ratios.
"""

from __future__ import annotations

import argparse
import math
import random
import statistics
import time

from liealg.chained.reachability import (
    estimate_seconds,
    groebner_certificate,
    horizon_table,
    nullstellensatz_certificate,
)
from liealg.chained.steering import steer, steer_float


def median_time(func, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="smaller sizes, one repeat")
    parser.add_argument("--n8", action="store_true", help="also time the n = 8 table once")
    args = parser.parse_args()
    repeat = 1 if args.quick else 3

    # ---- the horizon table ------------------------------------------------------------------
    print("== horizon table (python -m verify horizon --n N), Nc = 1..N+1")
    print(f"{'n':>3} {'median s':>10} {'estimate s':>11} {'ratio to n-1':>13}")
    prev = None
    sizes = [4, 5, 6, 7] + ([8] if args.n8 else [])
    for n in sizes:
        rep = 1 if n >= 7 else repeat
        t = median_time(lambda: horizon_table(n, rng=random.Random(0)), rep)
        ratio = f"{t / prev:.1f}x" if prev else "-"
        print(f"{n:>3} {t:>10.3f} {estimate_seconds(n):>11.1f} {ratio:>13}")
        prev = t

    # ---- the Groebner step at Nc = n-1, by algorithm ----------------------------------------
    print("\n== Groebner basis of (s_1..s_{n-1}, s_n - 1) at Nc = n-1 (eliminated ring)")
    print(f"{'n':>3} {'buchberger':>11} {'f5b':>8} {'f5b/buch':>9} {'full ring buch':>15} {'nullstellensatz':>16}")
    for n in (5, 6, 7):
        rep = 1 if n >= 7 else repeat
        tb = median_time(lambda: groebner_certificate(n, n - 1, "buchberger"), rep)
        tf = median_time(lambda: groebner_certificate(n, n - 1, "f5b"), rep)
        tfull = median_time(lambda: groebner_certificate(n, n - 1, "buchberger", eliminate=False), rep)
        tn = median_time(lambda: nullstellensatz_certificate(n, n - 1), rep)
        print(f"{n:>3} {tb:>11.3f} {tf:>8.3f} {tf / tb:>9.2f} {tfull:>15.3f} {tn:>16.3f}")

    # ---- steering ----------------------------------------------------------------------------
    print("\n== steering from a random rational start to a random rational target (n moves)")
    print(f"{'n':>3} {'steer (exact) ms':>17} {'steer_float ms':>15} {'exact/float':>12}")
    rng = random.Random(1)
    for n in (3, 5, 7, 9):
        start = [random.Random(n).randint(-5, 5) for _ in range(n)]
        target = [rng.randint(-5, 5) for _ in range(n)]
        te = median_time(lambda: steer(start, target), 5 * repeat)
        tf = median_time(lambda: steer_float(start, target), 5 * repeat)
        print(f"{n:>3} {1e3 * te:>17.2f} {1e3 * tf:>15.2f} {te / tf:>12.1f}")

    # ---- Remark 3: many 3-move lateral motions ------------------------------------------------
    from liealg.car import is_retracing, solve_three_moves_float

    attempts = 300 if args.quick else 3000
    print(f"\n== Remark 3: 3-move car solutions from {attempts} seeded random starts (double precision)")
    print(f"{'target':>23} {'solutions':>10} {'min max|θ|':>11} {'median':>8} {'below π/2':>10} {'seconds':>8}")
    targets = [(f"lateral (0, {d}, 0, 0)", (0, d, 0, 0)) for d in (0.05, 0.5, 2.0, 5.0)]
    targets.append(("rotation (0, 0, π/4, 0)", (0, 0, math.pi / 4, 0)))
    for label, target in targets:
        rng = random.Random(2024)
        start = time.perf_counter()
        thetas = []
        for _ in range(attempts):
            sol = solve_three_moves_float(
                target, (rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)), (rng.uniform(-8, 8), rng.uniform(-8, 8))
            )
            if sol and sol[2] < 1e-9 and max(map(abs, sol[0])) < 20 and not is_retracing(sol[0], sol[1], 1e-6):
                thetas.append(sol[3])
        spent = time.perf_counter() - start
        if thetas:
            below = sum(t < math.pi / 2 for t in thetas)
            print(
                f"{label:>23} {len(thetas):>10} {min(thetas):>11.4f} {statistics.median(thetas):>8.3f} "
                f"{below:>10} {spent:>8.1f}"
            )
        else:
            print(f"{label:>23} {0:>10} {'-':>11} {'-':>8} {'-':>10} {spent:>8.1f}")


if __name__ == "__main__":
    main()
