"""Sweep throughput (closed loops per second): serial, Dask with 1 and 2 workers, and the projection to N cores.

Run by hand from a checkout, with the checkout on the path of the worker processes too:
``PYTHONPATH=$PWD python benchmarks/bench_sweep.py [--sim 1] [--nc 3,5] [--states 12] [--steps 12]
[--repeat 3] [--trivial 400] [--json FILE]`` (``docs/_measurements/record.py`` sets PYTHONPATH itself).

# ---- the workload ------------------------------------------------------------------------------
The jobs of ``python -m verify sweep --sim S --nc NC --x0-random STATES --seed 0 --steps STEPS``
(liealg.sweep.make_jobs), run exactly as the command runs them: in process (liealg.sweep.run_job),
and on an embedded LocalCluster (worker processes, one thread each, 127.0.0.1) through
verify.sweep.run_job_on_worker, submitted with ``client.map`` and collected with ``as_completed``.
Every engine's rows are checked equal to the serial rows.  Every process is warmed up first (verify.sweep.warm_up, one tiny closed loop)
before the clock starts, as the command does; the cluster's start-up is timed apart.

# ---- the overheads ------------------------------------------------------------------------------
* per task, at saturation: ``--trivial`` tasks that return at once, mapped on the 2-worker cluster;
  wall time / tasks is what the client + scheduler + workers spend per task with no work in it;
* round trip: one trivial task submitted and awaited, one after the other (median of 30);
* distribution cost per closed loop: (1-worker Dask time - serial time) / loops;
* serialisation: pickled bytes of one job and of one result (row and timing).

# ---- the projection -------------------------------------------------------------------------------
With t_loop the serial seconds per closed loop and t_task the per-task overhead at saturation, a
sweep of J loops on N single-thread workers takes about ``J (t_task + t_loop / N)``, plus the start-up:
the scheduler hands out tasks one at a time, so t_task is the part that does not shrink with N
(Amdahl's serial fraction ``f = t_task / (t_task + t_loop)``, speed-up ``1 / (f + (1 - f) / N)``).
Counting the whole of t_task as serial is pessimistic (on this 2-core machine the client, scheduler
and workers share the cores); the network of a real cluster is not measured (everything here is
loopback), and a job's result is a few kB, so bandwidth is not the limit.
"""
from __future__ import annotations

# ---- imports ------------------------------------------------------------------------------------
import argparse
import json
import logging
import pickle
import statistics
import sys
import time
import uuid

from liealg.sweep import make_jobs, random_states, run_job  # pip install -e . (and PYTHONPATH for workers)
from verify.sweep import warm_up


def _noop(x):
    return x


# ---- the engines ----------------------------------------------------------------------------------
def serial(jobs):
    start = time.perf_counter()
    results = [run_job(j) for j in jobs]
    return time.perf_counter() - start, [r[0] for r in results]


def on_cluster(jobs, workers, trivial):
    """Start-up, sweep time and rows on a fresh LocalCluster; with ``trivial``, the overheads too."""
    from distributed import Client, LocalCluster, as_completed

    from verify.sweep import check_workers, code_fingerprint, run_job_on_worker, warm_up

    start = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        check_workers(client, code_fingerprint())
        client.run(warm_up)                 # as the command does: first-call costs are start-up
        startup = time.perf_counter() - start
        t0 = time.perf_counter()
        tag = uuid.uuid4().hex
        futures = client.map(run_job_on_worker, jobs, key=[f"bench-{tag}-{j['index']}" for j in jobs])
        results = [f.result() for f in as_completed(futures)]
        seconds = time.perf_counter() - t0
        rows = sorted((r[0] for r in results), key=lambda r: r["index"])
        extra = {}
        if trivial:
            client.gather(client.map(_noop, range(50), pure=False))    # warm the path
            t0 = time.perf_counter()
            client.gather(client.map(_noop, range(trivial), pure=False))
            extra["task_s"] = (time.perf_counter() - t0) / trivial
            trips = []
            for _ in range(30):
                t0 = time.perf_counter()
                client.submit(_noop, 0, pure=False).result()
                trips.append(time.perf_counter() - t0)
            extra["round_trip_s"] = statistics.median(trips)
    return startup, seconds, rows, extra


