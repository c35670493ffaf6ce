"""Sweep throughput (closed loops per second): serial, Dask with 1 and 2 workers, and the projection to N cores.

Run by hand from a checkout, with the checkout on the path of the worker processes too:
``PYTHONPATH=$PWD python benchmarks/bench_sweep.py [--sim 1] [--nc 3,5] [--states 12] [--steps 12]
[--repeat 3] [--trivial 400] [--json FILE]`` (``docs/_measurements/record.py`` sets PYTHONPATH itself).

# ---- the workload ------------------------------------------------------------------------------
The jobs of ``python -m verify sweep --sim S --nc NC --x0-random STATES --seed 0 --steps STEPS``
(liealg.nmpc.sweep.make_jobs), run exactly as the command runs them: in process (liealg.nmpc.sweep.run_job),
and on an embedded LocalCluster (worker processes, one thread each, 127.0.0.1) through
verify.sweep.run_job_on_worker, submitted with ``client.map`` and collected with ``as_completed``.
Every engine's rows are checked equal to the serial rows.  Every process is warmed up first
(verify.sweep.warm_up, one tiny closed loop)
before the clock starts, as the command does; the cluster's start-up is timed apart.

# ---- wall and CPU -------------------------------------------------------------------------------
The machine has 2 cores shared with other users: wall times measure the load as much as the code
(a run records the load average).  So every run also counts CPU seconds, which the load barely
changes: each job's own thread time (liealg.nmpc.sweep.run_job), the CPU of the client process (which
holds the LocalCluster's scheduler) and of every worker process (``client.run(time.process_time)``
before and after).  The projection uses the CPU numbers; the wall numbers are what this machine gave.

# ---- the overheads ------------------------------------------------------------------------------
* per task: ``--trivial`` tasks that return at once, mapped on the 2-worker cluster: CPU seconds per task
  of the scheduler + client (s_task, the serial part: one scheduler thread hands out every task) and
  of the workers (w_task, spread over them), and the wall time per task at saturation;
* round trip: one trivial task submitted and awaited, one after the other (median of 30, wall);
* the same split for the real sweep: scheduler/client CPU and worker CPU beyond the jobs' own CPU;
* serialisation: pickled bytes of one job and of one result (row and timing);
* batching: the 2-worker sweep again with ``--batch`` loops per task (verify.sweep.run_dask).

# ---- the projection -------------------------------------------------------------------------------
With t_loop the CPU seconds of one closed loop, a sweep of J loops on N single-thread workers takes
``J (s_task + (t_loop + w_task) / N)`` (Amdahl: serial fraction ``f = s_task / (s_task + t_loop + w_task)``,
speed-up ``1 / (f + (1 - f) / N)``), plus the start-up.  This counts the scheduler's work as if it
never overlapped the workers' (pessimistic); since it does overlap, the bound
``min(N / (t_loop + w_task), 1 / s_task)`` loops/s is the optimistic one; a third column uses, instead
of the trivial tasks' s_task and w_task, the overheads per loop measured in the 2-worker sweep itself
(all the CPU of the machinery during the sweep, fixed costs of the submission included, charged per
loop: the pessimistic end).  The
network of a real cluster is not measured (everything here is loopback); a result is a few hundred
bytes, so bandwidth is not the limit, and latency is hidden as long as every worker has queued tasks.
"""

from __future__ import annotations

# ---- imports ------------------------------------------------------------------------------------
import argparse
import json
import logging
import os
import pickle
import statistics
import sys
import time
import uuid

from liealg.nmpc.sweep import make_jobs, random_states, run_job  # pip install -e . (and PYTHONPATH for workers)
from verify.sweep import warm_up


def _noop(x):
    return x


def _cpu():
    return time.process_time()


def _sum_cpu(client) -> float:
    return sum(client.run(_cpu).values())


