"""Whether one target is reached with ``Nc`` moves: exact rational moves, a multistart search, a Groebner basis.

The search (:func:`_search`) is Levenberg-Marquardt (damped min-norm Gauss-Newton steps) on
``s(u) = target`` from seeded starts spread over scaled boxes ``[-s, s]^(m Nc)`` (``s = 1, 2, 4, 8``
by default: the witnesses of the trailers are moves of size 5 to 15), then continuation in the
target: dilated targets ``z0 + k (target - z0)`` (``k = 8, 4, 2``) solved from fresh starts and
followed back to ``k = 1``, and homotopies ``s(U0) -> target``, with an adaptive step.  It keeps its caps (starts,
iterations, the largest move, homotopies, a wall-clock cap) and checks its clock between flow evaluations, so it
stops cleanly at its own cap or at the caller's deadline; it returns a record of what it covered.

For polynomial flows: exact rational moves when fixing the moves of some inputs makes the rest
of ``s = target`` affine, else the search, whose result :mod:`liealg.profile.existence` certifies, and a
Groebner basis ``{1}`` of ``(s - target)`` (in a child process, with a time limit) for a target
that is not reached.  For enclosed flows: the search, then Krawczyk (or the residual).  For
numerical flows: the search on the fast flow, then Gauss-Newton on ``solve_ivp`` and the
``solve_ivp`` replay (:mod:`liealg.profile.casadi_flow`), whose residual is the one stated.
"""

from __future__ import annotations

import random
import time
from collections.abc import Sequence
from fractions import Fraction
from itertools import combinations

import numpy as np
import sympy as sp

from ..exact.polyring import row_echelon_fraction
from ..exact.qq import nullspace, solve_exact
from ..flows.held import PolynomialFlow
from .casadi_flow import REPLAY_METHOD, polish
from .data import ProfileSettings, TargetResult, exact_str, float_str
from .existence import krawczyk

__all__ = [
    "Clock",
    "levenberg_marquardt",
    "continuation",
    "exact_components",
    "target_exact",
    "numerical_witness",
    "target_search",
]

#: Residual on the search's flow under which a run counts as converged (exact / enclosed, numerical flows).
_RUN_TOL = {"exact": 1e-13, "validated": 1e-13, "numerical": 1e-12}
#: A search result this close is handed to Krawczyk / the solve_ivp polish.
_CANDIDATE = 1e-8


class Clock:
    """The search's own wall-clock cap and the caller's deadline (``time.perf_counter()``), whichever comes first."""

    def __init__(self, cap: float, deadline: float | None = None):
        self.start = time.perf_counter()
        own = self.start + cap
        self.by_deadline = deadline is not None and deadline < own
        self.stop = deadline if self.by_deadline else own
        self.cap = cap

    def over(self) -> bool:
        return time.perf_counter() > self.stop

    def why(self) -> str:
        return "at the deadline (time budget)" if self.by_deadline else f"at the {self.cap:g} s search cap"

    def seconds(self) -> float:
        return time.perf_counter() - self.start


class _Counted:
    """A flow whose evaluations are counted (a search states them)."""

    def __init__(self, flow):
        self.flow, self.kind, self.n, self.m, self.count = flow, flow.kind, flow.n, flow.m, 0

    def evaluate(self, U):
        self.count += 1
        return self.flow.evaluate(U)