# ---- main -----------------------------------------------------------------------------------------
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sim", type=int, default=1)
    parser.add_argument("--nc", default="3,5")
    parser.add_argument("--states", type=int, default=12)
    parser.add_argument("--steps", type=int, default=12)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--trivial", type=int, default=400)
    parser.add_argument("--cores", default="1,2,4,8,16,32,64,128,256", help="N of the projection")
    parser.add_argument("--json", default=None)
    args = parser.parse_args(argv)
    nc = tuple(int(c) for c in args.nc.split(","))
    jobs = make_jobs(args.sim, random_states(args.states, 5, seed=0), nc=nc, steps=args.steps, seed=0)
    J = len(jobs)
    warm_up()                                                           # warm this process, as the command does

    # ---- measure: rounds of serial, 1 worker, 2 workers (interleaved, so load drifts hit all) ------
    times = {"serial": [], 1: [], 2: []}
    startups = {1: [], 2: []}
    overheads = []
    reference = None
    for r in range(args.repeat):
        seconds, rows = serial(jobs)
        reference = reference or rows
        assert rows == reference, "serial rows changed between repeats"
        times["serial"].append(seconds)
        for workers in (1, 2):
            startup, seconds, rows, extra = on_cluster(jobs, workers, args.trivial if workers == 2 else 0)
            assert rows == reference, f"rows on {workers} worker(s) differ from the serial rows"
            times[workers].append(seconds)
            startups[workers].append(startup)
            if extra:
                overheads.append(extra)
        print(f"round {r + 1}/{args.repeat}: serial {times['serial'][-1]:.2f} s, 1 worker {times[1][-1]:.2f} s, "
              f"2 workers {times[2][-1]:.2f} s", file=sys.stderr, flush=True)
    med = {k: statistics.median(v) for k, v in times.items()}
    t_loop = med["serial"] / J
    task_s = statistics.median(o["task_s"] for o in overheads)
    trip_s = statistics.median(o["round_trip_s"] for o in overheads)
    dist_s = (med[1] - med["serial"]) / J
    job_bytes = statistics.median(len(pickle.dumps(j)) for j in jobs)
    result_bytes = statistics.median(len(pickle.dumps(run_job(j))) for j in jobs[:4])

    # ---- report ----------------------------------------------------------------------------------
    rows = []
    for key, label, workers in (("serial", "serial", 1), (1, "dask", 1), (2, "dask", 2)):
        rows.append({"kind": "measured", "engine": label, "workers": workers, "loops": J,
                     "seconds": round(med[key], 3), "loops_per_s": round(J / med[key], 3),
                     "speedup": round(med["serial"] / med[key], 3),
                     "startup_s": round(statistics.median(startups[key]), 2) if key != "serial" else None})
    f = task_s / (task_s + t_loop)
    for n in (int(c) for c in args.cores.split(",")):
        per_loop = task_s + t_loop / n
        rows.append({"kind": "projected", "engine": "dask", "workers": n, "loops": None, "seconds": None,
                     "loops_per_s": round(1 / per_loop, 2), "speedup": round(1 / (f + (1 - f) / n), 2), "startup_s": None})
    predicted_2 = J * (task_s + t_loop / 2)
    print(f"sweep: simulation {args.sim}, Nc {args.nc}, {args.states} random states, {args.steps} steps: {J} closed loops; "
          f"median of {args.repeat} interleaved rounds (rows identical on every engine)")
    print(f"{'engine':<10}{'workers':>8}{'seconds':>10}{'loops/s':>10}{'speed-up':>10}{'start-up':>10}")
    for r in rows[:3]:
        start = f"{r['startup_s']:.1f} s" if r["startup_s"] is not None else "-"
        print(f"{r['engine']:<10}{r['workers']:>8}{r['seconds']:>10.2f}{r['loops_per_s']:>10.2f}{r['speedup']:>9.2f}x{start:>10}")
    print(f"serial time per closed loop t_loop = {1e3 * t_loop:.0f} ms")
    print(f"per-task overhead at saturation ({args.trivial} trivial tasks, 2 workers) t_task = {1e3 * task_s:.2f} ms; "
          f"round trip of one task {1e3 * trip_s:.2f} ms; distribution cost per loop on 1 worker {1e3 * dist_s:.1f} ms")
    print(f"serialised: a job {job_bytes:.0f} bytes, a result {result_bytes:.0f} bytes (pickle)")
    print(f"model J (t_task + t_loop / N): predicts {predicted_2:.2f} s on 2 workers, measured {med[2]:.2f} s "
          f"(on 2 cores shared by the client, the scheduler and other users)")
    print(f"projection (Amdahl, serial fraction f = t_task / (t_task + t_loop) = {f:.2e}):")
    print(f"{'cores N':>8}{'loops/s':>10}{'speed-up':>10}{'efficiency':>12}")
    for r in rows[3:]:
        print(f"{r['workers']:>8}{r['loops_per_s']:>10.1f}{r['speedup']:>9.1f}x{r['speedup'] / r['workers']:>11.0%}")
    half = (1 - f) / f if f > 0 else float("inf")
    print(f"efficiency falls to 50% at N = 1/f - 1 = {half:.0f} cores (the scheduler's task rate "
          f"{1 / task_s:.0f} tasks/s is then the limit; batch several loops per task beyond that)")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump({"rows": rows, "loops": J, "t_loop_s": t_loop, "t_task_s": task_s, "round_trip_s": trip_s,
                       "distribution_s_per_loop": dist_s, "job_bytes": job_bytes, "result_bytes": result_bytes,
                       "serial_fraction": f, "raw_seconds": {str(k): v for k, v in times.items()},
                       "startup_seconds": {str(k): v for k, v in startups.items()},
                       "workload": {"sim": args.sim, "nc": nc, "states": args.states, "steps": args.steps}}, handle, indent=1)
    return 0


if __name__ == "__main__":       # worker processes are spawned: they must not re-run the benchmark
    sys.exit(main())
