"""CPU time of the NMPC's default first step, for every simulation and Nc (issue 10: at most a second).

Run by hand, on an idle machine: ``python benchmarks/bench_first_step.py [--sims 1,2,3,4]
[--ncs 1,2,3,4,5,6,8,10] [--seeds S] [--repeat R] [--engines compiled,numpy] [--json FILE]``; recorded for
the docs with ``python docs/_measurements/record.py benchmarks/bench_first_step.py``.

``--engines`` times each first step on each engine of the chained NMPC side by side (``compiled``:
numba, :mod:`liealg.nmpc.compiled`; ``numpy``: the pure-numpy reference, the code before issue 22),
each run of one interleaved with the same run of the other; "speed-up" is the ratio of their
median CPU times.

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
    parser.add_argument(
        "--engines",
        default="compiled,numpy",
        help="engines timed side by side (default compiled,numpy; 'auto' alone: as installed)",
    )
    parser.add_argument("--json", default=None, help="write the table as JSON")
    args = parser.parse_args()
    import os

    from liealg.nmpc.engine import ENGINES, compiled_available

    engines = [e for e in args.engines.split(",") if e]
    if any(e not in ENGINES for e in engines):
        parser.error(f"--engines takes {', '.join(ENGINES)}, got {args.engines!r}")
    if not compiled_available():
        engines = [e for e in engines if e != "compiled"] or ["numpy"]
    ref = references()
    for e in engines:  # warm the imports and load the compiled code (state bounds included: simulation 3)
        first_search(PAPER_X0[3], np.zeros(5), paper_settings(3, Nc=3, engine=e), starts=1)
    print(
        f"default first step, seeds 0..{args.seeds - 1}, {args.repeat} runs each on the engines {', '.join(engines)} "
        f"(interleaved); CPU seconds; match := relative difference to the recorded reference <= {MATCH:g}; "
        f"load average at the start {os.getloadavg()[0]:.2f}"
    )
    head = f"{'sim':>3} {'Nc':>3} {'random':>6}"
    for e in engines:
        head += f" | {e:>8} {'match':>5} {'median s':>8} {'max s':>6} {'(wall)':>7}"
    print(head + (" | speed-up" if len(engines) == 2 else ""))
    rows = []
    for sim in args.sims:
        for nc in args.ncs:
            s0 = paper_settings(sim, Nc=nc)
            cpu = {e: [] for e in engines}
            wall = {e: [] for e in engines}
            ok = {e: [] for e in engines}
            r = ref.get((sim, nc))
            for seed in range(args.seeds):
                for run in range(args.repeat):
                    for e in engines:
                        s = paper_settings(sim, Nc=nc, seed=seed, engine=e)
                        t0, c0 = time.perf_counter(), time.process_time()
                        rep, _fs = first_search(PAPER_X0[sim], np.zeros(5), s)
                        cpu[e].append(time.process_time() - c0)
                        wall[e].append(time.perf_counter() - t0)
                        if run == 0:
                            ok[e].append(None if r is None else abs(rep.cost - r) <= MATCH * abs(r))
            first = engines[0]
            row = {
                "sim": sim,
                "nc": nc,
                "random_starts": s0.random_starts(),
                "matches": ok[first],
                "cpu_seconds_median": statistics.median(cpu[first]),
                "cpu_seconds_max": max(cpu[first]),
                "wall_seconds_median": statistics.median(wall[first]),
                "engine": first,
                "engines": {
                    e: {
                        "matches": ok[e],
                        "cpu_seconds_median": statistics.median(cpu[e]),
                        "cpu_seconds_max": max(cpu[e]),
                        "wall_seconds_median": statistics.median(wall[e]),
                    }
                    for e in engines
                },
            }
            if len(engines) == 2:
                row["speedup_cpu_median"] = row["engines"][engines[1]]["cpu_seconds_median"] / max(
                    row["engines"][engines[0]]["cpu_seconds_median"], 1e-9
                )
            rows.append(row)
            line = f"{sim:>3} {nc:>3} {row['random_starts']:>6}"
            for e in engines:
                d = row["engines"][e]
                shown = "?" if None in d["matches"] else f"{sum(d['matches'])}/{len(d['matches'])}"
                line += (
                    f" | {'':>8} {shown:>5} {d['cpu_seconds_median']:>8.3f} {d['cpu_seconds_max']:>6.3f} "
                    f"{d['wall_seconds_median']:>7.3f}"
                )
            if len(engines) == 2:
                line += f" | {row['speedup_cpu_median']:>7.1f}x"
            print(line, flush=True)
    for e in engines:
        worst = max(rows, key=lambda r: r["engines"][e]["cpu_seconds_max"])
        print(
            f"{e}: slowest first step {worst['engines'][e]['cpu_seconds_max']:.3f} CPU s (simulation {worst['sim']}, "
            f"Nc = {worst['nc']}); largest median {max(r['engines'][e]['cpu_seconds_median'] for r in rows):.3f} s; "
            f"every run matches: {all(all(r['engines'][e]['matches']) for r in rows)}"
        )
    if len(engines) == 2:
        sp = [r["speedup_cpu_median"] for r in rows]
        print(
            f"speed-up {engines[0]} over {engines[1]} (median CPU): smallest {min(sp):.1f}x, median "
            f"{statistics.median(sp):.1f}x"
        )
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"seeds": args.seeds, "repeat": args.repeat, "match_relative": MATCH, "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
