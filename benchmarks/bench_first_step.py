"""CPU time of the NMPC's default first step, for every simulation and Nc (issue 10: at most a second).

Run by hand, on an idle machine: ``python benchmarks/bench_first_step.py [--sims 1,2,3,4]
[--ncs 1,2,3,4,5,6,8,10] [--seeds S] [--repeat R] [--json FILE]``; recorded for the docs with
``python docs/_measurements/record.py benchmarks/bench_first_step.py``.

For each simulation of Section V and control horizon Nc, the first-step search of
:func:`liealg.nmpc.first_search` with the settings' defaults (random plans by
:meth:`liealg.nmpc.NMPCSettings.random_starts`), seeds 0..S-1, each run R times: the median and the
largest CPU seconds of one first step (CPU time: what one step costs on an idle core; the machine
has 2 cores and may be shared), and whether its cost matches the reference best cost recorded by
``benchmarks/bench_first_search.py`` (a 400-start search, docs/_measurements/bench_first_search.json;
relative 1e-8).  This is the quick re-measurement of the default's time: the reliability study with
its reference and ladder is bench_first_search.py (25 minutes).
"""
from __future__ import annotations

# ---- imports ----------------------------------------------------------------------------------
import argparse
import json
import pathlib
import statistics
import time

import numpy as np

from liealg.nmpc import PAPER_X0, first_search, paper_settings  # pip install -e .

RECORD = pathlib.Path(__file__).resolve().parent.parent / "docs" / "_measurements" / "bench_first_search.json"
MATCH = 1e-8


def _ints(text: str) -> tuple:
    return tuple(int(t) for t in text.split(",") if t.strip())


def references() -> dict:
    """``{(sim, nc): best cost}`` from the recorded reliability study."""
    rows = json.loads(RECORD.read_text())["data"]["rows"]
    return {(r["sim"], r["nc"]): r["reference"]["best_cost"] for r in rows}


# ---- main -------------------------------------------------------------------------------------
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sims", type=_ints, default=(1, 2, 3, 4))
    parser.add_argument("--ncs", type=_ints, default=(1, 2, 3, 4, 5, 6, 8, 10))
    parser.add_argument("--seeds", type=int, default=5, help="seeds 0..S-1 (default 5)")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each (sim, Nc, seed) (default 3)")
    parser.add_argument("--json", default=None, help="write the table as JSON")
    args = parser.parse_args()
    ref = references()
    first_search(PAPER_X0[1], np.zeros(5), paper_settings(1, Nc=2), starts=1)   # warm the imports
    print(f"default first step, seeds 0..{args.seeds - 1}, {args.repeat} runs each; CPU seconds; "
          f"match := relative difference to the recorded reference <= {MATCH:g}")
    print(f"{'sim':>3} {'Nc':>3} {'random':>6} {'match':>5} {'median s':>8} {'max s':>6} {'(wall)':>7}")
    rows = []
    for sim in args.sims:
        for nc in args.ncs:
            s0 = paper_settings(sim, Nc=nc)
            cpu, wall, ok = [], [], []
            for seed in range(args.seeds):
                s = paper_settings(sim, Nc=nc, seed=seed)
                for _ in range(args.repeat):
                    t0, c0 = time.perf_counter(), time.process_time()
                    rep, _fs = first_search(PAPER_X0[sim], np.zeros(5), s)
                    cpu.append(time.process_time() - c0)
                    wall.append(time.perf_counter() - t0)
                r = ref.get((sim, nc))
                ok.append(None if r is None else abs(rep.cost - r) <= MATCH * abs(r))
            row = {"sim": sim, "nc": nc, "random_starts": s0.random_starts(), "matches": ok,
                   "cpu_seconds_median": statistics.median(cpu), "cpu_seconds_max": max(cpu),
                   "wall_seconds_median": statistics.median(wall)}
            rows.append(row)
            shown = "?" if None in ok else f"{sum(ok)}/{len(ok)}"
            print(f"{sim:>3} {nc:>3} {row['random_starts']:>6} {shown:>5} {row['cpu_seconds_median']:>8.3f} "
                  f"{row['cpu_seconds_max']:>6.3f} {row['wall_seconds_median']:>7.3f}", flush=True)
    worst = max(rows, key=lambda r: r["cpu_seconds_max"])
    print(f"slowest first step: {worst['cpu_seconds_max']:.3f} CPU s (simulation {worst['sim']}, Nc = {worst['nc']}); "
          f"largest median: {max(r['cpu_seconds_median'] for r in rows):.3f} s")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"seeds": args.seeds, "repeat": args.repeat, "match_relative": MATCH, "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
