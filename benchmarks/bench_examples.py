"""Benchmark: growth, chained form (with the construction) and horizon profile of the gallery's examples.

Run by hand: ``python benchmarks/bench_examples.py [--repeat R] [--only KEY,...] [--before CHECKOUT]
[--cap SECONDS] [--json FILE]``.  The examples are those of the gallery page (``verify/examples.py``),
computed by the library calls the commands make: ``growth`` (the generic filtration), ``chained``
(the test with the construction of a transformation, as the gallery runs it) and ``horizon`` (the
profile to the example's ``nc_max``).  Each is timed in CPU seconds (``time.process_time``, which the
machine's load changes little) and wall seconds, median of R runs; a computation slower than
``--slow`` seconds on its first run is run once.

``--before CHECKOUT`` times the same calls with the code of another checkout (an older commit, say, in
a ``git worktree``), each in a subprocess killed after ``--cap`` seconds, in the same run: the "before"
of a change beside its "after".  A capped computation is reported as ``> cap``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from verify.examples import EXAMPLES  # noqa: E402

#: What one timed call does, run in this process (after) or in a subprocess on another checkout (before).
CHILD = r"""
import json, sys, time
import sympy as sp
tool, vars_, fields, nc_max, construct = json.loads(sys.argv[1])
try:  # the rooms of this code; a checkout from before them has flat modules (--before)
    from liealg.lie.fields import DriftlessSystem
    from liealg.lie.filtration import generic_filtration
    from liealg.chained_form import chained_form
    from liealg.profile.horizon import ProfileSettings, horizon_profile
except ImportError:
    from liealg.fields import DriftlessSystem
    from liealg.filtration import generic_filtration
    from liealg.chained_form import chained_form
    from liealg.horizon_profile import horizon_profile
    from liealg.profile_data import ProfileSettings
coords = tuple(sp.Symbol(v, real=True) for v in vars_.split(","))
local = {c.name: c for c in coords}
system = DriftlessSystem(coords, tuple(sp.Matrix([sp.sympify(e, locals=local) for e in f.split(",")]) for f in fields))
t0, w0 = time.process_time(), time.perf_counter()
if tool == "growth":
    r = generic_filtration(system, seed=0)
    out = {"growth": list(r.growth)}
elif tool == "chained":
    r = chained_form(system, seed=0, construct=construct)
    t = r.transform
    out = {"convertible": r.convertible, "transform": None if t is None else bool(t.exact)}
else:
    point = {c: sp.Integer(0) for c in coords}
    p = horizon_profile(system, point, [], nc_max=nc_max, settings=ProfileSettings(seed=0))
    out = {"nc": p.rows[-1].nc if p.rows else 0, "all_targets": p.minimal_nc["all_targets"]}
out.update(cpu=time.process_time() - t0, wall=time.perf_counter() - w0)
print("RESULT " + json.dumps(out))
"""


def run_child(checkout: Path, args: list, cap: float) -> dict:
    env = dict(os.environ, PYTHONPATH=str(checkout))
    start = time.perf_counter()
    try:
        proc = subprocess.run(
            [sys.executable, "-c", CHILD, json.dumps(args)],
            capture_output=True,
            text=True,
            timeout=cap,
            env=env,
            cwd=str(checkout),
        )
    except subprocess.TimeoutExpired:
        return {"capped": cap, "wall": time.perf_counter() - start}
    for line in proc.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    return {"error": (proc.stderr.strip().splitlines() or ["no output"])[-1][:200]}


def timed(checkout: Path, args: list, repeat: int, slow: float, cap: float) -> dict:
    runs = []
    for k in range(repeat):
        r = run_child(checkout, args, cap)
        runs.append(r)
        if "cpu" not in r or (k == 0 and r["wall"] > slow):
            break
    ok = [r for r in runs if "cpu" in r]
    if not ok:
        return runs[-1]
    out = dict(ok[-1])
    out["cpu"] = statistics.median(r["cpu"] for r in ok)
    out["wall"] = statistics.median(r["wall"] for r in ok)
    out["runs"] = len(ok)
    return out


def cell(r: dict | None) -> str:
    if r is None:
        return "-"
    if "capped" in r:
        return f"> {r['capped']:.0f} s"
    if "error" in r:
        return "error"
    return f"{r['cpu']:.2f} s"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument(
        "--slow",
        type=float,
        default=30.0,
        help="a computation slower than this (s) on its first run is run once (default 30)",
    )
    parser.add_argument("--cap", type=float, default=600.0, help="seconds before a run is stopped (default 600)")
    parser.add_argument("--only", default=None, help="comma-separated example keys")
    parser.add_argument("--tools", default="growth,chained,horizon")
    parser.add_argument("--before", default=None, help="a checkout of the code to compare with (same run)")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    chosen = [ex for ex in EXAMPLES if args.only is None or ex.key in args.only.split(",")]
    tools = args.tools.split(",")
    load = os.getloadavg()[0]
    print(f"load average at start: {load:.2f}; CPU seconds, median of {args.repeat}")
    rows = []
    for ex in chosen:
        for tool in tools:
            if tool == "chained" and ex.inputs != 2:
                continue
            call = [tool, ex.vars, list(ex.fields), ex.nc_max, ex.construct]
            after = timed(ROOT, call, args.repeat, args.slow, args.cap)
            before = timed(Path(args.before).resolve(), call, 1, args.slow, args.cap) if args.before else None
            ratio = before["cpu"] / after["cpu"] if before and "cpu" in before and after.get("cpu") else None
            row = {
                "example": ex.key,
                "n": ex.dimension,
                "m": ex.inputs,
                "tool": tool,
                "after": after,
                "before": before,
                "speedup_cpu": ratio,
            }
            rows.append(row)
            extra = {k: v for k, v in after.items() if k not in ("cpu", "wall", "runs")}
            print(
                f"{ex.key:16s} {tool:8s} after {cell(after):>10} (wall {after.get('wall', 0):7.2f} s)"
                + (f"  before {cell(before):>10}" if args.before else "")
                + (f"  x{ratio:.1f}" if ratio else "")
                + f"  {json.dumps(extra)}",
                flush=True,
            )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(
                {"repeat": args.repeat, "cap_s": args.cap, "before": args.before, "load_at_start": load, "rows": rows},
                fh,
                indent=2,
            )


if __name__ == "__main__":
    main()