def levenberg_marquardt(
    flow,
    target: np.ndarray,
    U0: np.ndarray,
    iterations: int = 60,
    tol: float = 1e-13,
    move_limit: float = np.inf,
    clock: Clock | None = None,
    max_step: float | None = None,
):
    """Levenberg-Marquardt on ``s(u) = target``: steps ``J^T (J J^T + mu I)^{-1} r``; returns ``(u, residual)``.

    At most ``iterations`` steps (one flow evaluation each); a step to ``max|u| > move_limit`` is
    rejected (and damped) without evaluation; ``max_step`` scales each step down to that max-norm
    (a trust region: the run stays near its start, where small moves are); the run stops when the
    residual (max-norm) is under ``tol``, when it stagnates (not halved in 10 steps), or when
    ``clock`` is over.
    """
    nc, m = U0.shape
    x = np.asarray(U0, float).ravel().copy()
    got = flow.evaluate(x.reshape(nc, m))
    if got is None or not np.all(np.isfinite(got[1])):
        return None, np.inf
    z, J = got
    r = target - z
    res = float(np.max(np.abs(r)))
    scale = max(float(np.max(np.sum(J * J, axis=1))), 1e-12)
    mu = 1e-3 * scale
    history = []
    eye = np.eye(len(r))
    for it in range(iterations):
        if res < tol or (clock is not None and clock.over()):
            break
        history.append(res)
        if it >= 15 and res > 0.5 * history[-11]:
            break  # stagnating: not converging to a solution from here
        try:
            step = J.T @ np.linalg.solve(J @ J.T + mu * eye, r)
        except np.linalg.LinAlgError:
            mu *= 4
            continue
        big = float(np.max(np.abs(step))) if step.size else 0.0
        if max_step is not None and big > max_step:
            step = step * (max_step / big)
        xn = x + step
        if not np.all(np.isfinite(xn)) or np.max(np.abs(xn)) > move_limit:
            mu *= 4
            continue
        g = flow.evaluate(xn.reshape(nc, m))
        rn = float(np.max(np.abs(target - g[0]))) if g is not None and np.all(np.isfinite(g[1])) else np.inf
        if rn < res:
            x, (z, J), res = xn, g, rn
            r = target - z
            mu = max(mu / 3, 1e-15 * scale)
        else:
            mu *= 4
            if mu > 1e16 * scale:
                break
    return x.reshape(nc, m), res


def continuation(
    flow,
    U: np.ndarray,
    source: Sequence,
    target: Sequence,
    clock: Clock | None = None,
    move_limit: float = np.inf,
    max_steps: int = 96,
):
    """Follow solutions of ``s(u) = (1 - l) source + l target`` from a solution ``U`` for ``source``.

    The step in ``l`` starts at 1/8, doubles after a success and halves after a failure (a corrector
    of 20 Levenberg-Marquardt iterations that does not reach ``1e-8``); gives up under 1/4096 or after
    ``max_steps`` corrector runs.  Returns ``(u, residual at the target, corrector runs)`` or
    ``(None, inf, runs)``.
    """
    a = np.array([float(c) for c in source])
    b = np.array([float(c) for c in target])
    X = np.asarray(U, float)
    lam, dl, runs, res = 0.0, 0.125, 0, np.inf
    while lam < 1.0:
        if runs >= max_steps or (clock is not None and clock.over()):
            return None, np.inf, runs
        nl = min(1.0, lam + dl)
        runs += 1
        Y, r = levenberg_marquardt(
            flow, (1 - nl) * a + nl * b, X, iterations=20, tol=1e-10, move_limit=move_limit, clock=clock
        )
        if Y is not None and r < _CANDIDATE:
            X, lam, res = Y, nl, r
            dl *= 2
        else:
            dl /= 2
            if dl < 1 / 4096:
                return None, np.inf, runs
    return X, res, runs


def _uniform(rng: random.Random, nc: int, m: int, box: float) -> np.ndarray:
    return np.array([[box * (2 * rng.random() - 1) for _ in range(m)] for _ in range(nc)])


def _into_domain(flow, U0: np.ndarray, tries: int = 4):
    """``U0``, halved up to ``tries`` times until the flow is defined along it (``None`` if never)."""
    for _ in range(tries + 1):
        got = flow.evaluate(U0)
        if got is not None and np.all(np.isfinite(got[1])):
            return U0
        U0 = U0 / 2
    return None