# ---- the engines ----------------------------------------------------------------------------------
def serial(jobs):
    start = time.perf_counter()
    results = [run_job(j) for j in jobs]
    return {"seconds": time.perf_counter() - start, "job_cpu": sum(r[1]["cpu_seconds"] for r in results)}, [
        r[0] for r in results
    ]


def on_cluster(jobs, workers, trivial, batch=0):
    """Start-up, wall and CPU of the sweep on a fresh LocalCluster, its rows; with ``trivial``, the overheads."""
    from distributed import Client, LocalCluster, as_completed

    from verify.sweep import Progress, check_workers, code_fingerprint, run_dask, run_job_on_worker

    start = time.perf_counter()
    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        check_workers(client, code_fingerprint())
        client.run(warm_up)  # as the command does: first-call costs are start-up
        out = {"startup": time.perf_counter() - start}
        tag = uuid.uuid4().hex
        c0, w0, t0 = time.process_time(), _sum_cpu(client), time.perf_counter()
        futures = client.map(run_job_on_worker, jobs, key=[f"bench-{tag}-{j['index']}" for j in jobs])
        results = [f.result() for f in as_completed(futures)]
        out["seconds"] = time.perf_counter() - t0
        out["client_cpu"] = time.process_time() - c0
        out["worker_cpu"] = _sum_cpu(client) - w0
        out["job_cpu"] = sum(r[1]["cpu_seconds"] for r in results)
        rows = sorted((r[0] for r in results), key=lambda r: r["index"])
        if batch:
            t0 = time.perf_counter()
            batched = run_dask(jobs, Progress(len(jobs), True, ""), client, batch)
            out["batch_seconds"] = time.perf_counter() - t0
            assert sorted((r[0] for r in batched), key=lambda r: r["index"]) == rows, "batched rows differ"
        if trivial:
            client.gather(client.map(_noop, range(50), pure=False))  # warm the path
            c0, w0, t0 = time.process_time(), _sum_cpu(client), time.perf_counter()
            client.gather(client.map(_noop, range(trivial), pure=False))
            out["task_wall"] = (time.perf_counter() - t0) / trivial
            out["s_task"] = (time.process_time() - c0) / trivial
            out["w_task"] = (_sum_cpu(client) - w0) / trivial
            trips = []
            for _ in range(30):
                t0 = time.perf_counter()
                client.submit(_noop, 0, pure=False).result()
                trips.append(time.perf_counter() - t0)
            out["round_trip"] = statistics.median(trips)
    return out, rows


