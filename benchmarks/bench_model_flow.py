"""Benchmark: integrators for the NMPC prediction model of a user's driftless system (liealg.flows.field_model).

Run by hand: ``python benchmarks/bench_model_flow.py [--cases K] [--repeat R] [--json FILE]``.

For the car (7) (l = 1) and the unicycle with one trailer, K random starts and sequences of
N = 10 held moves (Te = 1, ``|u1| <= 2``, ``|u2| <= 1``; for the car ``|phi| <= 1.2`` all along,
seeded) are predicted by each candidate and compared with ``solve_ivp`` (DOP853,
``rtol = atol = 1e-13``) move by move: the largest absolute error over all states of all cases.
Then one ``predict_jacobian`` call (states at the 10 move ends and the 40 x 20 Jacobian) is timed
R times (median; in rounds, every candidate once per round in turn, so that the load of a shared
machine falls on all alike), and the build (construction and first call, which compiles) once.
Candidates:

- ``casadi-dop853 kK``: :class:`liealg.flows.field_model.FieldModel` (the DOP853 tableau in K fixed
  substeps per move, one CasADi SX function, each move's Jacobian by AD and the chain rule);
- ``casadi-dop853 k8 full-AD``: the same scheme, the Jacobian of the whole prediction by
  ``casadi.jacobian`` (what the chain rule replaces);
- ``casadi simpleRK4 k160``: CasADi's own fixed-step RK4 (``casadi.simpleRK``), expanded to SX;
- ``casadi cvodes``: ``casadi.integrator`` with CVODES (tolerances 1e-13), mapped over the moves,
  Jacobian by its forward sensitivities;
- ``scipy``: :class:`FieldModel` with ``method="scipy"`` (``solve_ivp`` with variational equations,
  per move), the fallback without CasADi;
- on the (2,4) chained system, ``exact`` (polynomial flows) against ``casadi-dop853 k8``.

The Jacobian of each FieldModel candidate is also compared with central differences of its
``predict`` (step 1e-6; the largest error relative to the largest entry).  Prints medians and the
ratio of each time to the default's.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np
import sympy as sp

from liealg.flows.field_model import DEFAULT_SUBSTEPS, FieldModel
from liealg.flows.independent_replay import replay
from liealg.models import car, chained, trailers

N = 10


def random_cases(system, count, seed=0):
    """``count`` pairs ``(x0, U)``; for the car the steering angle stays in [-1.2, 1.2]."""
    rng = np.random.default_rng(seed)
    steer = system.coords.index(sp.Symbol("phi", real=True)) if "phi" in map(str, system.coords) else None
    cases = []
    while len(cases) < count:
        x0 = rng.uniform(-1, 1, system.dimension)
        U = np.column_stack([rng.uniform(-2, 2, N), rng.uniform(-1, 1, N)])
        if steer is not None:
            x0[steer] = rng.uniform(-1.2, 1.2)
            if np.max(np.abs(x0[steer] + np.cumsum(U[:, 1]))) > 1.2:
                continue
        cases.append((x0, U))
    return cases


def reference(system, x0, U):
    """The states at the move ends by solve_ivp (DOP853, rtol = atol = 1e-13), move by move."""
    return replay(system, x0, U)["x"][1:]


def fd_error(model, x0, U, step=1e-6):
    """Largest |J - central differences| over the largest |J|."""
    X, J = model.predict_jacobian(x0, U)
    flat = U.ravel()
    fd = np.zeros_like(J)
    for c in range(flat.size):
        e = np.zeros_like(flat)
        e[c] = step
        fd[:, c] = (
            model.predict(x0, (flat + e).reshape(U.shape)) - model.predict(x0, (flat - e).reshape(U.shape))
        ).ravel() / (2 * step)
    return float(np.max(np.abs(J - fd)) / np.max(np.abs(J)))


class _Casadi:
    """Other CasADi constructions of the same prediction (``predict_jacobian`` only)."""

    def __init__(self, system, how):
        import casadi as ca

        base = FieldModel(system, method="casadi")
        x, u, s, z = base._move_sx[:4]
        n, m = base.n, base.m
        if how == "full-AD":
            step = ca.Function("step", [x, u, s], [z])
            X0, Us = ca.SX.sym("x0", n), ca.SX.sym("U", m, N)
            S, state, Xs = base._guard_sign(X0), X0, []
            for j in range(N):
                state = step(state, Us[:, j], S)
                Xs.append(state)
        else:
            env = {c: x[i] for i, c in enumerate(system.coords)}
            from liealg.flows.field_model import to_casadi

            rhs = sum(
                (u[i] * ca.vertcat(*[to_casadi(c, env) for c in Z]) for i, Z in enumerate(system.fields)),
                ca.DM.zeros(n, 1),
            )
            if how == "simpleRK4":
                rk = ca.simpleRK(ca.Function("f", [x, u], [rhs]), 160, 4)
                one = ca.Function("one", [x, u], [rk(x, u, 1.0)]).expand()
            else:
                one = ca.integrator(
                    "I", "cvodes", {"x": x, "p": u, "ode": rhs}, 0, 1, {"abstol": 1e-13, "reltol": 1e-13}
                )
                one = ca.Function("one", [x, u], [one(x0=x, p=u)["xf"]])
            X0, Us = ca.MX.sym("x0", n), ca.MX.sym("U", m, N)
            Xs = [one.mapaccum("acc", N)(X0, Us)]
        Xm = ca.horzcat(*Xs)
        self.fn = ca.Function("P", [X0, Us], [Xm, ca.jacobian(ca.vec(Xm), ca.vec(Us))])
        self.n = n

    def predict(self, x0, U):
        return np.array(self.fn(x0, U.T)[0]).T

    def predict_jacobian(self, x0, U):
        X, J = self.fn(x0, U.T)
        return np.array(X).T, np.array(J)


def build_and_check(label, build, cases, refs):
    """Build a candidate (and its first call), its largest error against the references, its Jacobian check."""
    start = time.perf_counter()
    model = build()
    model.predict_jacobian(*cases[0])
    build_s = time.perf_counter() - start
    err = max(float(np.max(np.abs(model.predict(x0, U) - R))) for (x0, U), R in zip(cases, refs))
    fd = fd_error(model, *cases[0]) if isinstance(model, FieldModel) else None
    return model, {"candidate": label, "max_error": err, "build_s": build_s, "jacobian_vs_fd": fd}


def interleaved_medians(models, repeats, cases):
    """Median time of one predict_jacobian call per model, timed in rounds (each model once per round, in turn)."""
    times = [[] for _ in models]
    for r in range(max(repeats)):
        x0, U = cases[r % len(cases)]
        for i, model in enumerate(models):
            if r < repeats[i]:
                t0 = time.perf_counter()
                model.predict_jacobian(x0, U)
                times[i].append(time.perf_counter() - t0)
    return [1e3 * statistics.median(t) for t in times]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cases", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=200)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    rows = []
    for name, system in (("car", car()), ("trailers(1)", trailers(1)), ("chained(4)", chained(4))):
        cases = random_cases(system, args.cases)
        refs = [reference(system, x0, U) for x0, U in cases]
        if name == "chained(4)":
            candidates = [
                ("exact", lambda: FieldModel(system), args.repeat),
                (f"casadi-dop853 k{DEFAULT_SUBSTEPS}", lambda: FieldModel(system, method="casadi"), args.repeat),
            ]
        else:
            candidates = [
                (f"casadi-dop853 k{k}", lambda k=k: FieldModel(system, method="casadi", substeps=k), args.repeat)
                for k in (4, 6, 8, 10, 12)
            ]
            candidates += [
                (f"casadi-dop853 k{DEFAULT_SUBSTEPS} full-AD", lambda: _Casadi(system, "full-AD"), args.repeat),
                ("casadi simpleRK4 k160", lambda: _Casadi(system, "simpleRK4"), max(5, args.repeat // 10)),
                ("casadi cvodes", lambda: _Casadi(system, "cvodes"), 5),
                ("scipy", lambda: FieldModel(system, method="scipy"), 5),
            ]
        built = [build_and_check(label, build, cases, refs) for label, build, _ in candidates]
        medians = interleaved_medians([model for model, _ in built], [repeat for _, _, repeat in candidates], cases)
        default = (
            medians[0]
            if name == "chained(4)"
            else medians[[label for label, _, _ in candidates].index(f"casadi-dop853 k{DEFAULT_SUBSTEPS}")]
        )
        for (_, row), ms in zip(built, medians):
            row.update(system=name, call_ms=ms, ratio_to_default=ms / default)
            rows.append(row)
            fd = "n/a" if row["jacobian_vs_fd"] is None else f"{row['jacobian_vs_fd']:.1e}"
            print(
                f"{name:12s} {row['candidate']:28s} max error {row['max_error']:8.1e}   call {ms:9.3f} ms "
                f"({row['ratio_to_default']:7.1f}x default)   build {row['build_s']:6.2f} s   J vs FD {fd}",
                flush=True,
            )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"cases": args.cases, "repeat": args.repeat, "N": N, "rows": rows}, fh, indent=2)


if __name__ == "__main__":
    main()
