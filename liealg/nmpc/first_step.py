"""The first NMPC step of a closed loop: a search over many starts (the first problem has several minima)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .reference import flow_float, homogeneous_norm
from .settings import MULTISTART, NMPCSettings, paper_settings  # noqa: F401  (paper_settings: the doctests)
from .solver import Problem, SolveReport, lapack_dposv, levenberg_marquardt, make_problem, refine_plan

__all__ = ["FirstSearch", "first_search", "search_starts", "steering_starts", "STEERING_STEPS"]


@dataclass
class FirstSearch:
    """What the first-step search of a closed loop tried and found (:func:`first_search`)."""

    starts: int
    """Initial plans tried: the zero plan, the exact-steering plans, the seeded random plans (and the
    continuation plans and those of the inner searches, with continuation)."""
    distinct_minima: int
    """Distinct local minima among the refined plans (costs differing by more than 1e-7, relative)."""
    best_cost: float
    """Cost of the plan returned (the lowest feasible one)."""
    seconds: float
    """Wall time of the whole search."""
    minima: list = field(default_factory=list)
    """Costs of the distinct refined minima, lowest first."""


def _search_scales(s: NMPCSettings, e: np.ndarray) -> np.ndarray:
    """Move scales of the random starts: the input bounds, or multiples of the homogeneous norm of
    the error (chained system), or 1 (a user's model without input bounds)."""
    if s.u_max is not None:
        return np.asarray(s.u_max, dtype=float)
    if s.m != 2:
        return np.ones(s.m)
    a = max(homogeneous_norm(e), 1e-3) / s.Te
    return np.array([2.0 * a, 2.0 * a])


def search_starts(x0: Sequence[float], y_d: Sequence[float], s: NMPCSettings, count: int, seed: int) -> list:
    """``count`` seeded random initial plans (shape ``(Nc, m)``) for the first-step search.

    A move along the chained system needs a size ``~ |e_k|^{1/(k-1)}`` to correct an error ``e_k``
    (homogeneity, :func:`homogeneous_norm`); the scale is the bound on ``(v, w)`` if any, else twice
    the homogeneous norm of the error ``x0 - y_d``.  The plans cycle through four kinds, so that
    small and large excursions are both tried: uniform in the box of half-width 1, 1/2 and 1/4
    times the scale, and every move at 0.9 times the scale with random signs (near a corner of
    the box, as a plan with bounds active is).

    Examples
    --------
    >>> p = search_starts([0, 0, 0, 0, 1], [0] * 5, paper_settings(2), 6, seed=0)
    >>> len(p), p[0].shape, bool(max(np.abs(q).max() for q in p) <= 2)
    (6, (5, 2), True)
    """
    rng = np.random.default_rng(seed)
    e = np.asarray(x0, dtype=float) - np.asarray(y_d, dtype=float)
    lim = _search_scales(s, e)
    out = []
    for i in range(count):
        kind = i % 4
        if kind == 3:  # near a corner: every move near a bound (bang-bang), random signs
            out.append(rng.choice((-0.9, 0.9), size=(s.Nc, s.m)) * lim)
        else:
            out.append(rng.uniform(-1, 1, size=(s.Nc, s.m)) * lim * (1.0, 0.5, 0.25)[kind])
    return out


def _explore(prob: Problem, z0: np.ndarray, s: NMPCSettings, iterations: int):
    """At most ``iterations`` LM iterations from ``z0`` on the box of ``(v, w)`` (state bounds ignored),
    stopped at the relative tolerance ``s.first_tol``: a plan near the bottom of its basin."""
    lb, ub = prob.bounds
    z, _, _, it = levenberg_marquardt(prob, z0, lb, ub, iterations, max(s.tol, s.first_tol))
    return z, it


def _lowest(pool: list, count: int) -> list:
    """The ``count`` lowest plans of ``pool`` (items ``((infeasible, cost), z)``) by cost, feasible or
    not (SLSQP repairs a plan that violates a state bound), the lowest feasible one among them,
    duplicates dropped."""
    order = sorted(pool, key=lambda item: item[0][1])
    first_ok = next((i for i, item in enumerate(order) if not item[0][0]), None)
    if first_ok is not None and first_ok >= count > 0:
        order.insert(count - 1, order.pop(first_ok))
    chosen: list = []
    for key, z in order:
        if len(chosen) >= count:
            break
        if any(
            abs(key[1] - k[1]) <= 1e-9 * max(abs(k[1]), 1e-300) and np.allclose(z, c, rtol=1e-6, atol=1e-9)
            for k, c in chosen
        ):
            continue
        chosen.append((key, z))
    return chosen


#: Common values ``a`` of the ``v`` moves of the steering starts (:func:`steering_starts`).
STEERING_STEPS = (0.25, 0.5, 1.0)


def steering_starts(x0: Sequence[float], y_d: Sequence[float], s: NMPCSettings) -> list:
    """Initial plans built from exact steering (Proposition 1), for ``Nc >= n``.

    For ``m = n, ..., min(Nc, n + 3)`` moves and each step ``a`` of :data:`STEERING_STEPS`, the
    ``m``-move steering of :func:`liealg.chained.steering.steer_float` from ``x0`` to ``y_d`` (first
    ``m - 1`` moves of ``v`` equal to ``a``, computed here in floats by :func:`_steer_moves`),
    followed by zero moves and clipped to the bounds on ``(v, w)``: plans that reach the target,
    whose basins hold low minima of the first problem.

    Examples
    --------
    >>> len(steering_starts([0, 0, 0, 0, 1], [0] * 5, paper_settings(1, Nc=6)))
    6
    >>> steering_starts([0, 0, 0, 0, 1], [0] * 5, paper_settings(1, Nc=4))
    []
    """
    if s.Nc < s.n:
        return []
    out = []
    for m in range(s.n, min(s.Nc, s.n + 3) + 1):
        for a in STEERING_STEPS:
            moves = _steer_moves(x0, y_d, m, a * s.Te)
            if moves is None:
                continue
            plan = np.zeros((s.Nc, 2))
            plan[:m] = moves / s.Te
            if s.u_max is not None:
                plan = np.clip(plan, -np.asarray(s.u_max), np.asarray(s.u_max))
            out.append(plan)
    return out


def _steer_moves(x0, y_d, m: int, a: float):
    """The ``m`` unit-time moves ``(v, w)`` of :func:`liealg.chained.steering.steer_float` from ``x0`` to ``y_d``
    with the ``v`` moves ``(a, ..., a, s_1 - (m-1) a)`` (``None`` if that ``v`` makes the map
    ``w -> (s_2..s_n)`` rank deficient).  The same construction in floats, without the exact
    machinery that :mod:`liealg.chained.steering` imports (sympy): for fixed ``v`` the endpoint from the
    identity is linear in ``w``, its columns the endpoints of ``(v, e_j)``."""
    from ..chained.group import group_inverse, group_product

    rel = np.array(group_product(group_inverse([float(c) for c in x0]), [float(c) for c in y_d]), dtype=float)
    n = len(rel)
    v = np.full(m, float(a))
    v[-1] = rel[0] - (m - 1) * a
    cols = []
    for j in range(m):
        x = np.zeros(n)
        for i in range(m):
            x = flow_float(x, v[i], 1.0 if i == j else 0.0)
        cols.append(x[1:])
    A = np.array(cols).T
    if np.linalg.matrix_rank(A) < n - 1:
        return None
    w = np.linalg.lstsq(A, rel[1:], rcond=None)[0]
    moves = np.column_stack([v, w])
    return moves if np.all(np.isfinite(moves)) else None


def first_search(
    x0: Sequence[float],
    y_d: Sequence[float],
    s: NMPCSettings,
    starts: int | None = None,
    explore: int | None = None,
    refine: int | None = None,
    seed: int | None = None,
    continuation: bool | None = None,
    extra: Sequence | None = None,
    model=None,
):
    """The first NMPC optimisation of a closed loop, searched over many starts (issue 10, point 6).

    The first problem is nonconvex with several local minima (there is no previous plan to
    warm-start from).  The search:

    1. the starts: the zero plan, the exact-steering plans of :func:`steering_starts` (when
       ``Nc >= n`` and ``s.first_steering``), ``starts`` seeded random plans (:func:`search_starts`)
       and, with *continuation in Nc* (``s.first_continuation``, off by default), the best plan
       found for ``Nc - 1`` (by this same search, recursively) padded with its last move (the
       moves after ``Nc - 1`` are held at the last one, so it has the same cost in the ``Nc``
       problem and the best cost never increases with ``Nc``);
    2. each start explored by at most ``explore`` Levenberg-Marquardt iterations on the box of
       ``(v, w)`` (state bounds ignored), stopped at the loose relative tolerance ``s.first_tol``:
       a cost after a few iterations predicts the basin poorly, near the bottom of it well;
    3. the ``refine`` lowest explored plans of the random starts, and the ``refine`` lowest of the
       others (by cost, feasible or not, the lowest feasible one among them; duplicates dropped),
       are solved to convergence (LM, then SLSQP when a state bound is
       violated: a plan that violates the bounds on the prediction is repaired); the lowest
       feasible wins.

    Parameters
    ----------
    x0, y_d : sequences of n floats
        Model state and desired output, as for :func:`solve`.
    s : NMPCSettings
        Its random starts (:meth:`NMPCSettings.random_starts`: ``multistart``, or 24, or 8 once
        ``Nc >= n + 3``; 24 on a user's model, which has no steering starts), ``first_explore``,
        ``first_refine``, ``first_continuation`` and ``seed`` are the defaults of the arguments below.
    starts, explore, refine, seed, continuation : optional
        Overrides of those settings (a wide reference search uses many more starts).
    extra : sequence of plans, optional
        Further starts, each of at most ``Nc`` moves (a shorter plan is padded with its last
        move, which keeps its cost).
    model : FieldModel, optional
        A user's model (as for :func:`solve`); the exact-steering starts are the chained system's
        and are left out.

    Returns
    -------
    (SolveReport, FirstSearch)
        The report of the winning plan (iterations, evaluations, flops and seconds summed over the
        whole search) and what the search tried.

    Examples
    --------
    >>> rep, fs = first_search([0, 0, 0, 0, 1], [0] * 5, paper_settings(1, Nc=2))
    >>> rep.success, fs.best_cost == rep.cost, fs.starts >= 2
    (True, True, True)
    """
    lapack_dposv()
    t0 = time.perf_counter()
    if starts is not None:
        count = int(starts)
    elif model is None:
        count = s.random_starts()
    else:  # no steering starts on a user's model: the full count
        count = MULTISTART if s.multistart is None else int(s.multistart)
    explore = s.first_explore if explore is None else int(explore)
    refine = s.first_refine if refine is None else max(int(refine), 1)
    seed = s.seed if seed is None else int(seed)
    continuation = s.first_continuation if continuation is None else bool(continuation)
    prob = make_problem(x0, y_d, s, model)
    lb, ub = prob.bounds
    candidates = [np.zeros(s.m * s.Nc)]
    inner = None
    if continuation and s.Nc >= 2:
        from dataclasses import replace

        inner = first_search(
            x0,
            y_d,
            replace(s, Nc=s.Nc - 1),
            starts=count,
            explore=explore,
            refine=refine,
            seed=seed,
            continuation=True,
            model=model,
        )
        u = inner[0].u
        candidates.append(np.vstack([u, u[-1:]]).ravel())
    for plan in extra or []:
        plan = np.asarray(plan, dtype=float).reshape(-1, s.m)
        candidates.append(np.vstack([plan] + [plan[-1:]] * (s.Nc - len(plan))).ravel())
    if s.first_steering and model is None:
        candidates += [p.ravel() for p in steering_starts(x0, y_d, s)]
    structured = len(candidates)
    candidates += [p.ravel() for p in search_starts(x0, y_d, s, count, seed)]
    iters = 0
    pool = []
    for z0 in candidates:
        z, it = _explore(prob, z0, s, explore)
        iters += it
        pool.append(((prob.violation(z) > 1e-6, prob.cost_of(z)), z))
    # the structured starts (zero, continuation, steering) compete among themselves: an explored
    # cost after a few iterations predicts the basin poorly, and they are few
    chosen_structured = _lowest(pool[:structured], refine)
    pool = pool[structured:]
    chosen = _lowest(pool, refine) + chosen_structured
    results = []
    for _, z in chosen:
        z, c, status, viol, stage, it = refine_plan(prob, z, s)
        iters += it
        results.append(((viol > 1e-6, c), z, status, viol, stage))
    results.sort(key=lambda item: item[0])
    (_, c), z, status, viol, stage = results[0]
    minima: list = []
    for (bad, cost_), *_ in results:
        if not bad and not any(abs(cost_ - m) <= 1e-7 * max(abs(m), 1e-300) for m in minima):
            minima.append(cost_)
    nfev, njev, flops = prob.nfev, prob.njev, prob.flops
    ntried = len(candidates)
    if inner is not None:
        rep_in, fs_in = inner
        iters += rep_in.iterations
        nfev, njev, flops = nfev + rep_in.nfev, njev + rep_in.njev, flops + rep_in.flops
        ntried += fs_in.starts
    seconds = time.perf_counter() - t0
    rep = SolveReport(
        u=z.reshape(s.Nc, s.m),
        cost=c,
        status=status,
        success=(status == "converged" and viol <= 1e-6),
        iterations=iters,
        nfev=nfev,
        njev=njev,
        seconds=seconds,
        method=f"{stage}, first-step search({ntried} starts)",
        flops=flops,
        violation=viol,
    )
    return rep, FirstSearch(
        starts=ntried, distinct_minima=len(minima), best_cost=c, seconds=seconds, minima=sorted(minima)
    )
