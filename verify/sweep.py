"""Sweep many independent NMPC closed loops over initial states x Nc (x alpha, x bounds), on Dask.

Examples: ``python -m verify sweep --sim 1 --nc 3,5 --x0-random 6 --seed 0 --steps 12 --json s.json``
(an embedded Dask ``LocalCluster``, one worker process per core), ``... --workers 2``, ``...
--scheduler tcp://127.0.0.1:8786`` (an existing cluster), ``... --engine serial`` (in this process).

The initial states: ``--x0 "0,0,0,0,1;0.2,-0.6,0.25,-0.3,0.5"`` (explicit, ``;`` between states),
``--x0-random N`` (uniform in ``[-R, R]^n``, ``R = --x0-scale``, default 1, seeded by ``--seed``) and
``--x0-grid "x4=-1:1:5,x5=-1:1:5"`` (a grid over one or two coordinates, the others from ``--x0-base``,
default 0); with none of them, the simulation's own initial state.  The rows do not depend on the
engine or the number of workers: each job's multistart is seeded by a hash of ``--seed`` and the
job's coordinates (:func:`liealg.sweep.job_seed`).  Timing is reported beside the rows, not in them.
``--json FILE``: ``{"engine", "workers", "scheduler", "sim", "steps", "seed", "reach", "grid", "jobs",
"seconds", "loops_per_second", "rows": [{"index", "state", "x0", "nc", "alpha", "u_max", "x_max",
"residual", "final_residual", "steps_to_reach", "max_violation", "failures", "first_cost", ...}],
"timing": [...]}``; with pandas and pyarrow, the rows also as Parquet (FILE.parquet or ``--parquet``).
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import threading
import time

from .errors import UsageError
from .paths import check_output

#: Planning estimate of the seconds of one closed-loop step (median solve plus the first step's
#: multistart, measured on the 2-core machine of the benchmarks), without and with state bounds.
STEP_SECONDS = {False: 0.05, True: 0.2}


# ---- parsing: strict lists of numbers ----------------------------------------------------------
def _items(text: str, flag: str) -> list:
    parts = [p.strip() for p in text.split(",")]
    if not text.strip() or any(not p for p in parts):
        raise argparse.ArgumentTypeError(f"{flag}: expected a comma-separated list, got {text!r}")
    if len(set(parts)) != len(parts):
        raise argparse.ArgumentTypeError(f"{flag}: repeated value in {text!r}")
    return parts


def _finite(text: str, flag: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{flag}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{flag}: {text!r} is not a finite number")
    return value


def int_list(flag: str, minimum: int):
    def parse(text: str) -> tuple:
        values = []
        for p in _items(text, flag):
            try:
                v = int(p)
            except ValueError:
                raise argparse.ArgumentTypeError(f"{flag}: {p!r} is not an integer") from None
            if v < minimum:
                raise argparse.ArgumentTypeError(f"{flag}: values must be >= {minimum}, got {v}")
            values.append(v)
        return tuple(values)
    return parse


def float_list(flag: str, minimum: float, strict: bool, none: bool = False):
    """Comma-separated finite numbers ``>= minimum`` (``> minimum`` when ``strict``); ``none`` allows
    the word ``none`` (no bound)."""

    def parse(text: str) -> tuple:
        values = []
        for p in _items(text, flag):
            if none and p.lower() == "none":
                values.append(None)
                continue
            v = _finite(p, flag)
            if v < minimum or (strict and v == minimum):
                raise argparse.ArgumentTypeError(f"{flag}: values must be {'>' if strict else '>='} {minimum:g}, got {p}")
            values.append(v)
        return tuple(values)
    return parse


def positive_float(flag: str):
    def parse(text: str) -> float:
        v = _finite(text, flag)
        if not v > 0:
            raise argparse.ArgumentTypeError(f"{flag} must be positive, got {text}")
        return v
    return parse


def _states(text: str, flag: str) -> tuple:
    states = []
    for chunk in text.split(";"):
        parts = [p.strip() for p in chunk.split(",")]
        if not chunk.strip() or any(not p for p in parts):
            raise argparse.ArgumentTypeError(f"{flag}: expected numbers separated by ',' (states by ';'), got {text!r}")
        states.append(tuple(_finite(p, flag) for p in parts))
    return tuple(states)


def _grid(text: str) -> dict:
    """``"x4=-1:1:5,x5=-1:1:5"`` -> ``{3: (-1, -0.5, 0, 0.5, 1), 4: (...)}`` (1-based names, like the paper)."""
    axes = {}
    for item in (p.strip() for p in text.split(",")):
        try:
            name, spec = item.split("=")
            lo, hi, count = spec.split(":")
        except ValueError:
            raise argparse.ArgumentTypeError(f"--x0-grid: expected xI=LO:HI:COUNT[,xJ=LO:HI:COUNT], got {item!r}") from None
        name = name.strip()
        if not (name.startswith("x") and name[1:].isdigit() and int(name[1:]) >= 1):
            raise argparse.ArgumentTypeError(f"--x0-grid: {name!r} is not a coordinate name x1, x2, ...")
        lo, hi = _finite(lo, "--x0-grid"), _finite(hi, "--x0-grid")
        try:
            count = int(count)
        except ValueError:
            raise argparse.ArgumentTypeError(f"--x0-grid: the count {count!r} is not an integer") from None
        if count < 1 or (count > 1 and not lo < hi):
            raise argparse.ArgumentTypeError(f"--x0-grid: {item!r} needs LO < HI and COUNT >= 1")
        index = int(name[1:]) - 1
        if index in axes:
            raise argparse.ArgumentTypeError(f"--x0-grid: {name} given twice")
        axes[index] = tuple(lo + (hi - lo) * i / (count - 1) for i in range(count)) if count > 1 else (lo,)
    if len(axes) > 2:
        raise argparse.ArgumentTypeError("--x0-grid: at most two coordinates")
    return axes


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from .cli import positive_int

    parser.add_argument("--sim", type=int, choices=(1, 2, 3, 4), required=True, help="simulation of Section V (1..4)")
    parser.add_argument("--n", type=positive_int(2, "--n"), default=5, help="dimension of the chained system (default 5)")
    parser.add_argument("--nc", type=int_list("--nc", 1), default=None, help="control horizons, e.g. 3,5 (default 5)")
    parser.add_argument("--np", dest="np_", metavar="NP", type=positive_int(1, "--np"), default=None, help="prediction horizon Np (default 10)")
    parser.add_argument("--alpha", type=float_list("--alpha", 1.0, strict=False), default=None,
                        help="weight growths alpha >= 1 of eq. (14), e.g. 2,5 (default the simulation's)")
    parser.add_argument("--umax", type=float_list("--umax", 0.0, strict=True, none=True), default=None,
                        help="bounds on |v| and |w|, e.g. 1,2,none (default the simulation's)")
    parser.add_argument("--xmax", type=float_list("--xmax", 0.0, strict=True, none=True), default=None,
                        help="bounds on every |x_i|, e.g. 4,none (default the simulation's)")
    parser.add_argument("--x0", type=lambda t: _states(t, "--x0"), default=None, metavar="STATES",
                        help="explicit initial states: numbers separated by ',', states by ';'")
    parser.add_argument("--x0-random", type=positive_int(1, "--x0-random"), default=None, metavar="N",
                        help="N initial states uniform in [-R, R]^n (R = --x0-scale), seeded by --seed")
    parser.add_argument("--x0-scale", type=positive_float("--x0-scale"), default=1.0, metavar="R",
                        help="half-width of the box of the random states (default 1)")
    parser.add_argument("--x0-grid", type=_grid, default=None, metavar="SPEC",
                        help="grid over one or two coordinates: xI=LO:HI:COUNT[,xJ=LO:HI:COUNT]")
    parser.add_argument("--x0-base", type=lambda t: _states(t, "--x0-base"), default=None, metavar="STATE",
                        help="the other coordinates of the grid's states (default 0)")
    parser.add_argument("--steps", type=positive_int(1, "--steps"), default=20, help="sampling periods per closed loop (default 20)")
    parser.add_argument("--reach", type=positive_float("--reach"), default=1e-3,
                        help="residual threshold of steps_to_reach (default 1e-3)")
    parser.add_argument("--multistart", type=positive_int(0, "--multistart"), default=4,
                        help="random first-step plans per closed loop (default 4)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random states and of every job's multistart (default 0)")
    parser.add_argument("--engine", choices=("dask", "serial"), default="dask",
                        help="dask (default: an embedded LocalCluster, or --scheduler) or serial (this process)")
    parser.add_argument("--workers", type=positive_int(1, "--workers"), default=None,
                        help="worker processes of the embedded LocalCluster (default one per core)")
    parser.add_argument("--batch", type=positive_int(1, "--batch"), default=1, metavar="B",
                        help="closed loops per Dask task (default 1; raise it when loops are short and workers many)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="address of an existing Dask scheduler, e.g. tcp://127.0.0.1:8786")
    parser.add_argument("--connect-timeout", type=positive_float("--connect-timeout"), default=10.0, metavar="SECONDS",
                        help="how long to try to reach --scheduler (default 10)")
    parser.add_argument("--budget", type=positive_float("--budget"), default=600.0,
                        help="seconds the sweep may plan to take (default 600)")
    parser.add_argument("--json", metavar="FILE", default=None, help="write the table as JSON (- for stdout)")
    parser.add_argument("--parquet", metavar="FILE", default=None,
                        help="write the rows as Parquet (default FILE.parquet beside --json FILE; needs pandas and pyarrow)")
    parser.add_argument("--plot", metavar="FILE.png", default=None, help="draw steps to reach by initial state and Nc")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar on stderr")


# ---- the plan ---------------------------------------------------------------------------------
def plan(args) -> tuple:
    """``(states, state_source, jobs)`` from the arguments, every setting checked (UsageError)."""
    from liealg.nmpc import PAPER_X0
    from liealg.sweep import grid_states, make_jobs, random_states

    n = args.n
    states, source = [], {}
    if args.x0 is not None:
        bad = [s for s in args.x0 if len(s) != n]
        if bad:
            raise UsageError(f"--x0: a state has {len(bad[0])} numbers but n = {n}")
        states += list(args.x0)
        source["explicit"] = len(args.x0)
    if args.x0_base is not None and args.x0_grid is None:
        raise UsageError("--x0-base is the rest of the --x0-grid states: give --x0-grid too")
    if args.x0_grid is not None:
        if any(k >= n for k in args.x0_grid):
            raise UsageError(f"--x0-grid: coordinate x{max(args.x0_grid) + 1} does not exist for n = {n}")
        base = args.x0_base[0] if args.x0_base is not None else None
        if args.x0_base is not None and (len(args.x0_base) != 1 or len(base) != n):
            raise UsageError(f"--x0-base: give one state of {n} numbers")
        grid = grid_states(n, args.x0_grid, base)
        source["grid"] = {"axes": {f"x{k + 1}": list(v) for k, v in args.x0_grid.items()},
                          "base": list(base) if base is not None else [0.0] * n, "first": len(states), "count": len(grid)}
        states += grid
    if args.x0_random is not None:
        states += random_states(args.x0_random, n, args.seed, args.x0_scale)
        source["random"] = {"count": args.x0_random, "seed": args.seed, "distribution": "uniform",
                            "box": [-args.x0_scale, args.x0_scale]}
    if not states:
        if n != 5:
            raise UsageError(f"--n {n}: give initial states (--x0, --x0-random or --x0-grid); the paper's are for n = 5")
        states = [PAPER_X0[args.sim]]
        source["paper"] = 1
    seen = set()
    for s in states:
        if s in seen:
            raise UsageError(f"initial state {s} appears twice")
        seen.add(s)
    if args.engine == "serial" and (args.workers is not None or args.scheduler is not None):
        raise UsageError("--engine serial runs in this process: --workers and --scheduler are for --engine dask")
    if args.workers is not None and args.scheduler is not None:
        raise UsageError("--workers sizes the embedded cluster; an existing one (--scheduler) has its own workers")
    np_ = args.np_ if args.np_ is not None else 10
    if args.nc is not None and max(args.nc) > np_:
        raise UsageError(f"--nc: Nc = {max(args.nc)} exceeds the prediction horizon Np = {np_}")
    try:
        jobs = make_jobs(args.sim, states, nc=args.nc or (5,), alpha=args.alpha, u_max=args.umax, x_max=args.xmax,
                         steps=args.steps, seed=args.seed, multistart=args.multistart, np_=args.np_, reach=args.reach,
                         n=n)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    return states, source, jobs


def _state_count(args) -> int:
    states = (len(args.x0) if args.x0 else 0) + (args.x0_random or 0)
    if args.x0_grid:
        states += math.prod(len(v) for v in args.x0_grid.values())
    return max(states, 1)


def expected_jobs(args) -> int:
    """The number of closed loops the arguments ask for (before building any of them)."""
    axes = [args.nc, args.alpha, args.umax, args.xmax]
    return _state_count(args) * math.prod(len(a) if a else 1 for a in axes)


def estimate_seconds(args, workers: int) -> float:
    """Planned wall time on idle cores: ``steps`` x :data:`STEP_SECONDS` per closed loop, times
    ``max(1, Nc / 5)`` (a longer plan costs more per solve), spread over ``workers``.  An order of
    magnitude: a loaded machine, or a first step whose multistart meets the state bounds, takes longer."""
    bounded = args.sim >= 3 if args.xmax is None else any(x is not None for x in args.xmax)
    per_nc = sum(max(1.0, nc / 5) for nc in (args.nc or (5,)))
    others = math.prod(len(a) if a else 1 for a in (args.alpha, args.umax, args.xmax))
    return _state_count(args) * others * per_nc * args.steps * STEP_SECONDS[bounded] / max(workers, 1)


# ---- progress ---------------------------------------------------------------------------------
class Progress:
    """A progress bar on stderr (redrawn in place on a terminal, a line per tenth otherwise)."""

    def __init__(self, total: int, quiet: bool, label: str):
        self.total, self.quiet, self.label, self.done = total, quiet, label, 0
        self.start = time.perf_counter()
        self.tty = sys.stderr.isatty()
        self._shown = -1

    def step(self, k: int = 1) -> None:
        self.done += k
        if self.quiet:
            return
        tenth = 10 * self.done // max(self.total, 1)
        if not self.tty and tenth == self._shown and self.done < self.total:
            return
        self._shown = tenth
        width = 30
        fill = width * self.done // max(self.total, 1)
        bar = "#" * fill + "." * (width - fill)
        text = f"[{bar}] {self.done}/{self.total} closed loops, {time.perf_counter() - self.start:.1f} s ({self.label})"
        print(("\r" + text) if self.tty else text, end="" if self.tty else "\n", file=sys.stderr, flush=True)

    def close(self) -> None:
        if not self.quiet and self.tty:
            print(file=sys.stderr, flush=True)


# ---- the engines ------------------------------------------------------------------------------
def code_fingerprint() -> dict:
    """Where ``liealg`` is imported from and a hash of the code a job runs (``liealg/*.py`` and this
    file), to check that the workers run the client's code; importing it warms a worker up."""
    import hashlib
    from pathlib import Path

    import liealg
    import liealg.sweep  # noqa: F401  (the engine, imported once per worker before the timing)

    root = Path(liealg.__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(root.glob("*.py")) + [Path(__file__).resolve()]:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return {"liealg": str(root), "sha256": digest.hexdigest()[:16]}


def warm_up() -> float:
    """Run one tiny closed loop (the engine's lazy imports and first-call costs, about 1.5 s on a
    fresh process), so that the sweep's time counts closed loops, not start-up; returns its seconds."""
    from liealg.sweep import make_jobs, run_job

    start = time.perf_counter()
    run_job(make_jobs(1, [(0.0, 0.0, 0.0, 0.0, 1.0)], nc=(2,), steps=1, multistart=1)[0])
    return time.perf_counter() - start


def run_serial(jobs: list, progress: Progress) -> list:
    from liealg.sweep import run_job

    results = []
    for job in jobs:
        results.append(run_job(job) + ("serial",))
        progress.step()
    return results


def check_workers(client, mine: dict) -> None:
    """Refuse workers that import another ``liealg`` than this process (e.g. an installed copy)."""
    hint = f"start the workers with PYTHONPATH={os.path.dirname(mine['liealg'])} (or install this checkout)"
    try:
        theirs = client.run(code_fingerprint)
    except Exception as exc:  # the workers cannot even import verify.sweep
        raise UsageError(f"the workers cannot run this code ({type(exc).__name__}: {exc}): {hint}") from None
    other = {addr: fp for addr, fp in theirs.items() if fp["sha256"] != mine["sha256"]}
    if other:
        addr, fp = sorted(other.items())[0]
        raise UsageError(f"worker {addr} runs other code ({fp['liealg']}, not {mine['liealg']}): {hint}")


_ONE_AT_A_TIME = threading.Lock()


def run_job_on_worker(job: dict) -> tuple:
    """Run one job on a Dask worker, one at a time per process: the NMPC keeps per-process work buffers
    (:mod:`liealg.nmpc` is not thread-safe), so a worker with several threads must not run two at once."""
    from distributed import get_worker

    from liealg.sweep import run_job

    with _ONE_AT_A_TIME:
        return run_job(job) + (get_worker().address,)


def run_batch_on_worker(batch: list) -> list:
    """Several jobs in one task (``--batch``): the scheduler's cost per task is paid once for all."""
    return [run_job_on_worker(job) for job in batch]


def run_dask(jobs: list, progress: Progress, client, batch: int = 1) -> list:
    """Submit the jobs (``batch`` per task), collect the results as they complete."""
    from dask.base import tokenize
    from distributed import as_completed

    batches = [jobs[i:i + batch] for i in range(0, len(jobs), batch)]
    futures = client.map(run_batch_on_worker, batches, key=[f"sweep-{b[0]['index']}-{tokenize(b)}" for b in batches])
    results = []
    for future in as_completed(futures):
        done = future.result()
        results += done
        progress.step(len(done))
    return results


class _Cluster:
    """A Dask client on an embedded LocalCluster (processes, one thread each, loopback) or on ``address``."""

    def __init__(self, workers: int | None, address: str | None, timeout: float = 10.0):
        self.workers, self.address, self.timeout = workers, address, timeout
        self.cluster = self.client = None

    def __enter__(self):
        import logging

        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:
            raise UsageError(f"--engine dask needs dask.distributed (pip install 'chained-nmpc[sweep]'): {exc}") from None
        if self.address is not None:
            try:
                self.client = Client(self.address, timeout=f"{self.timeout}s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise UsageError(f"--scheduler {self.address}: cannot connect ({type(exc).__name__}: {exc})") from None
            return self.client
        # Worker processes are spawned with this process's sys.path, so they import the same code
        # (checked anyway: check_workers).
        self.cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                                    dashboard_address=None, silence_logs=logging.ERROR)
        self.client = Client(self.cluster)
        return self.client

    def __exit__(self, *exc):
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        return False


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


# ---- the command ------------------------------------------------------------------------------
def sweep(args) -> dict:
    """Run the sweep; return the JSON table (``engine``, ``workers``, ``rows``, ...)."""
    if args.engine == "serial" or args.scheduler is None:      # refuse before building the jobs
        _guard(args, 1 if args.engine == "serial" else (args.workers or default_workers()))
    states, source, jobs = plan(args)
    start = time.perf_counter()
    if args.engine == "serial":
        workers = 1
        warm_up()
        ready = time.perf_counter()
        progress = Progress(len(jobs), args.quiet, "serial")
        results = run_serial(jobs, progress)
        done = time.perf_counter()
        address = None
    else:
        workers = args.workers or (None if args.scheduler else default_workers())
        with _Cluster(workers, args.scheduler, args.connect_timeout) as client:
            address = client.scheduler.address
            nthreads = client.nthreads()
            if not nthreads:
                raise UsageError(f"--scheduler {args.scheduler}: the cluster has no workers")
            workers = len(nthreads)
            if max(nthreads.values()) > 1 and not args.quiet:
                print(f"note: the cluster's workers have up to {max(nthreads.values())} threads; each runs one closed loop "
                      f"at a time (the NMPC is not thread-safe): start them with --nthreads 1", file=sys.stderr)
            _guard(args, workers)
            check_workers(client, code_fingerprint())
            client.run(warm_up)
            ready = time.perf_counter()
            progress = Progress(len(jobs), args.quiet, f"dask, {workers} worker{'s' * (workers > 1)}")
            results = run_dask(jobs, progress, client, args.batch)
            done = time.perf_counter()
    progress.close()
    seconds = time.perf_counter() - start
    results.sort(key=lambda r: r[0]["index"])
    rows = [r[0] for r in results]
    timing = [{"index": r[0]["index"], "seconds": round(r[1]["seconds"], 4), "cpu_seconds": round(r[1]["cpu_seconds"], 4),
               "solve_ms_median": round(r[1]["solve_ms_median"], 4), "worker": r[2]} for r in results]
    first = jobs[0]
    return {
        "engine": args.engine, "workers": workers, "scheduler": address if args.scheduler else None,
        "sim": args.sim, "n": first["n"], "np": first["np"], "steps": args.steps, "seed": args.seed,
        "reach": args.reach, "multistart": args.multistart, "batch": args.batch if args.engine == "dask" else None,
        "grid": {"states": source, "nc": sorted({j["nc"] for j in jobs}),
                 "alpha": _unique([j["alpha"] for j in jobs]),
                 "u_max": _unique([j["u_max"] for j in jobs]),
                 "x_max": _unique([j["x_max"] for j in jobs]), "count": len(states)},
        "jobs": len(jobs), "seconds": round(seconds, 3),
        "seconds_startup": round(ready - start, 3), "seconds_loops": round(done - ready, 3),
        "loops_per_second": round(len(jobs) / (done - ready), 4) if done > ready else None,
        "code": code_fingerprint(),
        "rows": rows, "timing": timing,
    }


def _unique(values: list) -> list:
    out = []
    for v in values:
        v = list(v) if isinstance(v, tuple) else v
        if v not in out:
            out.append(v)
    return out


def _guard(args, workers: int) -> None:
    """Refuse (UsageError) a sweep planned beyond ``--budget`` seconds."""
    estimate = estimate_seconds(args, workers)
    if estimate > args.budget:
        raise UsageError(f"the sweep is estimated at {estimate:.0f} s ({expected_jobs(args)} closed loops x {args.steps} "
                         f"steps, {workers} worker{'s' * (workers > 1)}) > --budget {args.budget:g}: raise --budget "
                         f"or shrink the sweep")


def summary(table: dict) -> list:
    """Text lines: one per (Nc, alpha, u_max, x_max) with how many states reached the threshold."""
    import statistics

    groups: dict = {}
    for r in table["rows"]:
        key = (r["nc"], r["alpha"], tuple(r["u_max"]) if r["u_max"] else None, r["x_max"])
        groups.setdefault(key, []).append(r)
    lines = []
    def order(key):
        nc, alpha, um, xm = key
        return (nc, alpha, um is not None, um or (), xm is not None, xm or 0.0)

    for (nc, alpha, um, xm), rows in sorted(groups.items(), key=lambda kv: order(kv[0])):
        reached = [r["steps_to_reach"] for r in rows if r["steps_to_reach"] is not None]
        median = f"{statistics.median(reached):g}" if reached else "-"
        lines.append((str(nc), f"{alpha:g}", "-" if um is None else f"{um[0]:g},{um[1]:g}", "-" if xm is None else f"{xm:g}",
                      f"{len(reached)}/{len(rows)}", median, str(sum(r["failures"] for r in rows)),
                      f"{max((r['max_violation'] or 0) for r in rows):.1e}"))
    return lines


def _parquet(table: dict, path: str, quiet: bool) -> bool:
    try:
        import pandas as pd
        import pyarrow  # noqa: F401
    except ImportError:
        if not quiet:
            print(f"note: no Parquet written ({path}): pandas and pyarrow are not installed", file=sys.stderr)
        return False
    frame = pd.DataFrame(table["rows"])
    frame.to_parquet(path, index=False)
    return True


def run(args) -> int:
    from .report import table, write_json

    # --json and --plot are checked by the command line before run(); --parquet here, the same way
    if args.parquet == "-":
        raise UsageError("--parquet: give a file name (Parquet is binary)")
    check_output(args.parquet, "--parquet")
    if args.plot is not None:
        try:
            import matplotlib  # noqa: F401
        except ImportError as exc:
            raise UsageError(f"--plot needs matplotlib (pip install 'chained-nmpc[plot]'): {exc}") from None
    result = sweep(args)
    out = sys.stderr if args.json == "-" else sys.stdout    # keep stdout for the JSON
    where = f"scheduler {result['scheduler']}" if result["scheduler"] else ("in process" if args.engine == "serial" else "LocalCluster")
    count = result["grid"]["count"]
    print(f"sweep of simulation {args.sim}: {result['jobs']} closed loops ({count} initial state{'s' * (count > 1)} x "
          f"Nc {','.join(map(str, result['grid']['nc']))}), {args.steps} steps each; engine {result['engine']} "
          f"({where}, {result['workers']} worker{'s' * (result['workers'] > 1)}): {result['seconds']:.1f} s "
          f"(start-up {result['seconds_startup']:.1f} s, closed loops {result['seconds_loops']:.1f} s: "
          f"{result['loops_per_second']:.2f} closed loops/s)", file=out)
    print(table(("Nc", "alpha", "u_max", "x_max", f"reached {args.reach:g}", "median steps", "failed solves", "max violation"),
                summary(result)), file=out)
    if args.json:
        write_json(args.json, result)
    parquet = args.parquet or (os.path.splitext(args.json)[0] + ".parquet" if args.json and args.json != "-" else None)
    if parquet and _parquet(result, parquet, args.quiet):
        print(f"rows written to {parquet}", file=out)
    if args.plot:
        from .sweep_plot import plot_sweep

        plot_sweep(result, args.plot)
        print(f"figure written to {args.plot}", file=out)
    return 0