def _search(
    flow,
    target,
    nc: int,
    rng: random.Random,
    settings: ProfileSettings,
    extra_starts=(),
    deficient=False,
    deadline: float | None = None,
):
    """Multistart Levenberg-Marquardt over scaled boxes, then continuation in the target: ``(u, residual, record)``.

    ``extra_starts`` (e.g. the witness of ``Nc - 1`` moves and a zero move) are run first.  The
    seeded starts are drawn uniformly in ``[-s, s]^(m Nc)`` for ``s`` in ``settings.boxes`` in turn:
    ``settings.numerical_starts`` of them for numerical flows, ``settings.starts`` otherwise (each
    run twice, steps capped at 1 then free), one per box when the rank is below ``n``
    (``deficient``: the image is then a null set, and nothing else is tried).  A start along which
    the flow is undefined is halved, up to 4 times.  Then dilated targets (:func:`_dilated`) and
    homotopies ``s(U0) -> target`` from the starts of the smallest boxes.  Every loop checks the
    clock (``settings.search_seconds`` and ``deadline``) between flow evaluations.  The record
    states the caps, what was run, the evaluations, the time and why the search ended.
    """
    clock = Clock(settings.search_seconds, deadline)
    counted = _Counted(flow)
    tgt = np.array([float(c) for c in target])
    tol = _RUN_TOL.get(flow.kind, 1e-13)
    boxes = [float(b) for b in settings.boxes]
    count = settings.numerical_starts if flow.kind == "numerical" else settings.starts
    if deficient:
        count = min(count, len(boxes))
    homotopies = 0 if deficient else min(settings.homotopies, count)
    seeded = [(boxes[k % len(boxes)], _uniform(rng, nc, flow.m, boxes[k % len(boxes)])) for k in range(count)]
    starts = [("given", np.asarray(U, float)) for U in extra_starts] + seeded
    # exact and enclosed flows: steps capped at 1 first (small moves, inside the domain of e.g. the car), then free
    capped = flow.kind != "numerical"
    runs = ([(box, U0, 1.0) for box, U0 in starts] if capped else []) + [(box, U0, None) for box, U0 in starts]
    record = {
        "method": "Levenberg-Marquardt (damped min-norm Gauss-Newton) from each start, then continuation in the "
        "target from dilated targets z0 + k (target - z0) and homotopies s(U0) -> target (adaptive steps "
        "in the target, Levenberg-Marquardt corrector)",
        "flow": getattr(flow, "method", flow.kind),
        "boxes": [f"{b:g}" for b in boxes],
        "starts_planned": count,
        "extra_starts": len(extra_starts),
        "runs_planned": len(runs),
        "passes": "steps capped at 1, then free steps" if capped else "free steps",
        "max_iterations": settings.max_iterations,
        "move_limit": settings.move_limit,
        "run_tolerance": tol,
        "homotopies_planned": homotopies,
        "deficient_rank": bool(deficient),
        "cap_seconds": settings.search_seconds,
        "runs": 0,
        "runs_by_box": {},
        "best_by_box": {},
        "homotopies": 0,
        "homotopy_corrector_runs": 0,
    }
    best_u, best_res = None, np.inf
    stopped = None
    for box, U0, max_step in runs:
        if clock.over():
            stopped = clock.why()
            break
        U0 = _into_domain(counted, U0)
        if U0 is None:
            record["outside_domain"] = record.get("outside_domain", 0) + 1
            continue
        U, res = levenberg_marquardt(
            counted, tgt, U0, settings.max_iterations, tol, settings.move_limit, clock, max_step
        )
        key = box if box == "given" else f"{box:g}"
        record["runs"] += 1
        record["runs_by_box"][key] = record["runs_by_box"].get(key, 0) + 1
        if res < record["best_by_box"].get(key, np.inf):
            record["best_by_box"][key] = res
        if U is not None and res < best_res:
            best_u, best_res = U, res
        if best_res < tol:
            stopped = "solved"
            break
    if stopped is None and not deficient:
        best_u, best_res, stopped = _dilated(
            counted, flow, tgt, nc, rng, settings, tol, clock, record, best_u, best_res
        )
    if stopped is None:
        for _, U0 in sorted(seeded, key=lambda bu: bu[0])[:homotopies]:  # from the smallest boxes first
            if clock.over():
                stopped = clock.why()
                break
            U0 = _into_domain(counted, U0)
            got = counted.evaluate(U0) if U0 is not None else None
            if got is None:
                continue
            record["homotopies"] += 1
            U, res, steps = continuation(counted, U0, got[0], tgt, clock, settings.move_limit)
            record["homotopy_corrector_runs"] += steps
            if U is not None:
                U, res = levenberg_marquardt(counted, tgt, U, settings.max_iterations, tol, settings.move_limit, clock)
                if res < best_res:
                    best_u, best_res = U, res
            if best_res < tol:
                stopped = "solved"
                break
    if stopped is None:
        stopped = clock.why() if clock.over() else "all planned runs made"
    record["best_by_box"] = {k: float(f"{v:.3g}") for k, v in record["best_by_box"].items() if np.isfinite(v)}
    record.update(
        {
            "evaluations": counted.count,
            "seconds": round(clock.seconds(), 3),
            "stopped": stopped,
            "best_residual": float(f"{best_res:.3g}") if np.isfinite(best_res) else None,
        }
    )
    return best_u, best_res, record


