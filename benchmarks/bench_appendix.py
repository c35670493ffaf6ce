"""Benchmark of the Appendix engine: sympy Expr trees versus the polynomial ring (and flint), and growth in n.

Run by hand from the repository root (with the package installed, ``pip install -e .``, or with
``PYTHONPATH=.``)::

    python benchmarks/bench_appendix.py            # default sizes
    python benchmarks/bench_appendix.py --quick    # smaller sizes, fewer repeats

Part 1 derives, for Nc = n, the eliminated endpoint map, the matrix D of (A.23) and det F_Nc
(the core of claims A.21-A.30) three ways in one run and prints the medians side by side with
their ratios: sympy ``Expr`` arithmetic (symbols, ``expand``, ``subs``, ``Matrix.det``), the sympy
polynomial ring over QQ (the route of :mod:`liealg.chained.appendix`), and the ring derivation with the
determinant by Bareiss on python-flint ``fmpq_mpoly``.  Part 2 times the whole appendix section
of ``python -m verify`` (in-process) for growing n.
"""

from __future__ import annotations

import argparse
import statistics
import time

import sympy

from liealg.chained import appendix as ap
from liealg.chained.group import endpoint
from liealg.exact.polyring import bareiss, control_ring, to_flint


# ---------------------------------------------------------------- route 1: sympy Expr trees
def expr_route(Nc: int, n: int):
    v = sympy.symbols(f"v1:{Nc + 1}")
    w = sympy.symbols(f"w1:{Nc + 1}")
    s = [sympy.expand(c) for c in endpoint(list(v), list(w), n=n)]
    sub = {v[-1]: -sum(v[:-1]), w[-1]: -sum(w[:-1])}
    sbar = [sympy.expand(c.subs(sub, simultaneous=True)) for c in s]
    D = [[sympy.expand(sympy.diff(sbar[i + 2], w[j])) for j in range(Nc - 2)] for i in range(n - 2)]
    F = sympy.Matrix(ap.F_matrix(D, Nc, 0))
    return sympy.expand(F.det(method="bareiss"))


# ---------------------------------------------------------------- route 2: sympy polynomial ring
def ring_route(Nc: int, n: int):
    C, D, _ = ap.D_derived(n, Nc)
    return bareiss(ap.F_matrix(D, Nc, 0))[-1]


# ---------------------------------------------------------------- route 3: ring derivation, flint determinant
def flint_route(Nc: int, n: int):
    import flint

    C, D, _ = ap.D_derived(n, Nc)
    ctx = flint.fmpq_mpoly_ctx.get(tuple(str(g) for g in C.ring.gens), "lex")
    A = [[to_flint(e, ctx) for e in row] for row in ap.F_matrix(D, Nc, 0)]
    prev = ctx.constant(1)
    m = len(A)
    for k in range(m):
        for i in range(k + 1, m):
            for j in range(k + 1, m):
                A[i][j] = (A[i][j] * A[k][k] - A[i][k] * A[k][j]) / prev
        prev = A[k][k]
    return A[m - 1][m - 1]


def median_time(func, *args, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func(*args)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def part1(sizes, repeats):
    print(f"Part 1 -- derive D and det F_Nc for Nc = n (median of {repeats} runs, seconds)")
    print(
        f"{'n = Nc':>6}  {'sympy Expr':>11}  {'QQ ring':>9}  {'ring+flint':>10}  {'Expr/ring':>9}  {'Expr/flint':>10}"
    )
    for n in sizes:
        Nc = n
        # the three routes give the same determinant
        d_ring = ring_route(Nc, n)
        C = control_ring(Nc)
        assert sympy.expand(expr_route(Nc, n) - d_ring.as_expr()) == 0
        import flint

        ctx = flint.fmpq_mpoly_ctx.get(tuple(str(g) for g in C.ring.gens), "lex")
        assert flint_route(Nc, n) == to_flint(d_ring, ctx)
        te = median_time(expr_route, Nc, n, repeats=repeats if n <= 5 else 1)  # Expr at n = 6 takes ~30 s
        tr = median_time(ring_route, Nc, n, repeats=repeats)
        tf = median_time(flint_route, Nc, n, repeats=repeats)
        print(f"{n:>6}  {te:>11.3f}  {tr:>9.3f}  {tf:>10.3f}  {te / tr:>9.1f}  {te / tf:>10.1f}")


def part2(sizes):
    import paper_checks
    from paper_checks import appendix as pa
    from paper_checks.claim import REGISTRY, Context

    ids = [cid for cid, f in REGISTRY.items() if f.__module__ == pa.__name__]
    print(f"\nPart 2 -- the {len(ids)} appendix claims, in process (fresh caches per n)")
    print(f"{'n':>3}  {'seconds':>8}  verdicts")
    for n in sizes:
        pa._derived.cache_clear()
        pa._det.cache_clear()
        start = time.perf_counter()
        claims = [paper_checks.run_check(cid, Context(n=n)) for cid in ids]
        total = time.perf_counter() - start
        counts = {}
        for c in claims:
            counts[c.status] = counts.get(c.status, 0) + 1
        print(f"{n:>3}  {total:>8.2f}  {counts}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes and one repeat")
    args = parser.parse_args()
    if args.quick:
        part1([3, 4, 5], repeats=1)
        part2([4, 5, 6])
    else:
        part1([3, 4, 5, 6], repeats=3)
        part2([4, 5, 6, 7, 8, 9])


if __name__ == "__main__":
    main()
