"""Sweeps of independent NMPC closed loops: the jobs, their seeds, and the one pure job function.

A sweep is the product of a list of initial states with lists of control horizons ``Nc``, weight
growths ``alpha`` and bounds (``u_max``, ``x_max``), on one of the paper's simulations
(:func:`liealg.nmpc.paper_settings`).  Every point of the product is one *job*, a plain dict, and
:func:`run_job` turns it into one *row*, a dict of plain JSON values.  Nothing here knows how jobs
are scheduled (in process, or on a Dask cluster: :mod:`verify.sweep`); the rows do not depend on it:

* a job's only randomness, the multistart of the first NMPC step, is seeded by
  :func:`job_seed`, a hash of the sweep's seed and of the job's own coordinates (initial state,
  ``Nc``, ``alpha``, bounds), never by its position in a queue or by the worker that runs it;
* a row holds only what the computation determines; the wall-clock times of a job are returned
  beside it (:func:`run_job` returns ``(row, timing)``), never in it.

Examples
--------
>>> jobs = make_jobs(1, random_states(2, 5, seed=0), nc=(3, 5), steps=3)
>>> [(j["index"], j["state"], j["nc"]) for j in jobs]
[(0, 0, 3), (1, 0, 5), (2, 1, 3), (3, 1, 5)]
>>> row, timing = run_job(jobs[1])
>>> row["nc"], row["steps"], len(row["residual"]), sorted(timing)
(5, 3, 4, ['cpu_seconds', 'seconds', 'solve_ms_median'])
>>> run_job(jobs[1])[0] == row          # the same job gives the same row
True
"""

from __future__ import annotations

import hashlib
import itertools
import math
import time
from collections.abc import Sequence

import numpy as np

from .closed_loop import simulate
from .settings import paper_settings

__all__ = ["job_seed", "random_states", "grid_states", "make_jobs", "run_job", "steps_to_reach", "ROW_KEYS"]

#: The keys of a row, in order (see :func:`run_job`).
ROW_KEYS = (
    "index",
    "state",
    "x0",
    "nc",
    "alpha",
    "u_max",
    "x_max",
    "np",
    "steps",
    "seed",
    "residual",
    "final_residual",
    "steps_to_reach",
    "max_violation",
    "max_abs_u",
    "failures",
    "first_cost",
)


def _canonical(value) -> str:
    """Exact text of a number or a tuple of numbers, as floats (``repr`` of a float round-trips)."""
    if value is None:
        return "None"
    if isinstance(value, (tuple, list)):
        return "(" + ",".join(_canonical(v) for v in value) + ")"
    return repr(float(value))


def job_seed(seed: int, x0: Sequence[float], nc: int, alpha: float, u_max, x_max) -> int:
    """The seed of one job, from the sweep's ``seed`` and the job's coordinates only (SHA-256, 63 bits).

    Two jobs with the same coordinates get the same seed whatever their order or the worker that
    runs them; changing any coordinate or the sweep's seed changes it.

    >>> job_seed(0, (0, 0, 0, 0, 1), 5, 5.0, None, None) == job_seed(0, (0.0, 0, 0, 0, 1.0), 5, 5, None, None)
    True
    >>> job_seed(0, (0, 0, 0, 0, 1), 5, 5.0, None, None) == job_seed(1, (0, 0, 0, 0, 1), 5, 5.0, None, None)
    False
    """
    text = "|".join(
        [str(int(seed)), _canonical(tuple(x0)), str(int(nc))] + [_canonical(v) for v in (alpha, u_max, x_max)]
    )
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "big") >> 1


def random_states(count: int, n: int, seed: int, scale: float = 1.0, digits: int = 6) -> list:
    """``count`` initial states drawn uniformly in the box ``[-scale, scale]^n`` (numpy's PCG64 seeded
    by ``seed``), each coordinate rounded to ``digits`` decimals so that a row's ``x0`` replays exactly.

    The paper's initial states (``e_5`` and ``(0.2, -0.6, 0.25, -0.3, 0.5)``) lie in ``[-1, 1]^5``,
    hence the default scale.

    >>> random_states(2, 3, seed=0)
    [(0.273923, -0.460427, -0.918053), (-0.966945, 0.62654, 0.825511)]
    """
    if count < 0:
        raise ValueError(f"count must be >= 0, got {count}")
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"scale must be a finite positive number, got {scale}")
    rng = np.random.default_rng(seed)
    draws = rng.uniform(-scale, scale, size=(count, n))
    return [tuple(round(float(v), digits) for v in row) for row in draws]


def grid_states(n: int, axes: dict, base: Sequence[float] | None = None) -> list:
    """The states of a grid over some coordinates, the others at ``base`` (default 0).

    ``axes`` maps a 0-based coordinate index to its values; the grid is their product, the first
    axis varying slowest.

    >>> grid_states(3, {0: (-1.0, 1.0), 2: (0.0, 2.0)})
    [(-1.0, 0.0, 0.0), (-1.0, 0.0, 2.0), (1.0, 0.0, 0.0), (1.0, 0.0, 2.0)]
    """
    base = tuple(float(v) for v in (base if base is not None else (0.0,) * n))
    if len(base) != n:
        raise ValueError(f"base has {len(base)} components, n = {n}")
    keys = list(axes)
    if any(not 0 <= k < n for k in keys):
        raise ValueError(f"grid coordinates must be in 0..{n - 1}, got {keys}")
    states = []
    for values in itertools.product(*(axes[k] for k in keys)):
        x = list(base)
        for k, v in zip(keys, values):
            x[k] = float(v)
        states.append(tuple(x))
    return states