def _dilated(counted, flow, tgt, nc, rng, settings, tol, clock, record, best_u, best_res):
    """Continuation in the target from dilated targets ``z0 + k (target - z0)``: ``(u, residual, stopped)``."""
    z0 = np.array([float(c) for c in flow.point])
    boxes = [float(b) for b in settings.boxes]
    record.update(
        {
            "dilations": [f"{k:g}" for k in settings.dilations],
            "dilation_starts": settings.dilation_starts,
            "dilation_runs": 0,
            "dilations_solved": 0,
            "dilations_followed": 0,
        }
    )
    for kappa in settings.dilations:
        far = z0 + kappa * (tgt - z0)
        for j in range(settings.dilation_starts):
            if clock.over():
                return best_u, best_res, clock.why()
            U0 = _into_domain(counted, _uniform(rng, nc, flow.m, boxes[j % len(boxes)]))
            if U0 is None:
                continue
            record["dilation_runs"] += 1
            U, res = levenberg_marquardt(counted, far, U0, settings.max_iterations, tol, settings.move_limit, clock)
            if U is None or res >= _CANDIDATE:
                continue
            record["dilations_solved"] += 1
            X, _, steps = continuation(counted, U, far, tgt, clock, settings.move_limit)
            record["homotopy_corrector_runs"] += steps
            if X is None:
                continue
            record["dilations_followed"] += 1
            X, res = levenberg_marquardt(counted, tgt, X, settings.max_iterations, tol, settings.move_limit, clock)
            if res < best_res:
                best_u, best_res = X, res
            if best_res < tol:
                return best_u, best_res, "solved"
    return best_u, best_res, None


def search_summary(record: dict) -> str:
    """One line saying what a search record covered (the ``coverage`` of an undecided target)."""
    boxes = ", ".join(record["boxes"])
    by_box = ", ".join(
        f"{n} in [-{k}, {k}]" if k != "given" else f"{n} from given starts" for k, n in record["runs_by_box"].items()
    )
    text = (
        f"{record['runs']} of {record['runs_planned']} Levenberg-Marquardt runs ({record['passes']}; "
        f"starts uniform in [-s, s]^(m Nc), s = {boxes}: {by_box or 'none'}; <= {record['max_iterations']} "
        f"iterations each, |u| <= {record['move_limit']:g})"
    )
    if record.get("dilations"):
        text += (
            f", continuation in the target from z0 + k (target - z0), k = {', '.join(record['dilations'])} "
            f"({record['dilation_runs']} runs, {record['dilations_solved']} solved, {record['dilations_followed']} "
            f"followed back to k = 1)"
        )
    if record["homotopies_planned"]:
        text += f", {record['homotopies']} of {record['homotopies_planned']} target homotopies s(U0) -> target"
    elif record["deficient_rank"]:
        text += ", no homotopy (rank < n)"
    best = record["best_residual"]
    text += (
        f"; {record['evaluations']} flow evaluations in {record['seconds']:g} s, ended: {record['stopped']}"
        f"; best residual {best if best is not None else 'none (no start in the domain)'}"
    )
    return text


def _tdeg(p) -> int:
    return max((sum(mon) for mon in p.monoms()), default=0) if p else 0