# ---- main -----------------------------------------------------------------------------------------
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sim", type=int, default=1)
    parser.add_argument("--nc", default="3,5")
    parser.add_argument("--states", type=int, default=12)
    parser.add_argument("--steps", type=int, default=12)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--trivial", type=int, default=400)
    parser.add_argument("--batch", type=int, default=4, help="loops per task of the batched 2-worker run")
    parser.add_argument("--cores", default="1,2,4,8,16,32,64,128,256", help="N of the projection")
    parser.add_argument("--json", default=None)
    args = parser.parse_args(argv)
    nc = tuple(int(c) for c in args.nc.split(","))
    jobs = make_jobs(args.sim, random_states(args.states, 5, seed=0), nc=nc, steps=args.steps, seed=0)
    J = len(jobs)
    load = os.getloadavg()[0]
    warm_up()  # warm this process, as the command does

    # ---- measure: rounds of serial, 1 worker, 2 workers (interleaved, so load drifts hit all) ------
    runs = {"serial": [], 1: [], 2: []}
    reference = None
    for r in range(args.repeat):
        out, rows = serial(jobs)
        reference = reference or rows
        assert rows == reference, "serial rows changed between repeats"
        runs["serial"].append(out)
        for workers in (1, 2):
            out, rows = on_cluster(
                jobs, workers, args.trivial if workers == 2 else 0, args.batch if workers == 2 else 0
            )
            assert rows == reference, f"rows on {workers} worker(s) differ from the serial rows"
            runs[workers].append(out)
        print(
            f"round {r + 1}/{args.repeat}: serial {runs['serial'][-1]['seconds']:.2f} s, "
            f"1 worker {runs[1][-1]['seconds']:.2f} s, 2 workers {runs[2][-1]['seconds']:.2f} s",
            file=sys.stderr,
            flush=True,
        )

    def med(key, field):
        return statistics.median(o[field] for o in runs[key])

    t_loop = statistics.median(o["job_cpu"] for k in runs for o in runs[k]) / J  # CPU s per loop, all engines
    s_task, w_task = med(2, "s_task"), med(2, "w_task")
    # the same split, from the real 2-worker sweep (it includes the machinery's CPU while the workers compute)
    s_sweep = med(2, "client_cpu") / J
    w_sweep = statistics.median(o["worker_cpu"] - o["job_cpu"] for o in runs[2]) / J
    job_bytes = statistics.median(len(pickle.dumps(j)) for j in jobs)
    result_bytes = statistics.median(len(pickle.dumps(run_job(j))) for j in jobs[:4])

    # ---- report ----------------------------------------------------------------------------------
    rows = []
    for key, label, workers in (("serial", "serial", 1), (1, "dask", 1), (2, "dask", 2)):
        wall = med(key, "seconds")
        rows.append(
            {
                "kind": "measured",
                "engine": label,
                "workers": workers,
                "loops": J,
                "seconds": round(wall, 3),
                "loops_per_s": round(J / wall, 3),
                "speedup": round(med("serial", "seconds") / wall, 3),
                "cpu_ms_per_loop": round(1e3 * med(key, "job_cpu") / J, 2),
                "overhead_cpu_ms_per_loop": None
                if key == "serial"
                else round(1e3 * (med(key, "client_cpu") + med(key, "worker_cpu") - med(key, "job_cpu")) / J, 2),
                "startup_s": None if key == "serial" else round(med(key, "startup"), 2),
            }
        )
    wall = med(2, "batch_seconds")
    rows.append(
        {
            "kind": "measured",
            "engine": f"dask, --batch {args.batch}",
            "workers": 2,
            "loops": J,
            "seconds": round(wall, 3),
            "loops_per_s": round(J / wall, 3),
            "speedup": round(med("serial", "seconds") / wall, 3),
            "cpu_ms_per_loop": None,
            "overhead_cpu_ms_per_loop": None,
            "startup_s": None,
        }
    )
    f = s_task / (s_task + t_loop + w_task)
    B = args.batch
    for n in (int(c) for c in args.cores.split(",")):
        amdahl = 1 / (s_task + (t_loop + w_task) / n)
        bound = min(n / (t_loop + w_task), 1 / s_task)
        batched = 1 / (s_task / B + (t_loop + w_task / B) / n)
        pessimistic = 1 / (s_sweep + (t_loop + w_sweep) / n)
        rows.append(
            {
                "kind": "projected",
                "engine": "dask",
                "workers": n,
                "loops": None,
                "seconds": None,
                "loops_per_s": round(amdahl, 2),
                "speedup": round(1 / (f + (1 - f) / n), 2),
                "cpu_ms_per_loop": None,
                "overhead_cpu_ms_per_loop": None,
                "startup_s": None,
                "loops_per_s_overlapped": round(bound, 2),
                f"loops_per_s_batch_{B}": round(batched, 2),
                "loops_per_s_sweep_overheads": round(pessimistic, 2),
            }
        )
    print(
        f"sweep: simulation {args.sim}, Nc {args.nc}, {args.states} random states, {args.steps} steps: "
        f"{J} closed loops; "
        f"median of {args.repeat} interleaved rounds; rows identical on every engine; load average {load:.1f} on "
        f"{os.cpu_count()} cores at start"
    )
    print(
        f"{'engine':<16}{'workers':>8}{'wall s':>8}{'loops/s':>9}{'speed-up':>10}{'CPU ms/loop':>13}"
        f"{'overhead CPU ms/loop':>22}{'start-up':>10}"
    )
    for r in rows[:4]:
        over = f"{r['overhead_cpu_ms_per_loop']:.1f}" if r["overhead_cpu_ms_per_loop"] is not None else "-"
        start = f"{r['startup_s']:.1f} s" if r["startup_s"] is not None else "-"
        cpu = f"{r['cpu_ms_per_loop']:.1f}" if r["cpu_ms_per_loop"] is not None else "-"
        print(
            f"{r['engine']:<16}{r['workers']:>8}{r['seconds']:>8.2f}{r['loops_per_s']:>9.2f}{r['speedup']:>9.2f}x"
            f"{cpu:>13}{over:>22}{start:>10}"
        )
    print(
        f"one closed loop: t_loop = {1e3 * t_loop:.1f} ms of CPU (its wall time here is "
        f"{1e3 * med('serial', 'seconds') / J:.0f} ms: the load)"
    )
    print(
        f"per task ({args.trivial} trivial tasks, 2 workers): scheduler + client s_task = {1e3 * s_task:.2f} ms CPU, "
        f"workers w_task = {1e3 * w_task:.2f} ms CPU; wall {1e3 * med(2, 'task_wall'):.2f} ms per task at saturation, "
        f"round trip of one task {1e3 * med(2, 'round_trip'):.1f} ms"
    )
    print(
        f"in the 2-worker sweep itself: scheduler + client {1e3 * s_sweep:.2f} ms CPU per loop, workers "
        f"{1e3 * w_sweep:.2f} ms CPU per loop beyond the loops' own (the machinery runs all the time, not per task)"
    )
    print(f"serialised: a job {job_bytes:.0f} bytes, a result {result_bytes:.0f} bytes (pickle)")
    print(
        f"projection to N single-thread workers on dedicated cores, from the CPU numbers: "
        f"J (s_task + (t_loop + w_task) / N); Amdahl serial fraction f = {f:.2e}"
    )
    print(
        f"{'cores N':>8}{'loops/s':>10}{'speed-up':>10}{'efficiency':>12}{'overlapped bound':>18}"
        f"{f'with --batch {B}':>18}{'sweep overheads':>17}"
    )
    for r in rows[4:]:
        print(
            f"{r['workers']:>8}{r['loops_per_s']:>10.1f}{r['speedup']:>9.1f}x{r['speedup'] / r['workers']:>11.0%}"
            f"{r['loops_per_s_overlapped']:>18.1f}{r[f'loops_per_s_batch_{B}']:>18.1f}"
            f"{r['loops_per_s_sweep_overheads']:>17.1f}"
        )
    print(
        f"efficiency falls to 50% at N = 1/f - 1 = {(1 - f) / f:.0f} cores; the scheduler's rate {1 / s_task:.0f} "
        f"tasks/s caps the sweep at that many loops/s, times B with --batch B"
    )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(
                {
                    "rows": rows,
                    "loops": J,
                    "t_loop_cpu_s": t_loop,
                    "s_task_cpu_s": s_task,
                    "w_task_cpu_s": w_task,
                    "s_sweep_cpu_s": s_sweep,
                    "w_sweep_cpu_s": w_sweep,
                    "task_wall_s": med(2, "task_wall"),
                    "round_trip_s": med(2, "round_trip"),
                    "job_bytes": job_bytes,
                    "result_bytes": result_bytes,
                    "serial_fraction": f,
                    "load": load,
                    "runs": {str(k): v for k, v in runs.items()},
                    "workload": {"sim": args.sim, "nc": nc, "states": args.states, "steps": args.steps},
                },
                handle,
                indent=1,
            )
    return 0


if __name__ == "__main__":  # worker processes are spawned: they must not re-run the benchmark
    sys.exit(main())
