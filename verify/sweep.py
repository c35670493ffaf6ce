"""Sweep many independent NMPC closed loops over initial states x Nc (x alpha, x bounds), on Dask.

Examples: ``python -m verify sweep --sim 1 --nc 3,5 --x0-random 6 --seed 0 --steps 12 --json s.json``
(an embedded Dask ``LocalCluster``, one worker process per core), ``... --workers 2``, ``...
--scheduler tcp://127.0.0.1:8786`` (an existing cluster), ``... --engine serial`` (in this process).

The initial states: ``--x0 "0,0,0,0,1;0.2,-0.6,0.25,-0.3,0.5"`` (explicit, ``;`` between states),
``--x0-random N`` (uniform in ``[-R, R]^n``, ``R = --x0-scale``, default 1, seeded by ``--seed``) and
``--x0-grid "x4=-1:1:5,x5=-1:1:5"`` (a grid over one or two coordinates, the others from ``--x0-base``,
default 0); with none of them, the simulation's own initial state.  The rows do not depend on the
engine or the number of workers: each job's multistart is seeded by a hash of ``--seed`` and the
job's coordinates (:func:`liealg.nmpc.sweep.job_seed`).  Timing is reported beside the rows, not in them.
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
from .nmpc import N_LIMIT
from .numbers import MAGNITUDE, finite
from .paths import check_output

#: Planning estimate of the seconds of one closed-loop step (median solve plus the first step's
#: multistart, measured on the 2-core machine of the benchmarks), without and with state bounds.
STEP_SECONDS = {False: 0.05, True: 0.2}
#: Most closed loops of one sweep (its rows are held in memory and written as one JSON document).
JOB_LIMIT = 100_000
#: Most values of one list option (``--nc``, ``--alpha``, ``--umax``, ``--xmax``).
LIST_LIMIT = 1000
#: Most worker processes of an embedded cluster.
WORKER_LIMIT = 1024
#: Seconds past ``--connect-timeout`` at which a scheduler that accepted the connection but sent no
#: handshake is given up.
HANDSHAKE_SLACK = 0.5


# ---- parsing: strict lists of numbers, checked like nmpc's -----------------------------------------
def _items(text: str, flag: str) -> list:
    parts = [p.strip() for p in text.split(",")]
    if not text.strip() or any(not p for p in parts):
        raise argparse.ArgumentTypeError(f"{flag}: expected a comma-separated list, got {text!r}")
    if len(parts) > LIST_LIMIT:
        raise argparse.ArgumentTypeError(f"{flag}: more than {LIST_LIMIT} values")
    if len(set(parts)) != len(parts):
        raise argparse.ArgumentTypeError(f"{flag}: repeated value in {text!r}")
    return parts


def _finite(text: str, flag: str, bound: float = MAGNITUDE) -> float:
    """A finite number (no underflow, :func:`verify.numbers.finite`) with ``|value| <= bound``."""
    value = finite(text, flag)
    if abs(value) > bound:
        raise argparse.ArgumentTypeError(f"{flag}: {text!r} is outside [-{bound:g}, {bound:g}]")
    return value


def int_list(flag: str, minimum: int, maximum: int):
    def parse(text: str) -> tuple:
        values = []
        for p in _items(text, flag):
            try:
                v = int(p) if p.isascii() else None
            except ValueError:
                v = None
            if v is None:
                raise argparse.ArgumentTypeError(f"{flag}: {p!r} is not an integer") from None
            if not minimum <= v <= maximum:
                raise argparse.ArgumentTypeError(f"{flag}: values must be >= {minimum} and <= {maximum}, got {v}")
            values.append(v)
        return tuple(values)

    return parse


def float_list(flag: str, minimum: float, strict: bool, none: bool = False, maximum: float = MAGNITUDE):
    """Comma-separated finite numbers ``>= minimum`` (``> minimum`` when ``strict``) and ``<= maximum``;
    ``none`` allows the word ``none`` (no bound)."""

    def parse(text: str) -> tuple:
        values = []
        for p in _items(text, flag):
            if none and p.lower() == "none":
                values.append(None)
                continue
            v = finite(p, flag)
            if v < minimum or (strict and v == minimum):
                raise argparse.ArgumentTypeError(
                    f"{flag}: values must be {'>' if strict else '>='} {minimum:g}, got {p}"
                )
            if v > maximum:
                raise argparse.ArgumentTypeError(f"{flag}: values must be <= {maximum:g}, got {p}")
            values.append(v)
        return tuple(values)

    return parse


def positive_float(flag: str, maximum: float | None = MAGNITUDE):
    def parse(text: str) -> float:
        v = finite(text, flag)
        if not v > 0:
            raise argparse.ArgumentTypeError(f"{flag} must be positive, got {text}")
        if maximum is not None and v > maximum:
            raise argparse.ArgumentTypeError(f"{flag} must be <= {maximum:g}, got {text}")
        return v

    return parse


def _states(text: str, flag: str) -> tuple:
    chunks = text.split(";")
    if len(chunks) > JOB_LIMIT:
        raise argparse.ArgumentTypeError(f"{flag}: more than {JOB_LIMIT} states")
    states = []
    for chunk in chunks:
        parts = [p.strip() for p in chunk.split(",")]
        if not chunk.strip() or any(not p for p in parts):
            raise argparse.ArgumentTypeError(f"{flag}: expected numbers separated by ',' (states by ';'), got {text!r}")
        if len(parts) > N_LIMIT:
            raise argparse.ArgumentTypeError(f"{flag}: a state of more than {N_LIMIT} numbers")
        states.append(tuple(_finite(p, flag) for p in parts))
    return tuple(states)


def _grid(text: str) -> dict:
    """``"x4=-1:1:5,x5=-1:1:5"`` -> ``{3: (-1.0, 1.0, 5), 4: (-1.0, 1.0, 5)}`` (1-based names, like the
    paper): each axis as ``(lo, hi, count)``, its values made only once the sweep's size is known to fit
    (:func:`axis_values`)."""
    axes = {}
    for item in (p.strip() for p in text.split(",")):
        try:
            name, spec = item.split("=")
            lo, hi, count = spec.split(":")
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"--x0-grid: expected xI=LO:HI:COUNT[,xJ=LO:HI:COUNT], got {item!r}"
            ) from None
        name = name.strip()
        if not (name.startswith("x") and name[1:].isascii() and name[1:].isdigit() and int(name[1:]) >= 1):
            raise argparse.ArgumentTypeError(f"--x0-grid: {name!r} is not a coordinate name x1, x2, ...")
        lo, hi = _finite(lo, "--x0-grid"), _finite(hi, "--x0-grid")
        count = count.strip()
        if not (count.isascii() and count.isdigit() and len(count) <= 12):
            raise argparse.ArgumentTypeError(f"--x0-grid: the count {count!r} is not an integer") from None
        count = int(count)
        if count < 1 or (count > 1 and not lo < hi):
            raise argparse.ArgumentTypeError(f"--x0-grid: {item!r} needs LO < HI and COUNT >= 1")
        index = int(name[1:]) - 1
        if index in axes:
            raise argparse.ArgumentTypeError(f"--x0-grid: {name} given twice")
        axes[index] = (lo, hi, count)
        if len(axes) > 2:
            raise argparse.ArgumentTypeError("--x0-grid: at most two coordinates")
    return axes


def axis_values(lo: float, hi: float, count: int) -> tuple:
    """The ``count`` equally spaced values of a grid axis from ``lo`` to ``hi``.

    >>> axis_values(-1.0, 1.0, 5)
    (-1.0, -0.5, 0.0, 0.5, 1.0)
    """
    return tuple(lo + (hi - lo) * i / (count - 1) for i in range(count)) if count > 1 else (lo,)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from .budget import NC_LIMIT
    from .nmpc import MULTISTART_LIMIT, NP_LIMIT, STEPS_LIMIT
    from .numbers import SEED_LIMIT, integer, real

    parser.add_argument("--sim", type=int, choices=(1, 2, 3, 4), required=True, help="simulation of Section V (1..4)")
    parser.add_argument(
        "--n", type=integer("--n", 2, N_LIMIT), default=5, help="dimension of the chained system (default 5)"
    )
    parser.add_argument(
        "--nc", type=int_list("--nc", 1, NC_LIMIT), default=None, help="control horizons, e.g. 3,5 (default 5)"
    )
    parser.add_argument(
        "--np",
        dest="np_",
        metavar="NP",
        type=integer("--np", 1, NP_LIMIT),
        default=None,
        help=f"prediction horizon Np (default 10, at most {NP_LIMIT})",
    )
    parser.add_argument(
        "--alpha",
        type=float_list("--alpha", 1.0, strict=False),
        default=None,
        help="weight growths alpha >= 1 of eq. (14), e.g. 2,5 (default the simulation's)",
    )
    parser.add_argument(
        "--umax",
        type=float_list("--umax", 0.0, strict=True, none=True),
        default=None,
        help="bounds on |v| and |w|, e.g. 1,2,none (default the simulation's)",
    )
    parser.add_argument(
        "--xmax",
        type=float_list("--xmax", 0.0, strict=True, none=True),
        default=None,
        help="bounds on every |x_i|, e.g. 4,none (default the simulation's)",
    )
    parser.add_argument(
        "--x0",
        type=lambda t: _states(t, "--x0"),
        default=None,
        metavar="STATES",
        help=f"explicit initial states: numbers separated by ',', states by ';' (|x_i| <= {MAGNITUDE:g})",
    )
    parser.add_argument(
        "--x0-random",
        type=integer("--x0-random", 1, JOB_LIMIT),
        default=None,
        metavar="N",
        help="N initial states uniform in [-R, R]^n (R = --x0-scale), seeded by --seed",
    )
    parser.add_argument(
        "--x0-scale",
        type=positive_float("--x0-scale"),
        default=1.0,
        metavar="R",
        help=f"half-width of the box of the random states (default 1, at most {MAGNITUDE:g})",
    )
    parser.add_argument(
        "--x0-grid",
        type=_grid,
        default=None,
        metavar="SPEC",
        help="grid over one or two coordinates: xI=LO:HI:COUNT[,xJ=LO:HI:COUNT]",
    )
    parser.add_argument(
        "--x0-base",
        type=lambda t: _states(t, "--x0-base"),
        default=None,
        metavar="STATE",
        help="the other coordinates of the grid's states (default 0)",
    )
    parser.add_argument(
        "--steps",
        type=integer("--steps", 1, STEPS_LIMIT),
        default=20,
        help="sampling periods per closed loop (default 20)",
    )
    parser.add_argument(
        "--reach",
        type=positive_float("--reach"),
        default=1e-3,
        help="residual threshold of steps_to_reach (default 1e-3)",
    )
    parser.add_argument(
        "--multistart",
        type=integer("--multistart", 0, MULTISTART_LIMIT),
        default=4,
        help="random first-step plans per closed loop (default 4)",
    )
    parser.add_argument(
        "--seed",
        type=integer("--seed", 0, SEED_LIMIT - 1),
        default=0,
        help="seed of the random states and of every job's multistart (default 0)",
    )
    parser.add_argument(
        "--engine",
        choices=("dask", "serial"),
        default="dask",
        help="dask (default: an embedded LocalCluster, or --scheduler) or serial (this process)",
    )
    parser.add_argument(
        "--workers",
        type=integer("--workers", 1, WORKER_LIMIT),
        default=None,
        help="worker processes of the embedded LocalCluster (default one per core)",
    )
    parser.add_argument(
        "--batch",
        type=integer("--batch", 1, JOB_LIMIT),
        default=1,
        metavar="B",
        help="closed loops per Dask task (default 1; raise it when loops are short and workers many)",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="address of an existing Dask scheduler, e.g. tcp://127.0.0.1:8786",
    )
    parser.add_argument(
        "--connect-timeout",
        type=positive_float("--connect-timeout", None),
        default=10.0,
        metavar="SECONDS",
        help="how long to try to reach --scheduler, handshake included (default 10; never past --budget)",
    )
    parser.add_argument(
        "--budget",
        type=real("--budget"),
        default=600.0,
        help="seconds the whole sweep may take (wall clock from its start: refused up front when "
        "estimated longer, stopped with a one-line error beyond) (default 600)",
    )
    parser.add_argument("--json", metavar="FILE", default=None, help="write the table as JSON (- for stdout)")
    parser.add_argument(
        "--parquet",
        metavar="FILE",
        default=None,
        help="write the rows as Parquet (default FILE.parquet beside --json FILE; needs pandas and pyarrow)",
    )
    parser.add_argument("--plot", metavar="FILE.png", default=None, help="draw steps to reach by initial state and Nc")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar on stderr")


# ---- the plan ---------------------------------------------------------------------------------
def validate(args) -> None:
    """Every setting checked from the arguments alone, nothing built (the grid and random states only
    counted): a :class:`UsageError` for the first bad one.  Bounds as ``nmpc``'s; at most
    :data:`JOB_LIMIT` closed loops."""
    from liealg.nmpc import paper_settings

    from .nmpc import WEIGHT_LIMIT

    n = args.n
    if args.scheduler is not None and not args.scheduler.strip():
        raise UsageError("--scheduler: empty address")
    if args.engine == "serial" and (args.workers is not None or args.scheduler is not None):
        raise UsageError("--engine serial runs in this process: --workers and --scheduler are for --engine dask")
    if args.workers is not None and args.scheduler is not None:
        raise UsageError("--workers sizes the embedded cluster; an existing one (--scheduler) has its own workers")
    if args.x0 is not None:
        bad = [s for s in args.x0 if len(s) != n]
        if bad:
            raise UsageError(f"--x0: a state has {len(bad[0])} numbers but n = {n}")
    if args.x0_base is not None and args.x0_grid is None:
        raise UsageError("--x0-base is the rest of the --x0-grid states: give --x0-grid too")
    if args.x0_grid is not None:
        if any(k >= n for k in args.x0_grid):
            raise UsageError(f"--x0-grid: coordinate x{max(args.x0_grid) + 1} does not exist for n = {n}")
        if args.x0_base is not None and (len(args.x0_base) != 1 or len(args.x0_base[0]) != n):
            raise UsageError(f"--x0-base: give one state of {n} numbers")
    if not (args.x0 or args.x0_grid or args.x0_random) and n != 5:
        raise UsageError(f"--n {n}: give initial states (--x0, --x0-random or --x0-grid); the paper's are for n = 5")
    jobs = expected_jobs(args)
    if jobs > JOB_LIMIT:
        raise UsageError(
            f"the sweep asks for {jobs:.3g} closed loops, more than the limit of {JOB_LIMIT}: "
            f"split it, or shrink --x0-random, --x0-grid or the lists of --nc, --alpha, --umax, --xmax"
        )
    np_ = args.np_ if args.np_ is not None else 10
    if args.nc is not None and max(args.nc) > np_:
        raise UsageError(f"--nc: Nc = {max(args.nc)} exceeds the prediction horizon Np = {np_}")
    base = paper_settings(args.sim, n=n)
    alpha = max(args.alpha or (base.alpha,))
    if (np_ - 1) * math.log10(alpha) > math.log10(WEIGHT_LIMIT):
        raise UsageError(
            f"--alpha {alpha:g} with --np {np_}: the weight alpha^(Np-1) of eq. (14) exceeds "
            f"{WEIGHT_LIMIT:.0e} (the cost would overflow); choose a smaller --np or --alpha"
        )


def plan(args) -> tuple:
    """``(states, state_source, jobs)`` from the (validated, :func:`validate`) arguments."""
    from liealg.nmpc import PAPER_X0
    from liealg.nmpc.sweep import grid_states, make_jobs, random_states

    validate(args)
    n = args.n
    states, source = [], {}
    if args.x0 is not None:
        states += list(args.x0)
        source["explicit"] = len(args.x0)
    if args.x0_grid is not None:
        axes = {k: axis_values(*spec) for k, spec in args.x0_grid.items()}
        base = args.x0_base[0] if args.x0_base is not None else None
        grid = grid_states(n, axes, base)
        source["grid"] = {
            "axes": {f"x{k + 1}": list(v) for k, v in axes.items()},
            "base": list(base) if base is not None else [0.0] * n,
            "first": len(states),
            "count": len(grid),
        }
        states += grid
    if args.x0_random is not None:
        states += random_states(args.x0_random, n, args.seed, args.x0_scale)
        source["random"] = {
            "count": args.x0_random,
            "seed": args.seed,
            "distribution": "uniform",
            "box": [-args.x0_scale, args.x0_scale],
        }
    if not states:
        states = [PAPER_X0[args.sim]]
        source["paper"] = 1
    seen = set()
    for s in states:
        if s in seen:
            raise UsageError(f"initial state {s} appears twice")
        seen.add(s)
    try:
        jobs = make_jobs(
            args.sim,
            states,
            nc=args.nc or (5,),
            alpha=args.alpha,
            u_max=args.umax,
            x_max=args.xmax,
            steps=args.steps,
            seed=args.seed,
            multistart=args.multistart,
            np_=args.np_,
            reach=args.reach,
            n=n,
        )
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    return states, source, jobs


def _state_count(args) -> int:
    """Initial states the arguments ask for, counted from the text (nothing built)."""
    states = (len(args.x0) if args.x0 else 0) + (args.x0_random or 0)
    if args.x0_grid:
        states += math.prod(spec[2] for spec in args.x0_grid.values())
    return max(states, 1)


def expected_jobs(args) -> int:
    """The number of closed loops the arguments ask for (before building any of them)."""
    axes = [args.nc, args.alpha, args.umax, args.xmax]
    return _state_count(args) * math.prod(len(a) if a else 1 for a in axes)


#: Seconds to start an engine before the first closed loop: the warm-up of :func:`warm_up` in this
#: process, an embedded LocalCluster (10-15 s measured on the loaded 2-core machine), an existing cluster.
STARTUP_SECONDS = {"serial": 2.0, "local": 10.0, "scheduler": 2.0}


def estimate_seconds(args, workers: int, startup: str = "serial") -> float:
    """Planned wall time on idle cores: per closed loop, ``steps + multistart`` solves at
    :data:`STEP_SECONDS` (with or without state bounds) times ``max(1, (Np/10) (Nc/5)^3 (n/5)^2)`` (a
    solve's cost grows about like ``Np Nc^3 n^2``, :func:`verify.budget.nmpc_estimate`), summed over the
    jobs, spread over ``workers``, plus the engine's start-up (:data:`STARTUP_SECONDS`).  An order of
    magnitude: a loaded machine, or a first step whose multistart meets the state bounds, takes longer."""
    bounded = args.sim >= 3 if args.xmax is None else any(x is not None for x in args.xmax)
    np_ = args.np_ if args.np_ is not None else 10
    solves = args.steps + args.multistart
    per_nc = sum(max(1.0, (np_ / 10) * (nc / 5) ** 3 * (args.n / 5) ** 2) for nc in (args.nc or (5,)))
    others = math.prod(len(a) if a else 1 for a in (args.alpha, args.umax, args.xmax))
    loops = _state_count(args) * others * per_nc * solves * STEP_SECONDS[bounded]
    return STARTUP_SECONDS[startup] + loops / max(workers, 1)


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
    """Where ``liealg`` is imported from and a hash of the code a job runs (every ``.py`` file of
    ``liealg``, its rooms included, and this file), to check that the workers run the client's code; importing it warms
    a worker up."""
    import hashlib
    from pathlib import Path

    import liealg
    import liealg.nmpc.sweep  # noqa: F401  (the engine, imported once per worker before the timing)

    root = Path(liealg.__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")) + [Path(__file__).resolve()]:
        digest.update(path.relative_to(root.parent).as_posix().encode())
        digest.update(path.read_bytes())
    return {"liealg": str(root), "sha256": digest.hexdigest()[:16]}


def warm_up() -> float:
    """Run one tiny closed loop (the engine's lazy imports and first-call costs, about 1.5 s on a
    fresh process), so that the sweep's time counts closed loops, not start-up; returns its seconds."""
    from liealg.nmpc.sweep import make_jobs, run_job

    start = time.perf_counter()
    run_job(make_jobs(1, [(0.0, 0.0, 0.0, 0.0, 1.0)], nc=(2,), steps=1, multistart=1)[0])
    return time.perf_counter() - start


def run_serial(jobs: list, progress: Progress) -> list:
    from liealg.nmpc.sweep import run_job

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

    from liealg.nmpc.sweep import run_job

    with _ONE_AT_A_TIME:
        return run_job(job) + (get_worker().address,)


def run_batch_on_worker(batch: list) -> list:
    """Several jobs in one task (``--batch``): the scheduler's cost per task is paid once for all."""
    return [run_job_on_worker(job) for job in batch]


def run_dask(jobs: list, progress: Progress, client, batch: int = 1) -> list:
    """Submit the jobs (``batch`` per task), collect the results as they complete."""
    from dask.base import tokenize
    from distributed import as_completed

    batches = [jobs[i : i + batch] for i in range(0, len(jobs), batch)]
    futures = client.map(run_batch_on_worker, batches, key=[f"sweep-{b[0]['index']}-{tokenize(b)}" for b in batches])
    results = []
    for future in as_completed(futures):
        done = future.result()
        results += done
        progress.step(len(done))
    return results


class _Cluster:
    """A Dask client on an embedded LocalCluster (processes, one thread each, loopback) or on ``address``.

    Reaching ``address`` (connection and handshake: Dask waits for the handshake without a limit) is
    stopped after ``timeout`` seconds by a :class:`~verify.budget.Deadline`, never past the sweep's budget;
    an address that does not answer, or answers but is not a Dask scheduler, is one line."""

    def __init__(self, workers: int | None, address: str | None, timeout: float = 10.0):
        self.workers, self.address, self.timeout = workers, address, timeout
        self.cluster = self.client = None

    def __enter__(self):
        import logging

        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:
            raise UsageError(
                f"--engine dask needs dask.distributed (pip install 'chained-nmpc[sweep]'): {exc}"
            ) from None
        if self.address is not None:
            self.client = self._connect(Client)
            return self.client
        # Worker processes are spawned with this process's sys.path, so they import the same code
        # (checked anyway: check_workers).
        self.cluster = LocalCluster(
            n_workers=self.workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
        self.client = Client(self.cluster)
        return self.client

    def _connect(self, Client):
        import logging

        from .budget import BudgetExceeded, Deadline

        where = f"--scheduler {self.address}"
        # Dask's own timeout covers the connection (and says why it failed); this one, just after it, the
        # handshake, which Dask waits for without a limit
        deadline = Deadline(self.timeout + HANDSHAKE_SLACK, where, flag="--connect-timeout")
        quiet = logging.getLogger("distributed")
        level, quiet.level = quiet.level, logging.CRITICAL  # its retries and failures are said in one line here
        try:
            with deadline:
                return Client(self.address, timeout=f"{self.timeout}s")
        except BudgetExceeded:
            if deadline.stopped_by is not None:  # the sweep's budget ran out first: its own message
                raise
            raise UsageError(
                f"{where}: no Dask scheduler answered within {self.timeout + HANDSHAKE_SLACK:g} s (connection and "
                "handshake; "
                f"raise it with --connect-timeout)"
            ) from None
        except (OSError, TimeoutError, ValueError) as exc:  # ValueError: not an address
            raise UsageError(f"{where}: cannot connect ({type(exc).__name__}: {' '.join(str(exc).split())})") from None
        except MemoryError:  # a server that is not Dask's: its first bytes read as an enormous length
            raise UsageError(f"{where}: not a Dask scheduler (its answer is not Dask's protocol)") from None
        except Exception as exc:  # ditto: its answer is no handshake
            raise UsageError(
                f"{where}: not a Dask scheduler ({type(exc).__name__}: {' '.join(str(exc).split())[:120]})"
            ) from None
        finally:
            quiet.level = level

    def __exit__(self, *exc):
        from .budget import cleanup

        with cleanup():  # closed even after the budget ran out (the supervisor still bounds it)
            if self.client is not None:
                self.client.close(timeout=5 if exc[0] is not None else None)
            if self.cluster is not None:
                self.cluster.close(timeout=5 if exc[0] is not None else None)
        return False


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


# ---- the command ------------------------------------------------------------------------------
def sweep(args) -> dict:
    """Run the sweep; return the JSON table (``engine``, ``workers``, ``rows``, ...).

    Everything is checked and the sweep estimated before anything is built (:func:`validate`,
    :func:`_guard`); with ``--scheduler`` the estimate is made again once its workers are known, before
    the jobs are built.  The whole sweep runs under the command's wall clock (:mod:`verify.budget`)."""
    from .budget import clock_start

    validate(args)
    if args.engine == "serial":
        _guard(args, 1, "serial")
    elif args.scheduler is None:
        _guard(args, args.workers or default_workers(), "local")
    start = time.perf_counter()
    if args.engine == "serial":
        states, source, jobs = plan(args)
        workers = 1
        warm_up()
        ready = time.perf_counter()
        progress = Progress(len(jobs), args.quiet, "serial")
        results = run_serial(jobs, progress)
        done = time.perf_counter()
        address = None
    else:
        workers = args.workers or (None if args.scheduler else default_workers())
        if args.scheduler is None:  # a bad state is refused before a cluster starts
            states, source, jobs = plan(args)
        left = clock_start() + args.budget - time.monotonic()  # the sweep's budget bounds the connection too
        with _Cluster(workers, args.scheduler, min(args.connect_timeout, max(left - HANDSHAKE_SLACK, 1e-3))) as client:
            address = client.scheduler.address
            nthreads = client.nthreads()
            if not nthreads:
                raise UsageError(f"--scheduler {args.scheduler}: the cluster has no workers")
            workers = len(nthreads)
            if max(nthreads.values()) > 1 and not args.quiet:
                print(
                    f"note: the cluster's workers have up to {max(nthreads.values())} threads; each runs one closed "
                    "loop "
                    f"at a time (the NMPC is not thread-safe): start them with --nthreads 1",
                    file=sys.stderr,
                )
            if args.scheduler is not None:  # its workers known: estimated again, then built
                _guard(args, workers, "scheduler")
                states, source, jobs = plan(args)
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
    timing = [
        {
            "index": r[0]["index"],
            "seconds": round(r[1]["seconds"], 4),
            "cpu_seconds": round(r[1]["cpu_seconds"], 4),
            "solve_ms_median": round(r[1]["solve_ms_median"], 4),
            "worker": r[2],
        }
        for r in results
    ]
    first = jobs[0]
    return {
        "engine": args.engine,
        "workers": workers,
        "scheduler": address if args.scheduler else None,
        "sim": args.sim,
        "n": first["n"],
        "np": first["np"],
        "steps": args.steps,
        "seed": args.seed,
        "reach": args.reach,
        "multistart": args.multistart,
        "batch": args.batch if args.engine == "dask" else None,
        "grid": {
            "states": source,
            "nc": sorted({j["nc"] for j in jobs}),
            "alpha": _unique([j["alpha"] for j in jobs]),
            "u_max": _unique([j["u_max"] for j in jobs]),
            "x_max": _unique([j["x_max"] for j in jobs]),
            "count": len(states),
        },
        "jobs": len(jobs),
        "seconds": round(seconds, 3),
        "seconds_startup": round(ready - start, 3),
        "seconds_loops": round(done - ready, 3),
        "loops_per_second": round(len(jobs) / (done - ready), 4) if done > ready else None,
        "code": code_fingerprint(),
        "rows": rows,
        "timing": timing,
    }


def _unique(values: list) -> list:
    out = []
    for v in values:
        v = list(v) if isinstance(v, tuple) else v
        if v not in out:
            out.append(v)
    return out


def _guard(args, workers: int, startup: str = "serial") -> None:
    """Refuse (UsageError) a sweep planned beyond ``--budget`` seconds (:func:`estimate_seconds`)."""
    estimate = estimate_seconds(args, workers, startup)
    if not estimate <= args.budget:
        jobs = expected_jobs(args)
        raise UsageError(
            f"the sweep is estimated at {estimate:.0f} s ({jobs} closed loop{'s' * (jobs != 1)} x {args.steps} "
            f"steps, {workers} worker{'s' * (workers > 1)}) > --budget {args.budget:g}: raise --budget "
            f"or shrink the sweep"
        )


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
        lines.append(
            (
                str(nc),
                f"{alpha:g}",
                "-" if um is None else f"{um[0]:g},{um[1]:g}",
                "-" if xm is None else f"{xm:g}",
                f"{len(reached)}/{len(rows)}",
                median,
                str(sum(r["failures"] for r in rows)),
                f"{max((r['max_violation'] or 0) for r in rows):.1e}",
            )
        )
    return lines


def _parquet(table: dict, path: str, quiet: bool) -> bool:
    try:
        import pandas as pd
        import pyarrow  # noqa: F401
    except ImportError:
        if not quiet:
            print(f"note: no Parquet written ({path}): pandas and pyarrow are not installed", file=sys.stderr)
        return False
    from .paths import replacing

    frame = pd.DataFrame(table["rows"])
    with replacing(path, "--parquet") as tmp:
        frame.to_parquet(tmp, index=False)
    return True


def run(args) -> int:
    from .report import table, write_json

    # --json, --plot and --parquet are checked by the command line before run()
    if args.parquet == "-":
        raise UsageError("--parquet: give a file name (Parquet is binary)")
    parquet = args.parquet or (os.path.splitext(args.json)[0] + ".parquet" if args.json and args.json != "-" else None)
    if parquet is not None and args.parquet is None:  # the one beside --json FILE: checked up front too
        check_output(parquet, "--parquet (beside --json)")
    if args.plot is not None:
        try:
            import matplotlib  # noqa: F401
        except ImportError as exc:
            raise UsageError(f"--plot needs matplotlib (pip install 'chained-nmpc[plot]'): {exc}") from None
    result = sweep(args)
    out = sys.stderr if args.json == "-" else sys.stdout  # keep stdout for the JSON
    where = (
        f"scheduler {result['scheduler']}"
        if result["scheduler"]
        else ("in process" if args.engine == "serial" else "LocalCluster")
    )
    count = result["grid"]["count"]
    print(
        f"sweep of simulation {args.sim}: {result['jobs']} closed loops ({count} initial state{'s' * (count > 1)} x "
        f"Nc {','.join(map(str, result['grid']['nc']))}), {args.steps} steps each; engine {result['engine']} "
        f"({where}, {result['workers']} worker{'s' * (result['workers'] > 1)}): {result['seconds']:.1f} s "
        f"(start-up {result['seconds_startup']:.1f} s, closed loops {result['seconds_loops']:.1f} s: "
        f"{result['loops_per_second']:.2f} closed loops/s)",
        file=out,
    )
    print(
        table(
            (
                "Nc",
                "alpha",
                "u_max",
                "x_max",
                f"reached {args.reach:g}",
                "median steps",
                "failed solves",
                "max violation",
            ),
            summary(result),
        ),
        file=out,
    )
    if args.json:
        write_json(args.json, result)
    if parquet and _parquet(result, parquet, args.quiet):
        print(f"rows written to {parquet}", file=out)
    if args.plot:
        from .sweep_plot import plot_sweep

        plot_sweep(result, args.plot)
        print(f"figure written to {args.plot}", file=out)
    return 0
