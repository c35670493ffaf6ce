"""Benchmark: exact QQ linear algebra, before (Gauss-Jordan over Fractions) and after (liealg.exact.qq on flint).

Run by hand: ``python benchmarks/bench_linalg.py [--repeat R] [--json FILE]``.  For square integer
matrices of size 10, 20, 30 (entries in [-99, 99], seeded) it times rank, determinant, solve and
reduced echelon form by the engine's old pure-Python elimination (reproduced below as the
baseline, as it was in ``liealg.exact.polyring`` before the move to flint) and by :mod:`liealg.exact.qq`, and
checks that both give the same exact answers.  Prints medians and the ratio before/after.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import time
from fractions import Fraction

from liealg.exact import qq

# --------------------------------------------------------------------------- the baseline ("before")


def _rref_fraction(rows):
    m = [[Fraction(x) for x in r] for r in rows]
    pivots, r = [], 0
    ncols = len(m[0]) if m else 0
    for c in range(ncols):
        p = next((i for i in range(r, len(m)) if m[i][c] != 0), None)
        if p is None:
            continue
        m[r], m[p] = m[p], m[r]
        inv = 1 / m[r][c]
        m[r] = [x * inv for x in m[r]]
        for i in range(len(m)):
            if i != r and m[i][c] != 0:
                f = m[i][c]
                m[i] = [a - f * b for a, b in zip(m[i], m[r])]
        pivots.append(c)
        r += 1
        if r == len(m):
            break
    return m, pivots


def _det_fraction(M):
    A = [[Fraction(x) for x in row] for row in M]
    n, det = len(A), Fraction(1)
    for k in range(n):
        piv = next((i for i in range(k, n) if A[i][k] != 0), None)
        if piv is None:
            return Fraction(0)
        if piv != k:
            A[k], A[piv] = A[piv], A[k]
            det = -det
        det *= A[k][k]
        for i in range(k + 1, n):
            f = A[i][k] / A[k][k]
            if f:
                for j in range(k, n):
                    A[i][j] -= f * A[k][j]
    return det


def _solve_fraction(M, b):
    red, _ = _rref_fraction([list(r) + [x] for r, x in zip(M, b)])
    return [row[-1] for row in red]


BEFORE = {
    "rank": lambda M, b: len(_rref_fraction(M)[1]),
    "det": lambda M, b: _det_fraction(M),
    "solve": _solve_fraction,
    "rref": lambda M, b: _rref_fraction(M),
}
AFTER = {
    "rank": lambda M, b: qq.rank(M),
    "det": lambda M, b: qq.det(M),
    "solve": qq.solve,
    "rref": lambda M, b: qq.rref(M),
}


def _median(func, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        out = func()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    rng = random.Random(0)
    rows = []
    for size in (10, 20, 30):
        M = [[rng.randint(-99, 99) for _ in range(size)] for _ in range(size)]
        b = [rng.randint(-99, 99) for _ in range(size)]
        for op in BEFORE:
            t0, r0 = _median(lambda: BEFORE[op](M, b), args.repeat)
            t1, r1 = _median(lambda: AFTER[op](M, b), args.repeat)
            if r0 != r1:
                raise AssertionError(f"{op} at size {size}: the two routes disagree")
            rows.append({"size": size, "operation": op, "before_ms": 1e3 * t0, "after_ms": 1e3 * t1, "ratio": t0 / t1})
            print(
                f"{size:3d}x{size:<3d} {op:6s} before {1e3 * t0:9.3f} ms   after {1e3 * t1:8.4f} ms   "
                f"ratio {t0 / t1:8.0f}x",
                flush=True,
            )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"repeat": args.repeat, "rows": rows}, fh, indent=2)


if __name__ == "__main__":
    main()
