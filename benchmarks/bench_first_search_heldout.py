"""Held-out validation of the first-step start schedule: new seeds, new initial states, another solver as reference.

The default start schedule of :func:`liealg.nmpc.first_search` (the settings' random starts,
:meth:`liealg.nmpc.NMPCSettings.random_starts`) was chosen on ``benchmarks/bench_first_search.py``:
seeds 0..4, the paper's initial states, and a reference that is the same algorithm with more
starts.  This benchmark validates it on what it was not tuned on (issue 19, point 11):

* **seeds** ``--seed0 .. --seed0 + --seeds - 1`` (default 100..119) of the search;
* **initial states**: ``--states`` (default 20) per simulation, uniform in ``[-1, 1]^5``, drawn by
  ``numpy.random.default_rng(HELDOUT_SEED + sim)`` (never used for tuning);
* **reference**: another solver, :func:`scipy.optimize.least_squares` (trust-region reflective, exact
  Jacobian from :func:`liealg.nmpc.predict_with_jacobian`, the box of the input bounds) from
  ``--ref-starts`` (default 200) uniform random starts in the box (``[-R, R]`` without bounds, ``R``
  from the size of the initial error); with state bounds (simulations 3 and 4) a reference solution
  counts only if it meets them at the solver's constraint points, so there the reference is an
  upper bound of the optimum and the search may beat it.

A run *matches* when its cost is at most the reference's times ``1 + 1e-8``; it *beats* the
reference when lower by more than that.  Run by hand (the full size takes hours on one core; a
reduced size checks the script)::

    python benchmarks/bench_first_search_heldout.py --workers 2 --json out.json
    python benchmarks/bench_first_search_heldout.py --sims 1,2 --ncs 3,5 --states 2 --seeds 2 --ref-starts 20

and record with ``python docs/_measurements/record.py benchmarks/bench_first_search_heldout.py``.
"""

from __future__ import annotations

# ---- imports ----------------------------------------------------------------------------------
import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext

import numpy as np
from scipy.optimize import least_squares

from liealg.nmpc import first_search, paper_settings, predict_with_jacobian  # pip install -e .

#: Relative tolerance of a match.
MATCH = 1e-8
#: Base seed of the held-out initial states (one stream per simulation).
HELDOUT_SEED = 20261221
#: Constraint tolerance of a reference solution under state bounds.
FEASIBLE = 1e-9


def _ints(text: str) -> tuple:
    return tuple(int(t) for t in text.split(",") if t)


# ---- the problem, as the reference solver sees it ----------------------------------------------
def _residual(s, x0):
    """Residuals ``sqrt(alpha^(j-1)) x_j`` (the cost is their squared norm) and their Jacobian, normalised
    by the last weight so that alpha^(Np-1) does not spoil the conditioning."""
    scale = np.sqrt(s.weights() / s.weights()[-1])[:, None] * np.sqrt(s.q1_vector())[None, :]

    def fun(z):
        X, _ = predict_with_jacobian(x0, z.reshape(s.Nc, 2), s)
        return (scale * X).ravel()

    def jac(z):
        _, S = predict_with_jacobian(x0, z.reshape(s.Nc, 2), s)
        return (scale[:, :, None] * S).reshape(-1, 2 * s.Nc)

    return fun, jac, float(s.weights()[-1])


def _feasible(s, x0, z) -> bool:
    if s.x_max is None:
        return True
    X, _ = predict_with_jacobian(x0, z.reshape(s.Nc, 2), s, substeps=s.substeps)
    return bool(np.max(np.abs(X) - s.x_max_vector()[None, :]) <= FEASIBLE)


def reference(s, x0, starts: int, rng) -> dict:
    """The lowest feasible cost scipy's least_squares reaches from ``starts`` random plans."""
    fun, jac, last = _residual(s, np.asarray(x0, dtype=float))
    if s.u_max is None:
        radius = 2.0 * max(1.0, float(np.linalg.norm(x0)) ** 0.5)
        lo, hi = -np.full(2 * s.Nc, radius), np.full(2 * s.Nc, radius)
        bounds = (-np.inf, np.inf)
    else:
        hi = np.tile(np.asarray(s.u_max, dtype=float), s.Nc)
        lo = -hi
        bounds = (lo, hi)
    best, feasible = np.inf, 0
    t0 = time.process_time()
    for _ in range(starts):
        res = least_squares(
            fun,
            rng.uniform(lo, hi),
            jac=jac,
            bounds=bounds,
            method="trf",
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
            max_nfev=2000,
        )
        if _feasible(s, x0, res.x):
            feasible += 1
            best = min(best, 2.0 * res.cost * last)  # least_squares' cost is half the sum of squares
    return {
        "best_cost": float(best),
        "feasible_solutions": feasible,
        "starts": starts,
        "cpu_seconds": round(time.process_time() - t0, 3),
    }