def _exact_affine_witness(flow: PolynomialFlow, target: Sequence, nc: int, rng: random.Random, tries: int = 3):
    """Exact rational moves: fix the moves of some inputs so that the rest of ``s = target`` is affine.

    For each proper subset ``I`` of the inputs: the equations involving only the moves of ``I``
    must be linear in them (solved with random rational free values); the others, after
    substitution, must be affine in the remaining moves (solved exactly).  Verified by exact
    evaluation.  Returns ``(U, inputs_fixed)`` or ``None``.
    """
    m = flow.m
    R, s = flow.polys(nc)
    gens = R.gens[:-1]
    tgt = [Fraction(int(sp.Rational(c).p), int(sp.Rational(c).q)) for c in target]
    eqs = [p - R(sp.QQ(t.numerator, t.denominator)) for p, t in zip(s, tgt)]

    def used(p):
        return {k for k in range(len(gens)) if p.degree(gens[k]) > 0}

    subsets = [()] + [c for r in range(1, m) for c in combinations(range(m), r)]
    for inputs in subsets:
        F = [j * m + i for j in range(nc) for i in inputs]
        Fset = set(F)
        only_f = [p for p in eqs if used(p) <= Fset]
        if any(_tdeg(p) > 1 for p in only_f if p):
            continue
        rest = [p for p in eqs if not used(p) <= Fset]
        for _ in range(tries if F else 1):
            values = {}
            if F:
                # linear system in F: random values for non-pivot columns
                rows = [[Fraction(0)] * (len(F) + 1) for _ in only_f]
                for r, p in enumerate(only_f):
                    for monom, coeff in p.terms():
                        c = Fraction(int(coeff.numerator), int(coeff.denominator))
                        ks = [k for k, e in enumerate(monom) if e]
                        if not ks:
                            rows[r][-1] -= c
                        else:
                            rows[r][F.index(ks[0])] += c
                red, piv = row_echelon_fraction(rows) if rows else ([], [])
                if len(F) in piv:
                    break  # inconsistent
                vals = [None] * len(F)
                for col in range(len(F)):
                    if col not in piv:
                        vals[col] = Fraction(rng.randint(-9, 9) or 1, rng.randint(1, 4))
                for r in reversed(range(len(piv))):
                    col = piv[r]
                    vals[col] = red[r][-1] - sum(red[r][c] * vals[c] for c in range(len(F)) if c != col and red[r][c])
                values = {F[k]: vals[k] for k in range(len(F))}
            point = [None] * len(gens)
            for k, v in values.items():
                point[k] = v
            free = [k for k in range(len(gens)) if k not in Fset]
            A, b, ok, special = [], [], True, []
            for p in rest:
                q = p
                for k, v in values.items():
                    q = q.subs(gens[k], sp.QQ(v.numerator, v.denominator))
                if _tdeg(q) > 1:
                    special.append(p)
                    if len(special) > 1 or not values:
                        ok = False
                        break
                    continue
                row = [Fraction(0)] * len(free)
                const = Fraction(0)
                for monom, coeff in q.terms():
                    c = Fraction(int(coeff.numerator), int(coeff.denominator))
                    ks = [k for k, e in enumerate(monom) if e]
                    if not ks:
                        const += c
                    else:
                        row[free.index(ks[0])] += c
                A.append(row)
                b.append(-const)
            if not ok:
                break
            sol = solve_exact(A, b) if A else [Fraction(0)] * len(free)
            if sol is None:
                continue
            if special:
                # one equation is not affine: move along the solutions of the affine ones, then dilate the
                # fixed moves so that it holds (exact when it is homogeneous of degree 1 in them; checked below)
                null = (
                    nullspace(A, len(free))
                    if A
                    else [[Fraction(int(i == j)) for j in range(len(free))] for i in range(len(free))]
                )
                if not null:
                    continue
                coef = [Fraction(rng.randint(-5, 5) or 1, rng.randint(1, 3)) for _ in null]
                sol = [x + sum(c * v[i] for c, v in zip(coef, null)) for i, x in enumerate(sol)]
                k_eq = eqs.index(special[0])
                full = dict(values)
                full.update(zip(free, sol))
                args = [sp.QQ(full[k].numerator, full[k].denominator) for k in range(len(gens))] + [sp.QQ(0)]
                val = s[k_eq](*args)
                if val == 0 or tgt[k_eq] == 0:
                    continue
                kappa = tgt[k_eq] / Fraction(int(val.numerator), int(val.denominator))
                for k in values:
                    point[k] = values[k] * kappa
            for k, v in zip(free, sol):
                point[k] = v
            U = [[point[j * m + i] for i in range(m)] for j in range(nc)]
            z, _ = flow.evaluate_exact(U)
            if z == tgt:
                return U, inputs
            for k, v in values.items():
                point[k] = v
    return None


