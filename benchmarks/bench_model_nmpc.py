"""Speed of the NMPC on a user's model (issue 11, point 5; issue 22, point 4): one step on the car.

Run by hand: ``python benchmarks/bench_model_nmpc.py [--steps K] [--repeat R] [--routes compiled,vm] [--json FILE]``;
recorded for the docs with ``python docs/_measurements/record.py benchmarks/bench_model_nmpc.py``.

``--routes`` runs each loop on each route side by side, in the same process: ``compiled`` (the
CasADi moves as compiled C, :mod:`liealg.flows.compiled_move`, compiled before the timing -- once per
machine, then cached -- and the chained controller on its compiled engine) and ``vm`` (CasADi's
virtual machine, ``FieldModel(jit=False)``, and the chained controller on its numpy engine): the
before and after of issue 22.

Closed loops of :func:`liealg.nmpc.simulate` with a :class:`liealg.flows.field_model.FieldModel`, each
run R times (the machine is shared: medians):

- the car (7) in natural coordinates, from ``(0, 0.5, 0, 0)`` (the lateral offset of Remark 3) to the
  origin with ``|phi| <= 1.2``, Np = 10, Nc = 4 (CasADi route, order-8 fixed steps);
- the unicycle from ``(0, 0.5, 0)``, Nc = 3 (the same route);
- the (2,5) chained system given as fields (exact polynomial route) with simulation 2's settings,
  beside the chained controller itself on the same problem (its exact, vectorised evaluator): the
  ratio is the price of the general model.

Per loop: the median milliseconds of one NMPC step after the first (the warm-started solve), the
largest, the first step's seconds (the search over many starts, with the model's build), the final
residual and the largest difference of the reported states to ``solve_ivp`` (DOP853, 1e-13).
"""

from __future__ import annotations

# ---- imports ----------------------------------------------------------------------------------
import argparse
import json
import math
import statistics
import time

import numpy as np

from liealg.flows.field_model import FieldModel  # pip install -e '.[model]'
from liealg.flows.independent_replay import replay
from liealg.models import car, chained, unicycle
from liealg.nmpc import PAPER_X0, model_settings, paper_settings, simulate

INF = math.inf


def cases(route: str = "compiled"):
    """(name, factory of (settings, x0, model or None)) for each loop, on ``route`` (``compiled`` or ``vm``)."""
    jit = route == "compiled"
    engine = "auto" if jit else "numpy"

    def car_case():
        m = FieldModel(car(), jit=jit)
        return model_settings(m, x_max=(INF, INF, INF, 1.2)), [0.0, 0.5, 0.0, 0.0], m

    def unicycle_case():
        m = FieldModel(unicycle(), jit=jit)
        return model_settings(m, Nc=3), [0.0, 0.5, 0.0], m

    def chained_fields():
        m = FieldModel(chained(5))
        return paper_settings(2, engine=engine), list(PAPER_X0[2]), m

    def chained_native():
        return paper_settings(2, engine=engine), list(PAPER_X0[2]), None

    return [
        ("car, natural coordinates (CasADi)", car_case),
        ("unicycle (CasADi)", unicycle_case),
        ("(2,5) chained as fields (exact)", chained_fields),
        ("(2,5) chained, native controller", chained_native),
    ]


def run_once(factory, steps: int) -> dict:
    t0 = time.perf_counter()
    s, x0, model = factory()
    cl = simulate(s, x0, steps, model=model)
    total = time.perf_counter() - t0
    ms = [1e3 * r.seconds for r in cl.reports]
    system = model.system if model is not None else chained(5)
    err = float(np.max(np.abs(replay(system, x0, cl.u, s.Te)["x"] - cl.x)))
    return {
        "step_ms_median": statistics.median(ms[1:]),
        "step_ms_max": max(ms[1:]),
        "first_s": ms[0] / 1e3,
        "total_s": total,
        "residual": cl.residual(steps),
        "replay": err,
        "failures": len(cl.failures()),
    }


# ---- main -------------------------------------------------------------------------------------
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=20, help="sampling periods per loop (default 20)")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each loop (default 3)")
    parser.add_argument(
        "--routes",
        default="compiled,vm",
        help="routes to run side by side: compiled, vm (default both; see the module docstring)",
    )
    parser.add_argument("--json", default=None, help="write the table as JSON")
    args = parser.parse_args()
    routes = [r for r in args.routes.split(",") if r]
    if any(r not in ("compiled", "vm") for r in routes):
        parser.error(f"--routes takes compiled and/or vm, got {args.routes!r}")
    import os

    print(
        f"{args.steps} steps per loop, {args.repeat} runs; step = one warm-started NMPC solve (median over the "
        f"steps after the first, then over the runs); first = the first-step search; "
        f"load average at the start {os.getloadavg()[0]:.2f}"
    )
    print(
        f"{'loop':<36} {'route':>8} {'step ms':>8} {'max ms':>7} {'first s':>7} {'residual':>9} {'replay':>8} "
        f"{'failed':>6}"
    )
    if "compiled" in routes:  # load the chained controller's compiled engine before any timing
        from liealg.nmpc import first_search

        first_search(PAPER_X0[3], [0.0] * 5, paper_settings(3, Nc=3), starts=1)
    rows = []
    named = [(name, route, factory) for route in routes for name, factory in cases(route)]
    order = sorted(named, key=lambda item: [n for n, _ in cases()].index(item[0]))  # a loop's routes together
    for name, route, factory in order:
        if route == "compiled" and factory is not None:
            factory()  # the compilation (or the cache's load) is not the loop's time
        runs = [run_once(factory, args.steps) for _ in range(args.repeat)]
        row = {"loop": name, "route": route, "runs": runs}
        for key in ("step_ms_median", "step_ms_max", "first_s"):
            row[key] = statistics.median(r[key] for r in runs)
        row["residual"], row["replay"] = runs[-1]["residual"], max(r["replay"] for r in runs)
        row["failures"] = max(r["failures"] for r in runs)
        rows.append(row)
        print(
            f"{name:<36} {route:>8} {row['step_ms_median']:>8.2f} {row['step_ms_max']:>7.1f} {row['first_s']:>7.2f} "
            f"{row['residual']:>9.1e} {row['replay']:>8.1e} {row['failures']:>6}",
            flush=True,
        )
    by = {(r["loop"], r["route"]): r for r in rows}
    names = [n for n, _ in cases()]
    for route in routes:
        native = by[(names[-1], route)]["step_ms_median"]
        print(
            f"{route}: exact route on the chained fields / native chained controller, per step: "
            f"{by[(names[-2], route)]['step_ms_median'] / native:.1f}x"
        )
    if len(routes) == 2:
        for name in names:
            a, b = by[(name, "vm")], by[(name, "compiled")]
            print(
                f"{name}: vm / compiled per step {a['step_ms_median'] / b['step_ms_median']:.1f}x, "
                f"first step {a['first_s'] / b['first_s']:.1f}x"
            )
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"steps": args.steps, "repeat": args.repeat, "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