# ---- the search under test ----------------------------------------------------------------------
def ours(s, x0, seeds) -> list[dict]:
    out = []
    for seed in seeds:
        t0 = time.process_time()
        rep, fs = first_search(x0, np.zeros(s.n), s, seed=seed)
        out.append(
            {
                "seed": seed,
                "cost": float(rep.cost),
                "random_starts": s.random_starts(),
                "cpu_seconds": round(time.process_time() - t0, 4),
            }
        )
    return out


def one_row(sim: int, k: int, x0, nc: int, seeds, ref_starts: int) -> dict:
    """One (simulation, initial state, Nc): the reference, the search from every seed, and how they compare."""
    s = paper_settings(sim, Nc=nc)
    ref = reference(s, x0, ref_starts, np.random.default_rng([HELDOUT_SEED, sim, k, nc]))
    runs = ours(s, x0, seeds)
    tol = ref["best_cost"] * (1 + MATCH) + 1e-300
    for r in runs:
        r["matches"] = bool(r["cost"] <= tol)
        r["beats_reference"] = bool(r["cost"] < ref["best_cost"] * (1 - MATCH))
        r["excess"] = (
            float(r["cost"] / ref["best_cost"] - 1) if np.isfinite(ref["best_cost"]) and ref["best_cost"] > 0 else None
        )
    return {"sim": sim, "state": k, "x0": [round(float(c), 6) for c in x0], "nc": nc, "reference": ref, "runs": runs}


def run(sims, ncs, states: int, seeds, ref_starts: int, progress=print, workers: int = 1) -> dict:
    start = time.perf_counter()
    tasks = []
    for sim in sims:
        rng_x = np.random.default_rng(HELDOUT_SEED + sim)
        x0s = rng_x.uniform(-1.0, 1.0, (states, 5))
        tasks += [(sim, k, x0, nc, seeds, ref_starts) for k, x0 in enumerate(x0s) for nc in ncs]
    # every row is independent and seeded by its own indices: the result does not depend on --workers
    with ProcessPoolExecutor(max_workers=workers) if workers > 1 else nullcontext() as pool:
        rows_iter = pool.map(one_row, *zip(*tasks)) if pool else (one_row(*t) for t in tasks)
        rows = []
        for row in rows_iter:
            rows.append(row)
            runs = row["runs"]
            progress(
                f"sim {row['sim']} state {row['state']} Nc {row['nc']}: reference {row['reference']['best_cost']:.6g}, "
                f"{sum(r['matches'] for r in runs)}/{len(runs)} match, "
                f"{sum(r['beats_reference'] for r in runs)} beat it"
            )
    all_runs = [r for row in rows for r in row["runs"]]
    excess = [r["excess"] for r in all_runs if r["excess"] is not None]
    matched = sum(r["matches"] for r in all_runs)
    summary = (
        f"held out (seeds {seeds[0]}..{seeds[-1]}, {states} random initial states per simulation, simulations "
        f"{', '.join(map(str, sims))}, Nc in {', '.join(map(str, ncs))}): the default first step matches or beats "
        f"a scipy least_squares reference from {ref_starts} starts in {matched} of {len(all_runs)} runs "
        f"({sum(r['beats_reference'] for r in all_runs)} beat it); the largest relative excess over the reference "
        f"is {max(excess):.2e}"
        if excess
        else "no comparable run"
    )
    return {
        "sims": list(sims),
        "ncs": list(ncs),
        "states": states,
        "seeds": list(seeds),
        "ref_starts": ref_starts,
        "match_relative": MATCH,
        "heldout_seed": HELDOUT_SEED,
        "rows": rows,
        "runs": len(all_runs),
        "matched": matched,
        "max_relative_excess": max(excess) if excess else None,
        "summary": summary,
        "seconds": round(time.perf_counter() - start, 1),
        "workers": workers,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sims", type=_ints, default=(1, 2, 3, 4))
    parser.add_argument("--ncs", type=_ints, default=(1, 2, 3, 4, 5, 6, 8, 10))
    parser.add_argument("--states", type=int, default=20, help="random initial states per simulation")
    parser.add_argument("--seed0", type=int, default=100, help="first seed of the search (held out: tuning used 0..4)")
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--ref-starts", type=int, default=200)
    parser.add_argument("--workers", type=int, default=1, help="processes (rows are independent; default 1)")
    parser.add_argument("--json", help="write the result here")
    args = parser.parse_args()
    seeds = list(range(args.seed0, args.seed0 + args.seeds))
    out = run(args.sims, args.ncs, args.states, seeds, args.ref_starts, workers=args.workers)
    print(out["summary"])
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(out, handle, indent=1)


if __name__ == "__main__":
    main()