def make_jobs(
    sim: int,
    states: Sequence[Sequence[float]],
    *,
    nc: Sequence[int] = (5,),
    alpha: Sequence[float] | None = None,
    u_max: Sequence | None = None,
    x_max: Sequence | None = None,
    steps: int = 20,
    seed: int = 0,
    multistart: int = 4,
    np_: int | None = None,
    reach: float = 1e-3,
    n: int = 5,
) -> list:
    """The jobs of a sweep, in their canonical order: state (slowest), then ``Nc``, ``alpha``, ``u_max``, ``x_max``.

    ``alpha``, ``u_max`` and ``x_max`` default to the simulation's own value (one entry); a ``u_max``
    entry is a number (both bounds), a pair or ``None`` (no bound), an ``x_max`` entry a number or
    ``None``; ``n`` and ``np_`` change the dimension and ``Np``.  Each job is a dict of plain values
    (it pickles small, whatever the scheduler), with its ``index`` in this order and its ``seed``
    from :func:`job_seed`.  Settings are checked here (a ``ValueError`` for a bad one), so a sweep
    fails before it starts, not on a worker.
    """
    base = paper_settings(sim, n=n, **({"Np": np_} if np_ is not None else {}))
    alphas = tuple(alpha) if alpha is not None else (base.alpha,)
    umaxes = tuple(u_max) if u_max is not None else (base.u_max,)
    xmaxes = tuple(x_max) if x_max is not None else (base.x_max,)
    jobs: list = []
    for k, x0 in enumerate(states):
        x0 = tuple(float(v) for v in x0)
        for c, a, um, xm in itertools.product(nc, alphas, umaxes, xmaxes):
            if um is not None and not isinstance(um, (tuple, list)):
                um = (float(um), float(um))
            um = tuple(float(v) for v in um) if um is not None else None
            xm = float(xm) if xm is not None else None
            job = {
                "index": len(jobs),
                "state": k,
                "sim": int(sim),
                "n": base.n,
                "np": base.Np,
                "x0": x0,
                "nc": int(c),
                "alpha": float(a),
                "u_max": um,
                "x_max": xm,
                "steps": int(steps),
                "multistart": int(multistart),
                "reach": float(reach),
                "seed": job_seed(seed, x0, c, a, um, xm),
            }
            s = _settings(job)  # raises ValueError on a bad combination
            if len(x0) != s.n:
                raise ValueError(f"state {k} has {len(x0)} components, the system has n = {s.n}")
            if xm is not None and max(abs(v) for v in x0) > xm:
                raise ValueError(f"state {k} = {x0} is outside the state bounds |x_i| <= {xm:g}")
            jobs.append(job)
    return jobs


def _settings(job: dict):
    return paper_settings(
        job["sim"],
        n=job["n"],
        Np=job["np"],
        Nc=job["nc"],
        alpha=job["alpha"],
        u_max=job["u_max"],
        x_max=job["x_max"],
        multistart=job["multistart"],
        seed=job["seed"],
    )


def steps_to_reach(residuals: Sequence[float], reach: float) -> int | None:
    """The first step from which the residual stays below ``reach`` to the end of the run (``None`` if
    the last one is not below).

    >>> steps_to_reach([1.0, 1e-4, 0.5, 1e-4, 1e-5], 1e-3), steps_to_reach([1.0, 0.1], 1e-3)
    (3, None)
    """
    k = None
    for i in range(len(residuals) - 1, -1, -1):
        if residuals[i] < reach:
            k = i
        else:
            break
    return k


def _plain(x: float):
    """A float for JSON (``None`` for inf or nan)."""
    x = float(x)
    return x if math.isfinite(x) else None


def run_job(job: dict) -> tuple:
    """One closed loop of the sweep: ``(row, timing)``.

    ``row`` (keys :data:`ROW_KEYS`) holds the job's coordinates and what the closed loop did:
    ``residual`` (``||x(k)||`` for ``k = 0..steps``), ``final_residual``, ``steps_to_reach``
    (:func:`steps_to_reach` with the job's ``reach``, 1e-3 by default), ``max_violation`` of the
    bounds (between samples too), ``max_abs_u``, ``failures`` (solves that did not succeed) and
    ``first_cost`` (the optimal cost of the first step).  Every value is a plain JSON value and
    depends on the job alone.  ``timing`` holds the wall and CPU (this thread's) seconds of the job and the
    median solve time (ms), which do not.
    """
    start, cpu = time.perf_counter(), time.thread_time()
    s = _settings(job)
    cl = simulate(s, job["x0"], job["steps"])
    residual = [_plain(cl.residual(k)) for k in range(job["steps"] + 1)]
    row = {
        "index": job["index"],
        "state": job["state"],
        "x0": list(job["x0"]),
        "nc": job["nc"],
        "alpha": job["alpha"],
        "u_max": list(job["u_max"]) if job["u_max"] is not None else None,
        "x_max": job["x_max"],
        "np": job["np"],
        "steps": job["steps"],
        "seed": job["seed"],
        "residual": residual,
        "final_residual": residual[-1],
        "steps_to_reach": steps_to_reach([r if r is not None else math.inf for r in residual], job["reach"]),
        "max_violation": _plain(cl.max_violation()),
        "max_abs_u": _plain(np.max(np.abs(cl.u))),
        "failures": len(cl.failures()),
        "first_cost": _plain(cl.reports[0].cost),
    }
    timing = {
        "seconds": time.perf_counter() - start,
        "cpu_seconds": time.thread_time() - cpu,
        "solve_ms_median": float(np.median([1e3 * r.seconds for r in cl.reports])),
    }
    return row, timing
