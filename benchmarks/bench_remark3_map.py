"""Map of Remark 3: where 3-move lateral motions of the car (7) with max|θ| < π/2 exist.

Run by hand: ``python benchmarks/bench_remark3_map.py [--quick] [--out FILE]``; writes
``docs/_measurements/bench_remark3_map.json`` (summarised in the evidence of ``R3-lateral``).
Double precision only: the map *proposes*; the claim certifies one counterexample.

Two searches, both seeded:

1. the symmetric family ``u2 = (sβ, -2sβ, sβ)``, ``β = π/2 - ε``, over a grid of lateral
   displacements ``d`` and steering margins ``ε`` (:func:`liealg.car_search.search_symmetric`);
2. general steering rates: ``φ1 = u2_1`` and ``φ2 = u2_1 + u2_2`` drawn anywhere in
   ``(-π/2, π/2)`` (a third of the draws log-uniformly close to ``±π/2``, margin ``1e-9..1e-1``),
   speeds guessed on a log scale (``10^-2 .. 10^2``), the three speeds solved for a lateral target
   with ``d`` log-uniform in ``[1e-2, 10]`` and a random sign.
"""
from __future__ import annotations

import argparse
import json
import math
import random
import time
from pathlib import Path

from liealg.car_search import search_symmetric, solve_speeds

HALF_PI = math.pi / 2
OUT = Path(__file__).resolve().parents[1] / "docs" / "_measurements" / "bench_remark3_map.json"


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
    return {"draws": draws, "solved": solved, "by_margin_decade": dict(sorted(by_margin.items())),
            "inside": sorted(inside, key=lambda r: -r["margin"])[:20]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a coarse grid")
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    ds = [0.05, 0.5, 2.0] if args.quick else [0.01, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0, -0.5]
    ks = [2, 4, 5, 6] if args.quick else [1, 2, 3, 4, 4.5, 5, 5.5, 6, 6.5, 7, 8, 10]
    starts = 2 if args.quick else 4
    draws = 100 if args.quick else 3000
    rng = random.Random(f"{args.seed}:R3-map")
    start = time.perf_counter()
    table = []
    for d in ds:
        for rec in search_symmetric(rng, d, [10.0**-k for k in ks], starts):
            best = rec["best"]
            table.append({"d": d, "margin": rec["margin"], "solutions": rec["solutions"],
                          "min_max_abs_theta": None if best is None else round(best["max_abs_theta"], 6)})
            print(json.dumps(table[-1]), flush=True)
    sym_seconds = time.perf_counter() - start
    general = general_search(rng, draws)
    found = [r for r in table if r["min_max_abs_theta"] is not None and r["min_max_abs_theta"] < HALF_PI]
    out = {
        "grid": {"symmetric_family": {"d": ds, "margins": [10.0**-k for k in ks], "starts_per_sign": starts},
                 "general": {"draws": draws, "d": "±10^U(-2,1)", "phi": "uniform, or margin 10^U(-9,-1) w.p. 1/3",
                             "speed_guesses": "±10^U(-2,2)"}},
        "seed": f"{args.seed}:R3-map",
        "seconds": {"symmetric": round(sym_seconds, 1), "total": round(time.perf_counter() - start, 1)},
        "table": table,
        "general": general,
        "inside_symmetric": {"d": sorted({r["d"] for r in found}),
                             "margins": sorted({r["margin"] for r in found})},
    }
    args.out.write_text(json.dumps(out, indent=1) + "\n")
    print(json.dumps({k: out[k] for k in ("seconds", "inside_symmetric")}))
    print(json.dumps({k: general[k] for k in ("draws", "solved", "by_margin_decade")}))


if __name__ == "__main__":
    main()
