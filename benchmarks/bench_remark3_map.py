"""Map of Remark 3: where 3-move lateral motions of the car (7) with max|θ| < π/2 exist.

Run by hand: ``python benchmarks/bench_remark3_map.py [--quick] [--json FILE]``; record it for the docs
and for the evidence of ``R3-lateral`` with
``python docs/_measurements/record.py benchmarks/bench_remark3_map.py`` (writes
``docs/_measurements/bench_remark3_map.json``).
Double precision only: the map *proposes*; the claim certifies one counterexample.

Two searches, both seeded:

1. the symmetric family ``u2 = (sβ, -2sβ, sβ)``, ``β = π/2 - ε``, over a grid of lateral
   displacements ``d`` and steering margins ``ε`` (:func:`liealg.car.search.search_symmetric`);
2. general steering rates: ``φ1 = u2_1`` and ``φ2 = u2_1 + u2_2`` drawn anywhere in
   ``(-π/2, π/2)`` (a third of the draws log-uniformly close to ``±π/2``, margin ``1e-9..1e-1``),
   speeds guessed on a log scale (``10^-2 .. 10^2``), the three speeds solved for a lateral target
   with ``d`` log-uniform in ``[1e-2, 10]`` and a random sign;
3. continuation of the branch through the claim's counterexample, in the margin and in ``d``
   (:func:`branch_map`).
"""

from __future__ import annotations

import argparse
import json
import math
import random
import time
from fractions import Fraction
from pathlib import Path

from liealg.car.search import search_symmetric, solve_speeds

HALF_PI = math.pi / 2


def general_search(rng: random.Random, draws: int) -> dict:
    """Search 2 (see the module docstring); returns counts and the solutions inside |θ| < π/2."""
    solved, inside = 0, []
    by_margin = {}
    for _ in range(draws):
        phis = []
        for _ in range(2):
            if rng.random() < 1 / 3:
                phis.append(rng.choice((-1, 1)) * (HALF_PI - 10 ** rng.uniform(-9, -1)))
            else:
                phis.append(rng.uniform(-HALF_PI, HALF_PI) * (1 - 1e-12))
        u2 = [phis[0], phis[1] - phis[0], -phis[1]]
        d = rng.choice((-1, 1)) * 10 ** rng.uniform(-2, 1)
        guess = [rng.choice((-1, 1)) * 10 ** rng.uniform(-2, 2) for _ in range(3)]
        sol = solve_speeds((0.0, d, 0.0), u2, guess)
        margin = HALF_PI - max(abs(p) for p in phis)
        key = f"1e{math.floor(math.log10(margin))}" if margin > 0 else "0"
        row = by_margin.setdefault(key, {"solutions": 0, "inside": 0})
        if sol is None or sol[1] > 1e-10 or max(abs(u) for u in sol[0]) < 1e-9:
            continue
        solved += 1
        row["solutions"] += 1
        if sol[2] < HALF_PI:
            row["inside"] += 1
            inside.append({"d": d, "u1": sol[0], "u2": u2, "margin": margin, "max_abs_theta": sol[2]})
    return {
        "draws": draws,
        "solved": solved,
        "by_margin_decade": dict(sorted(by_margin.items())),
        "inside": sorted(inside, key=lambda r: -r["margin"])[:20],
    }


