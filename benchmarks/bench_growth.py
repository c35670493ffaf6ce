"""Benchmark: growth vectors of the (2,n) chained system and of the N-trailer system.

Run by hand: ``python benchmarks/bench_growth.py [--repeat R] [--json FILE]``.  Prints the median of R
runs (and min/max) for each case; the machine is noisy, so medians and ratios are what to read.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import sympy as sp

from liealg import models
from liealg.lie.filtration import filtration_at, generic_filtration


def timed(func, repeat):
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = func()
        times.append(time.perf_counter() - start)
    return result, times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    rows = []
    cases = [(f"chained n={n}", (lambda n=n: generic_filtration(models.chained(n)))) for n in (5, 10, 20, 30)]
    for N in (1, 2, 3):
        system = models.trailers(N)
        perpendicular = {c: 0 for c in system.coords}
        for i in range(N + 1):
            perpendicular[system.coords[2 + i]] = i * sp.pi / 2
        cases.append((f"{N} trailer(s), generic", (lambda s=system: generic_filtration(s))))
        cases.append((f"{N} trailer(s), perpendicular", (lambda s=system, p=perpendicular: filtration_at(s, p))))
    for name, func in cases:
        result, times = timed(func, args.repeat)
        rows.append(
            {
                "case": name,
                "growth": list(result.growth),
                "degree": result.degree,
                "median_s": statistics.median(times),
                "min_s": min(times),
                "max_s": max(times),
            }
        )
        print(
            f"{name:32s} growth {str(tuple(result.growth)):28s} p={result.degree!s:3s} "
            f"median {statistics.median(times):8.3f} s  (min {min(times):.3f}, max {max(times):.3f})",
            flush=True,
        )
    machine = (
        f"{platform.processor() or platform.machine()}, {platform.python_implementation()} "
        f"{platform.python_version()}, sympy {sp.__version__}"
    )
    print(f"machine: {machine}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"machine": machine, "repeat": args.repeat, "rows": rows}, fh, indent=2)


if __name__ == "__main__":
    main()
