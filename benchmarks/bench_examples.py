"""Benchmark: growth, horizon profile and chained-form test of the gallery's examples.

Run by hand: ``python benchmarks/bench_examples.py [--repeat R] [--only KEY,...] [--json FILE]``.  The
examples are those of the gallery page (``verify/examples.py``), computed by the library calls the
commands make: ``growth`` (generic filtration), ``horizon`` (the profile to the example's ``nc_max``)
and ``chained`` (the verdict, without constructing a transformation).  Prints the median of R runs
(and min/max); a horizon profile whose first run takes longer than ``--slow`` seconds is run once
(its row says so).  The car's profile to Nc = 3 is checked against the 5-minute target of issue 11.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from liealg.chained_form import chained_form  # noqa: E402
from liealg.filtration import generic_filtration  # noqa: E402
from liealg.horizon_profile import ProfileSettings, horizon_profile  # noqa: E402
from verify.examples import EXAMPLES  # noqa: E402

#: The car's profile to Nc = 3 must finish within this many seconds (issue 11).
CAR_LIMIT_S = 300.0


def timed(func, repeat: int, slow: float | None = None):
    """``(result, times)``: ``repeat`` runs, or one when the first takes longer than ``slow`` seconds."""
    times, result = [], None
    for k in range(repeat):
        start = time.perf_counter()
        result = func()
        times.append(time.perf_counter() - start)
        if slow is not None and k == 0 and times[0] > slow:
            break
    return result, times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--slow", type=float, default=60.0,
                        help="a horizon profile slower than this (s) on its first run is run once (default 60)")
    parser.add_argument("--only", default=None, help="comma-separated example keys")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    chosen = [ex for ex in EXAMPLES if args.only is None or ex.key in args.only.split(",")]
    rows = []
    print(f"{'example':16s} {'n':>2} {'m':>2} {'growth':>16} {'growth ms':>10} {'chained ms':>11} "
          f"{'Nc':>3} {'horizon s':>10} {'min s':>8} {'max s':>8} {'runs':>5}")
    for ex in chosen:
        system, point = ex.system()
        filt, tg = timed(lambda: generic_filtration(system, seed=0), args.repeat)
        row = {"example": ex.key, "n": ex.dimension, "m": ex.inputs, "growth": list(filt.growth),
               "growth_ms": 1e3 * statistics.median(tg)}
        if ex.inputs == 2:
            rep, tc = timed(lambda: chained_form(system, seed=0, construct=False), args.repeat)
            row["chained"] = {True: "yes", False: "no", None: "undecided"}[rep.convertible]
            row["chained_ms"] = 1e3 * statistics.median(tc)
        else:
            row["chained"] = f"n/a ({ex.inputs} inputs)"
            row["chained_ms"] = None
        targets = ex.parsed_targets()
        prof, th = timed(lambda: horizon_profile(system, point, targets, nc_max=ex.nc_max,
                                                 settings=ProfileSettings(seed=0)), args.repeat, args.slow)
        row.update({"nc": prof.rows[-1].nc if prof.rows else 0, "flows": prof.flow_kind,
                    "horizon_median_s": statistics.median(th), "horizon_min_s": min(th), "horizon_max_s": max(th),
                    "horizon_runs": len(th), "all_targets_nc": prof.minimal_nc["all_targets"]})
        rows.append(row)
        chained_ms = f"{row['chained_ms']:11.1f}" if row["chained_ms"] is not None else f"{'n/a':>11}"
        print(f"{ex.key:16s} {ex.dimension:>2} {ex.inputs:>2} {str(tuple(filt.growth)):>16} {row['growth_ms']:10.1f} "
              f"{chained_ms} {row['nc']:>3} {row['horizon_median_s']:10.2f} {min(th):8.2f} {max(th):8.2f} "
              f"{len(th):>5}", flush=True)
    car = next((r for r in rows if r["example"] == "car"), None)
    if car is not None:
        verdict = "ok" if car["nc"] >= 3 and car["horizon_max_s"] < CAR_LIMIT_S else "OVER THE TARGET"
        print(f"\ncar (7), horizon profile to Nc = {car['nc']}: median {car['horizon_median_s']:.1f} s, "
              f"slowest {car['horizon_max_s']:.1f} s (target: under {CAR_LIMIT_S:.0f} s): {verdict}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"repeat": args.repeat, "slow_s": args.slow, "car_limit_s": CAR_LIMIT_S, "rows": rows}, fh,
                      indent=2)


if __name__ == "__main__":
    main()
