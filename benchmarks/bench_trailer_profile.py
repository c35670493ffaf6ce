"""Benchmark: the horizon profile of the unicycle with 1, 2 and 3 on-axle trailers (issue 18, point 6).

Run by hand: ``python benchmarks/bench_trailer_profile.py [--trailers 1,2,3] [--json FILE]``.  For each
system: the profile from the origin to ``Nc = n`` (the library call of ``verify horizon --vars``, with its
default settings and the 120 s budget of the command as deadline), its CPU time
(``time.process_time()``, less sensitive to a loaded machine) and wall time, the load average before
and after, and per row the rank and what became of each target (reached with the replayed residual,
or the search's end).  For two trailers the target (0, 1, 0, -1, -1) of the issue is added.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import sympy as sp  # noqa: E402

from liealg.models import trailers  # noqa: E402
from liealg.profile.horizon import ProfileSettings, horizon_profile  # noqa: E402

#: The default budget of ``verify horizon`` (seconds): the profile of 2 trailers to Nc = 5 must fit.
BUDGET_S = 120.0
#: The target of issue 18 for two trailers (reached at Nc = 3 by moves of size about 7).
ISSUE_TARGET = [0, 1, 0, -1, -1]


def _outcome(t) -> str:
    if t.reached:
        return f"reached ({t.strength}, residual {t.witness.get('residual', '-')})"
    if t.reached is False:
        return f"not reached ({t.certificate.get('kind')})"
    s = t.search or {}
    return f"undecided (search: {s.get('runs')} runs, {s.get('evaluations')} evaluations, ended: {s.get('stopped')})"


def run(N: int, budget: float, extra: list) -> dict:
    system = trailers(N)
    n = system.dimension
    point = {c: sp.Integer(0) for c in system.coords}
    load_before = os.getloadavg()
    cpu, wall = time.process_time(), time.perf_counter()
    prof = horizon_profile(system, point, extra, nc_max=n, settings=ProfileSettings(), deadline=wall + budget)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    rows = [
        {
            "nc": r.nc,
            "rank": r.jacobian_rank,
            "rank_kind": r.rank_kind,
            "seconds": round(r.seconds, 2),
            "targets": [_outcome(t) for t in r.targets],
        }
        for r in prof.rows
    ]
    return {
        "trailers": N,
        "n": n,
        "nc_max": n,
        "budget_s": budget,
        "cpu_s": round(cpu, 2),
        "wall_s": round(wall, 2),
        "load_before": [round(x, 2) for x in load_before],
        "load_after": [round(x, 2) for x in os.getloadavg()],
        "targets": prof.targets,
        "target_sources": prof.target_sources,
        "rows": rows,
        "minimal_nc": prof.minimal_nc,
        "notes": prof.notes,
        "within_budget": wall <= budget,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--trailers", default="1,2,3", help="comma-separated numbers of trailers (default 1,2,3)")
    parser.add_argument("--budget", type=float, default=BUDGET_S, help="deadline of each profile, seconds")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    results = []
    for N in (int(k) for k in args.trailers.split(",")):
        extra = [ISSUE_TARGET] if N == 2 else []
        budget = args.budget if N < 3 else max(args.budget, 600.0)
        res = run(N, budget, extra)
        results.append(res)
        print(
            f"\n== {N} trailer(s), n = {res['n']}, Nc = 1..{res['nc_max']}: CPU {res['cpu_s']:.1f} s, wall "
            f"{res['wall_s']:.1f} s (deadline {budget:.0f} s), load {res['load_before']} -> {res['load_after']}"
        )
        for k, (t, src) in enumerate(zip(res["targets"], res["target_sources"]), 1):
            print(f"   target {k}: ({', '.join(t)})  [{src.get('bracket', 'given')}]")
        for r in res["rows"]:
            print(
                f"   Nc = {r['nc']}: rank {r['rank']} ({r['rank_kind']}), {r['seconds']:.2f} s; "
                + "; ".join(r["targets"])
            )
        for note in res["notes"]:
            print(f"   note: {note}")
        sys.stdout.flush()
    if args.json:
        summary = [
            {
                "trailers": r["trailers"],
                "n": r["n"],
                "nc_max": r["nc_max"],
                "cpu_s": r["cpu_s"],
                "wall_s": r["wall_s"],
                "load_1min": r["load_before"][0],
                "within_budget": r["within_budget"],
                "all_targets_nc_numerical": r["minimal_nc"]["all_targets_numerical"],
            }
            for r in results
        ]
        with open(args.json, "w") as fh:
            json.dump({"budget_s": args.budget, "rows": summary, "profiles": results}, fh, indent=2)


if __name__ == "__main__":
    main()