_JOB: tuple | None = None


def _groebner_job(queue) -> None:
    from sympy.polys.groebnertools import groebner

    R, s, tgt = _JOB
    gens = [g for g in (p - R(t) for p, t in zip(s, tgt)) if g]
    basis = groebner(gens, R, method="buchberger")
    queue.put([str(g.as_expr()) for g in basis])


def _groebner_with_timeout(flow: PolynomialFlow, nc: int, target: Sequence, seconds: float):
    """Reduced Groebner basis (grevlex) of ``(s - target)`` over ``QQ`` in the control ring.

    Computed in a forked child process stopped after ``seconds``; ``None`` when it did not finish.
    """
    import multiprocessing as mp
    import queue as queue_mod

    from sympy import QQ
    from sympy.polys.orderings import grevlex
    from sympy.polys.rings import ring

    global _JOB
    R0, s0 = flow.polys(nc)
    R, *_ = ring(R0.symbols[:-1], QQ, grevlex)  # the flow's Dummy generators, without t
    s = [R.from_dict({mon[:-1]: c for mon, c in p.terms()}) if p else R.zero for p in s0]
    tgt = [QQ(int(sp.Rational(c).p), int(sp.Rational(c).q)) for c in target]
    _JOB = (R, s, tgt)
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    proc = ctx.Process(target=_groebner_job, args=(q,), daemon=True)
    proc.start()
    try:
        return q.get(timeout=seconds)
    except queue_mod.Empty:
        return None
    finally:
        if proc.is_alive():
            proc.terminate()
        proc.join(1)
        _JOB = None


def exact_components(target: Sequence):
    """The components as exact rationals (a decimal ``Float`` as the decimal it prints), or ``None``."""
    out = []
    for c in target:
        c = sp.sympify(c)
        if c.is_Rational:
            out.append(c)
        elif c.is_Float:
            out.append(sp.Rational(str(c)))
        else:
            return None
    return out


def _groebner_seconds(settings: ProfileSettings, deadline: float | None) -> float:
    if deadline is None:
        return settings.groebner_seconds
    return max(0.0, min(settings.groebner_seconds, deadline - time.perf_counter()))


