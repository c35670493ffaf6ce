"""How many starts the NMPC's first-step search needs to find the best first plan (issue 10, point 6).

Run by hand: ``python benchmarks/bench_first_search.py [--sims 1,2,3,4] [--ncs 1,2,3,4,5,6,8,10]
[--ref-starts M] [--ref-seeds R] [--ladder 8,16,32,64] [--seeds S] [--json FILE]``; recorded for the
docs with ``python docs/_measurements/record.py benchmarks/bench_first_search.py``.

# ---- the reference ---------------------------------------------------------------------------
For every simulation of Section V and control horizon Nc, a wide search: ``R`` seeds (100, 101,
...) of :func:`liealg.nmpc.first_search` with ``M`` random starts each, 40 exploring
Levenberg-Marquardt iterations per start, the 10 lowest refined to convergence, and as further
starts the reference plans of every smaller Nc padded with their last move (a plan of Nc - 1
moves, padded, has the same cost in the Nc problem, so the reference cost never increases with
Nc).  The reference best cost is the lowest cost over those seeds.

# ---- the old default ------------------------------------------------------------------------
The first step as it was before this issue: :func:`liealg.nmpc.solve` from the zero plan plus 4
uniform random plans in ``[-u_max, u_max]`` (``[-1.5, 1.5]`` without bounds), 15 exploring
iterations each, the lowest refined (seeds 0..S-1).

# ---- the ladder -----------------------------------------------------------------------------
The new first-step search (:func:`liealg.nmpc.first_search`, defaults of
:class:`liealg.nmpc.NMPCSettings` apart from the number of starts) with K random starts, K on
the ladder, seeds 0..S-1: its best cost, whether it matches the reference (relative 1e-8), the
number of distinct minima it refined, and its wall and CPU seconds (the machine is shared: CPU
time is what one first step costs on an idle core; wall time is printed beside it).  "needed" is
the smallest K of the ladder that matches the reference on every seed.

# ---- the default ----------------------------------------------------------------------------
The first-step search with the settings' defaults (random starts by
:meth:`liealg.nmpc.NMPCSettings.random_starts`: 24 while Nc < n + 3, 8 from Nc = n + 3 = 8 on,
where the exact-steering starts of every length are there), seeds 0..S-1: whether it matches the
reference on every seed, and its CPU seconds (median and largest: the first step must take at most
a second).
"""

from __future__ import annotations

# ---- imports ----------------------------------------------------------------------------------
import argparse
import json
import statistics
import time

import numpy as np

from liealg.nmpc import PAPER_X0, first_search, paper_settings, solve  # pip install -e .

MATCH = 1e-8


def _ints(text: str) -> tuple:
    return tuple(int(t) for t in text.split(",") if t.strip())


# ---- the three searches -----------------------------------------------------------------------
def reference(sim: int, ncs, starts: int, seeds: int) -> dict:
    """Reference best first-step cost per Nc (wide search with continuation from the smaller Nc)."""
    out, plans = {}, []
    for nc in ncs:
        s = paper_settings(sim, Nc=nc)
        runs = []
        for r in range(seeds):
            t0, c0 = time.perf_counter(), time.process_time()
            rep, fs = first_search(
                PAPER_X0[sim],
                np.zeros(5),
                s,
                starts=starts,
                explore=40,
                refine=10,
                seed=100 + r,
                continuation=False,
                extra=plans,
            )
            runs.append((rep, fs, time.perf_counter() - t0, time.process_time() - c0))
        best = min(runs, key=lambda run: run[0].cost)
        plans.append(best[0].u.copy())
        out[nc] = {
            "best_cost": best[0].cost,
            "feasible": bool(best[0].violation <= 1e-6),
            "costs_by_seed": [run[0].cost for run in runs],
            "distinct_minima": max(run[1].distinct_minima for run in runs),
            "starts_per_seed": best[1].starts,
            "cpu_seconds_per_seed": statistics.median(run[3] for run in runs),
        }
    return out


def old_default(sim: int, nc: int, seed: int) -> tuple:
    """Cost and seconds of the first step as before issue 10 (zero plan + 4 random, the lowest refined)."""
    s = paper_settings(sim, Nc=nc)
    rng = np.random.default_rng(seed)
    lim = np.array(s.u_max, dtype=float) if s.u_max is not None else np.array([1.5, 1.5])
    starts = [rng.uniform(-1, 1, size=(nc, 2)) * lim for _ in range(4)]
    c0 = time.process_time()
    rep = solve(PAPER_X0[sim], np.zeros(5), s, starts=starts)
    return rep.cost, time.process_time() - c0


def new_default(sim: int, nc: int, starts: int | None, seed: int) -> tuple:
    """(cost, distinct minima, wall seconds, CPU seconds) of the new search with ``starts`` random starts
    (``None``: the settings' default)."""
    s = paper_settings(sim, Nc=nc, seed=seed)
    t0, c0 = time.perf_counter(), time.process_time()
    rep, fs = first_search(PAPER_X0[sim], np.zeros(5), s, starts=starts)
    return rep.cost, fs.distinct_minima, time.perf_counter() - t0, time.process_time() - c0


def _rel(c: float, ref: float) -> float:
    return (c - ref) / abs(ref)