def branch_map(
    u1: list, beta: float, d0: float, margins, step: float = 1.04, max_steps: int = 200, patience: int = 25
) -> list:
    """Search 3: continuation of the solution branch of the symmetric family through ``(u1, β, d0)``.

    First in the margin ``ε`` (log steps, from ``π/2 - β`` to each margin in ``margins``), then, for
    each margin, in ``d`` (factor ``step`` up and down from ``d0``) while the solve converges and
    until ``max|θ| >= π/2`` has grown over ``patience`` successive steps.
    Returns per margin the ``d`` range of the branch followed, the sub-range with
    ``max|θ| < π/2`` and the smallest ``max|θ|``.
    """
    rows = []
    eps0 = HALF_PI - beta
    guess0 = list(u1)
    for eps in margins:
        # continue in eps from eps0
        guess, ok = list(guess0), True
        n = max(2, int(abs(math.log10(eps / eps0)) * 8))
        for j in range(1, n + 1):
            e = eps0 * (eps / eps0) ** (j / n)
            b = HALF_PI - e
            sol = solve_speeds((0.0, d0, 0.0), [b, -2 * b, b], guess)
            if sol is None or sol[1] > 1e-10:
                ok = False
                break
            guess = sol[0]
        if not ok:
            rows.append({"margin": eps, "followed": False})
            continue
        b = HALF_PI - eps
        pts = []
        for direction in (step, 1 / step):
            g, d, rising, last = list(guess), d0, 0, math.inf
            for _ in range(max_steps):
                sol = solve_speeds((0.0, d, 0.0), [b, -2 * b, b], g)
                if sol is None or sol[1] > 1e-10:
                    break
                pts.append((d, sol[2]))
                rising = rising + 1 if sol[2] >= HALF_PI and sol[2] > last else 0
                last = sol[2]
                if rising > patience:  # outside the window and moving away from it: stop this direction
                    break
                g, d = sol[0], d * direction
        inside = [d for d, t in pts if t < HALF_PI]
        rows.append(
            {
                "margin": eps,
                "followed": True,
                "d_range_followed": sorted([min(d for d, _ in pts), max(d for d, _ in pts)], key=abs),
                "d_range_inside": sorted([min(inside), max(inside)], key=abs) if inside else None,
                "min_max_abs_theta": round(min(t for _, t in pts), 6),
            }
        )
        print(json.dumps(rows[-1]), flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a coarse grid")
    parser.add_argument("--json", type=Path, default=None, help="write the map as JSON to this file")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    ds = [0.05, 0.5, 2.0] if args.quick else [0.01, 0.1, 0.3, 0.5, 1.0, 2.0, 5.0, -0.5]
    ks = [2, 4, 5, 6] if args.quick else [1, 2, 3, 4, 5, 5.5, 6, 7, 8, 10]
    starts = 2 if args.quick else 4
    draws = 100 if args.quick else 1000
    rng = random.Random(f"{args.seed}:R3-map")
    start = time.perf_counter()
    table = []
    for d in ds:
        for rec in search_symmetric(rng, d, [10.0**-k for k in ks], starts):
            best = rec["best"]
            table.append(
                {
                    "d": d,
                    "margin": rec["margin"],
                    "solutions": rec["solutions"],
                    "min_max_abs_theta": None if best is None else round(best["max_abs_theta"], 6),
                }
            )
            print(json.dumps(table[-1]), flush=True)
    sym_seconds = time.perf_counter() - start
    general = general_search(rng, draws)
    # the branch through the claim's counterexample (the same seeded search as R3-lateral: d = 1, margin 1e-3)
    rec = search_symmetric(random.Random(f"{args.seed}:R3-lateral"), 1.0, [1e-3], 3)[0]
    branch = []
    if rec["best"] is not None:
        beta = float(Fraction(rec["best"]["u2"][0]))
        # s = -1 is the mirror image of s = +1 with d -> -d (reflection symmetry)
        branch = branch_map(
            rec["best"]["u1"],
            abs(beta),
            1.0 if beta > 0 else -1.0,
            [
                10.0**-k
                for k in (
                    [2, 3, 4, 6, 8] if args.quick else [0.5, 0.75, 1, 1.25, 1.5, 2, 2.5, 3, 4, 5, 6, 7, 8, 10, 12]
                )
            ],
        )
    found = [r for r in table if r["min_max_abs_theta"] is not None and r["min_max_abs_theta"] < HALF_PI]
    out = {
        "rows": [
            {
                "margin ε = π/2 - max|φ|": r["margin"],
                "d range followed": r.get("d_range_followed"),
                "d with max|θ| < π/2": r.get("d_range_inside"),
                "min max|θ|": r.get("min_max_abs_theta"),
            }
            for r in branch
        ],
        "grid": {
            "symmetric_family": {"d": ds, "margins": [10.0**-k for k in ks], "starts_per_sign": starts},
            "general": {
                "draws": draws,
                "d": "±10^U(-2,1)",
                "phi": "uniform, or margin 10^U(-9,-1) w.p. 1/3",
                "speed_guesses": "±10^U(-2,2)",
            },
        },
        "seed": f"{args.seed}:R3-map",
        "seconds": {"symmetric": round(sym_seconds, 1), "total": round(time.perf_counter() - start, 1)},
        "table": table,
        "general": general,
        "branch": branch,
        "inside_symmetric": {"d": sorted({r["d"] for r in found}), "margins": sorted({r["margin"] for r in found})},
    }
    if args.json:
        args.json.write_text(json.dumps(out, indent=1) + "\n")
    print(json.dumps({k: out[k] for k in ("seconds", "inside_symmetric")}))
    print(json.dumps({k: general[k] for k in ("draws", "solved", "by_margin_decade")}))


if __name__ == "__main__":
    main()