def target_exact(flow, target, nc, rng, settings, rank, deadline: float | None = None, extra_starts=()) -> TargetResult:
    """Whether exact (polynomial) flows reach ``target`` with ``nc`` moves: exact rational moves, else the search.

    Exact moves where the equations are affine in some inputs' moves (the others fixed at random
    rationals); else the multistart search with Krawczyk's test, and a Groebner basis ``{1}`` that
    proves the target unreachable.
    """
    strs = [str(c) for c in target]
    exact = exact_components(target)
    if exact is not None:
        hit = _exact_affine_witness(flow, exact, nc, rng)
        if hit is not None:
            U, inputs = hit
            how = (
                (
                    "fixed the moves of input(s) "
                    + ", ".join(str(i + 1) for i in inputs)
                    + " (random rationals on the linear "
                    "equations they alone enter), solved the remaining affine equations exactly (and, when one "
                    "equation "
                    "is not affine, dilated the fixed moves to satisfy it)"
                )
                if inputs
                else "s - target is affine in the controls: solved exactly"
            )
            return TargetResult(
                strs,
                True,
                certificate={
                    "kind": "exact-witness",
                    "strength": "exact",
                    "method": how,
                    "replayed": "s(u) == target exactly (rational arithmetic)",
                },
                witness={"u": [[exact_str(c) for c in u] for u in U], "strength": "exact"},
            )
    # rank < n: Sard, not a certificate for one target; try the numerical search + Krawczyk
    U, res, record = _search(
        flow, target, nc, rng, settings, extra_starts, deficient=rank["rank"] < flow.n, deadline=deadline
    )
    if U is not None and res < _CANDIDATE:
        cert = krawczyk(flow, target, U)
        if cert is not None:
            cert["certificate"]["found_by"] = "the search: " + search_summary(record)
            return TargetResult(strs, True, certificate=cert["certificate"], witness=cert["witness"], search=record)
    gb = None
    seconds = _groebner_seconds(settings, deadline)
    if exact is not None and seconds > 0:
        gb = _groebner_with_timeout(flow, nc, exact, seconds)
        if gb == ["1"]:
            return TargetResult(
                strs,
                False,
                certificate={
                    "kind": "groebner",
                    "strength": "exact",
                    "groebner_basis": gb,
                    "method": "sympy buchberger, grevlex",
                },
                search=record,
            )
    if U is not None and res < settings.tolerance:
        return TargetResult(
            strs,
            True,
            certificate={"kind": "residual", "strength": "numerical", "residual": f"{res:.3g}"},
            witness={"u": [[float_str(c) for c in u] for u in U], "strength": "numerical", "residual": f"{res:.3g}"},
            search=record,
        )
    gb_text = (
        "the Groebner basis is not {1} (complex solutions exist)"
        if gb
        else f"no Groebner basis within {seconds:g} s"
        if exact is not None
        else "the target is not rational"
    )
    record["groebner"] = gb_text
    return TargetResult(
        strs, None, coverage=f"no exact affine witness; {search_summary(record)}; {gb_text}", search=record
    )


def numerical_witness(flow, target, U, settings, how: str, record: dict | None, deadline=None):
    """Polish ``U`` on ``solve_ivp`` and replay it: a numerical :class:`TargetResult`, or ``None`` (replay too far)."""
    tgt = np.array([float(c) for c in target])
    U, replayed = polish(flow, tgt, U, deadline=deadline)
    if record is not None:
        record["replay_residual"] = float(f"{replayed:.3g}") if np.isfinite(replayed) else None
    if not replayed < settings.replay_tolerance:
        return None
    text = f"{replayed:.3g}"
    return TargetResult(
        [str(c) for c in target],
        True,
        certificate={
            "kind": "residual",
            "strength": "numerical",
            "residual": text,
            "replay": REPLAY_METHOD,
            "method": how,
        },
        witness={
            "u": [[float_str(c) for c in u] for u in U],
            "strength": "numerical",
            "residual": text,
            "replayed": REPLAY_METHOD,
        },
        search=record,
    )


def target_search(
    flow, target, nc, rng, settings, rank, deadline: float | None = None, extra_starts=()
) -> TargetResult:
    """Whether enclosed or numerical flows reach ``target`` with ``nc`` moves: the search, then its evidence.

    A candidate found by the multistart search is certified by Krawczyk's test (enclosed flows) or polished
    and replayed on ``solve_ivp`` (:func:`numerical_witness`); else the target is undecided, with the search
    stated.
    """
    strs = [str(c) for c in target]
    U, res, record = _search(
        flow, target, nc, rng, settings, extra_starts, deficient=rank["rank"] < flow.n, deadline=deadline
    )
    if U is not None and res < _CANDIDATE and flow.kind == "validated":
        cert = krawczyk(flow, target, U)
        if cert is not None:
            cert["certificate"]["found_by"] = "the search: " + search_summary(record)
            return TargetResult(strs, True, certificate=cert["certificate"], witness=cert["witness"], search=record)
    if U is not None and res < _CANDIDATE:
        where = "Krawczyk test failed; " if flow.kind == "validated" else ""
        how = where + f"the search on {record['flow']} flows, then Gauss-Newton on solve_ivp: {search_summary(record)}"
        got = numerical_witness(flow, target, U, settings, how, record, deadline)
        if got is not None:
            return got
    replay = record.get("replay_residual")
    extra = f"; the best run replayed by solve_ivp to {replay}" if replay is not None else ""
    return TargetResult(
        strs,
        None,
        coverage=f"{search_summary(record)}{extra}; no certificate of unreachability for these flows",
        search=record,
    )