# ---- main -------------------------------------------------------------------------------------
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sims", type=_ints, default=(1, 2, 3, 4))
    parser.add_argument("--ncs", type=_ints, default=(1, 2, 3, 4, 5, 6, 8, 10))
    parser.add_argument("--ref-starts", type=int, default=200, help="random starts per reference seed (default 200)")
    parser.add_argument("--ref-seeds", type=int, default=2, help="reference seeds (default 2)")
    parser.add_argument("--ladder", type=_ints, default=(4, 8, 16, 32, 64), help="numbers of starts tried")
    parser.add_argument("--seeds", type=int, default=5, help="seeds of the old default and of the ladder (default 5)")
    parser.add_argument("--json", default=None, help="write the table as JSON")
    args = parser.parse_args()
    paper_settings(1)  # warm the imports
    first_search(PAPER_X0[1], np.zeros(5), paper_settings(1, Nc=2), starts=1)

    rows = []
    print(
        f"reference: {args.ref_seeds} seeds x {args.ref_starts} starts (40 exploring iterations, 10 refined, "
        f"continuation from the smaller Nc); match := relative difference <= {MATCH:g}; ladder {args.ladder}, "
        f"seeds 0..{args.seeds - 1}; seconds = median CPU seconds of one first step (wall in brackets)"
    )
    print(
        f"{'sim':>3} {'Nc':>3} {'reference':>14} {'old worst':>14} {'old x ref':>9} {'old ok':>6} "
        f"{'needed':>6} {'new worst':>14} {'minima':>6} {'cpu s':>6} {'(wall)':>7} "
        f"{'default':>7} {'ok':>5} {'cpu s':>6} {'max':>6}"
    )
    for sim in args.sims:
        ref = reference(sim, args.ncs, args.ref_starts, args.ref_seeds)
        for nc in args.ncs:
            r = ref[nc]["best_cost"]
            old = [old_default(sim, nc, seed) for seed in range(args.seeds)]
            old_costs = [c for c, _ in old]
            ladder = {}
            for k in args.ladder:
                runs = [new_default(sim, nc, k, seed) for seed in range(args.seeds)]
                ladder[k] = {
                    "costs": [run[0] for run in runs],
                    "matches": [abs(_rel(run[0], r)) <= MATCH for run in runs],
                    "worst_relative": max(_rel(run[0], r) for run in runs),
                    "distinct_minima": [run[1] for run in runs],
                    "wall_seconds_median": statistics.median(run[2] for run in runs),
                    "cpu_seconds_median": statistics.median(run[3] for run in runs),
                    "cpu_seconds_max": max(run[3] for run in runs),
                }
            needed = next((k for k in args.ladder if all(ladder[k]["matches"])), None)
            runs = [new_default(sim, nc, None, seed) for seed in range(args.seeds)]
            default = {
                "random_starts": paper_settings(sim, Nc=nc).random_starts(),
                "costs": [run[0] for run in runs],
                "matches": [abs(_rel(run[0], r)) <= MATCH for run in runs],
                "cpu_seconds_median": statistics.median(run[3] for run in runs),
                "cpu_seconds_max": max(run[3] for run in runs),
                "wall_seconds_median": statistics.median(run[2] for run in runs),
            }
            row = {
                "sim": sim,
                "nc": nc,
                "reference": ref[nc],
                "old_default": {
                    "costs": old_costs,
                    "worst_over_reference": max(old_costs) / r,
                    "matches": [abs(_rel(c, r)) <= MATCH for c in old_costs],
                    "cpu_seconds_median": statistics.median(t for _, t in old),
                },
                "ladder": {str(k): v for k, v in ladder.items()},
                "needed": needed,
                "default": default,
            }
            rows.append(row)
            shown = ladder[needed] if needed is not None else ladder[args.ladder[-1]]
            print(
                f"{sim:>3} {nc:>3} {r:>14.8g} {max(old_costs):>14.8g} {max(old_costs) / r:>9.3f} "
                f"{sum(row['old_default']['matches']):>4}/{args.seeds} {str(needed):>6} "
                f"{max(shown['costs']):>14.8g} {max(shown['distinct_minima']):>6} "
                f"{shown['cpu_seconds_median']:>6.3f} {shown['wall_seconds_median']:>7.3f} "
                f"{default['random_starts']:>7} {sum(default['matches']):>3}/{args.seeds} "
                f"{default['cpu_seconds_median']:>6.3f} {default['cpu_seconds_max']:>6.3f}",
                flush=True,
            )
    needed_all = [row["needed"] for row in rows]
    overall = None if None in needed_all else max(needed_all)
    print(f"starts needed on every pair and seed: {overall}")
    default_ok = all(all(row["default"]["matches"]) for row in rows)
    slowest = max(row["default"]["cpu_seconds_max"] for row in rows)
    print(
        f"default search matches the reference on every pair and seed: {default_ok}; "
        f"slowest default first step: {slowest:.3f} CPU s"
    )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(
                {
                    "match_relative": MATCH,
                    "ref_starts": args.ref_starts,
                    "ref_seeds": args.ref_seeds,
                    "ladder": list(args.ladder),
                    "seeds": args.seeds,
                    "rows": rows,
                    "starts_needed_everywhere": overall,
                    "default_matches_everywhere": default_ok,
                    "default_cpu_seconds_max": slowest,
                },
                fh,
                indent=1,
            )


if __name__ == "__main__":
    main()
