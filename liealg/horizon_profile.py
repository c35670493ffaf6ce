"""The horizon profile of any driftless system: for Nc = 1, 2, ... held moves, rank and reachability.

The question of Proposition 1 asked of a user's system ``z' = sum_i u_i Z_i(z)``: with ``Nc`` held
moves of ``Te = 1`` from a point ``z0``, what is the generic rank of the endpoint map
``s : R^{m Nc} -> R^n``, and which targets does it reach?  Each answer carries its strength:

- ranks: ``exact`` (exact rank of the exact Jacobian at rational controls, polynomial flows),
  ``validated`` (a minor whose ball excludes 0, enclosed flows), ``numerical`` (singular values,
  the margin ``sigma_r / sigma_{r+1}`` stated).  A rank at a point is a lower bound of the generic
  rank; ``min(n, m Nc)`` is an upper bound; for polynomial flows a deficient rank is certified as
  the rank over ``QQ(u)``;
- targets reached: exact rational moves (polynomial flows, when fixing the moves of some inputs
  makes the remaining equations affine), a Krawczyk certificate that an exact solution lies
  within a stated radius of the printed moves (polynomial and enclosed flows), or the residual
  (numerical flows);
- targets not reached: a reduced Groebner basis ``{1}`` of ``(s - target)`` over ``QQ`` (polynomial
  flows), or ``reached = None`` and the search that was made.

For the (2,n) chained system given as fields (at the origin), rows come from
:func:`liealg.reachability.horizon_row`, so the profile is that of ``verify horizon --n``.

This module drives the rows; the pieces are :mod:`liealg.profile_data` (the records),
:mod:`liealg.profile_targets` (the default targets), :mod:`liealg.profile_ranks` (the ranks),
:mod:`liealg.witness_search` (one target: exact moves, search, Groebner) and
:mod:`liealg.krawczyk` (the existence test); their public names are importable from here.
"""
from __future__ import annotations

import random
import time
from typing import Sequence

import numpy as np
import sympy as sp

from .fields import DriftlessSystem
from .flows import held_flow
from .krawczyk import krawczyk
from .profile_data import STRENGTH_ORDER  # noqa: F401 -- importable from here, as before the split
from .profile_data import Profile, ProfileRow, ProfileSettings, TargetResult, _dec
from .profile_ranks import _rank_ball_or_numerical, _rank_exact
from .profile_targets import as_chained, default_targets, top_layer_directions
from .reachability import estimate_seconds as chained_estimate
from .reachability import horizon_row
from .witness_search import _continuation, _gauss_newton, _target_exact, _target_search

__all__ = [
    "ProfileSettings",
    "TargetResult",
    "ProfileRow",
    "Profile",
    "as_chained",
    "top_layer_directions",
    "default_targets",
    "krawczyk",
    "profile_row",
    "horizon_profile",
    "estimate_seconds",
]

# ---------------------------------------------------------------------------------------------
# rows and the profile
# ---------------------------------------------------------------------------------------------


def _chained_row(n: int, nc: int, rng: random.Random, flow, targets, settings, trng) -> ProfileRow:
    hr = horizon_row(n, nc, rng)
    results = []
    en = [0] * (n - 1) + [1]
    for target in targets:
        if [sp.sympify(c) for c in target] == en:
            cert = dict(hr.certificate)
            cert["strength"] = "exact" if hr.hardest_reachable is not None else None
            if hr.hardest_reachable:
                wit = {"u": [[v, w] for v, w in zip(hr.witness["v"], hr.witness["w"])], "strength": "exact",
                       "replayed": hr.witness["replayed"]}
                results.append(TargetResult([str(c) for c in target], True, certificate=cert, witness=wit))
            else:
                results.append(TargetResult([str(c) for c in target], hr.hardest_reachable, certificate=cert,
                                            coverage=None if hr.hardest_reachable is not None else "undecided"))
        else:
            results.append(_target_exact(flow, target, nc, trng, settings, {"rank": hr.jacobian_rank}))
    rank = dict(hr.jacobian)
    rank.update({"strength": "exact", "source": "liealg.reachability.horizon_row (as verify horizon --n)"})
    return ProfileRow(nc, hr.jacobian_rank, "exact", rank, results, onto=hr.surjective, notes=list(hr.notes))


def _continue_from_reached(flow, targets, results, settings) -> None:
    """For undecided targets, continue from the witnesses of reached targets of the same row."""
    for k, res in enumerate(results):
        if res.reached is not None:
            continue
        for j, other in enumerate(results):
            if other.reached is not True or other.witness is None:
                continue
            U0 = np.array([[float(sp.Rational(c)) if "/" in c else float(c) for c in u] for u in other.witness["u"]])
            U, r = _continuation(flow, U0, targets[j], targets[k])
            if U is None:
                continue
            U, r = _gauss_newton(flow, np.array([float(c) for c in targets[k]]), U)
            if r >= settings.tolerance and r >= 1e-8:
                continue
            cert = krawczyk(flow, targets[k], U) if flow.kind != "numerical" else None
            strs = [str(c) for c in targets[k]]
            how = f"continuation in the target from the witness of target {j + 1}"
            if cert is not None:
                cert["certificate"]["found_by"] = how
                results[k] = TargetResult(strs, True, certificate=cert["certificate"], witness=cert["witness"])
                break
            if r < settings.tolerance:
                results[k] = TargetResult(strs, True,
                                          certificate={"kind": "residual", "strength": "numerical", "residual": f"{r:.3g}",
                                                       "method": how + "; Gauss-Newton"},
                                          witness={"u": [[_dec(c) for c in u] for u in U], "strength": "numerical",
                                                   "residual": f"{r:.3g}"})
                break


def profile_row(flow, nc: int, targets: list, settings: ProfileSettings, chained_n: int | None = None,
                chained_rng: random.Random | None = None) -> ProfileRow:
    """The row of ``nc`` moves: rank and one :class:`~liealg.profile_data.TargetResult` per target."""
    start = time.perf_counter()
    rng = random.Random(f"{settings.seed}:profile:{nc}")
    if chained_n is not None:
        row = _chained_row(chained_n, nc, chained_rng, flow, targets, settings, rng)
    else:
        if flow.kind == "exact":
            rank = _rank_exact(flow, nc, rng, settings)
            kind = "exact"
        else:
            kind, rank = _rank_ball_or_numerical(flow, nc, rng, settings)
        results = []
        for target in targets:
            if flow.kind == "exact":
                results.append(_target_exact(flow, target, nc, rng, settings, rank))
            else:
                results.append(_target_search(flow, target, nc, rng, settings, rank))
        _continue_from_reached(flow, targets, results, settings)
        notes = []
        if rank["rank"] < flow.n and rank.get("certified"):
            notes.append("rank < n: the image of s has measure zero (Sard); not every target is reached")
        row = ProfileRow(nc, rank["rank"], kind, rank, results, notes=notes)
        if rank["rank"] < flow.n and rank.get("certified"):
            row.onto = False
    row.seconds = time.perf_counter() - start
    return row


def estimate_seconds(flow_kind: str, n: int, m: int, nc_max: int, chained_n: int | None = None) -> float:
    """A rough upper estimate of :func:`horizon_profile` (2 cores) for budgets."""
    if chained_n is not None:
        return chained_estimate(chained_n, nc_max) + 0.5 * nc_max
    # measured on the examples (2 shared cores): exact rows < 2 s, the car's rows 1-8 s, the trailers' rows
    # 2-100 s (each witness search is capped by ProfileSettings.search_seconds)
    per = {"exact": 0.3, "validated": 3.0, "numerical": 6.0}[flow_kind]
    return sum(per * nc * (n / 4.0) for nc in range(1, nc_max + 1)) + 1.0


def _certified(res: TargetResult) -> bool:
    return res.reached is True and res.strength in ("exact", "validated")


def horizon_profile(system: DriftlessSystem, point: dict, extra_targets: Sequence = (), nc_max: int | None = None,
                    settings: ProfileSettings = ProfileSettings(), use_default_targets: bool = True,
                    progress=None, deadline: float | None = None) -> Profile:
    """Rows ``Nc = 1..nc_max`` (stopping once every target is reached) of a system from ``point``.

    ``point`` maps every coordinate to an exact sympy number; ``extra_targets`` are full states.
    The default targets are ``z0 + d`` for the top-layer directions ``d`` of the filtration at the
    point (:func:`~liealg.profile_targets.top_layer_directions`).  With ``nc_max`` given, every row up to it is computed;
    for the (2,n) chained system at the origin the default is ``n + 1`` rows, as ``verify horizon --n``.
    """
    notes = []
    z0 = [point[c] for c in system.coords]
    growth = degree = None
    targets = []
    try:
        defaults, filt = default_targets(system, point, settings.seed)
        growth, degree = filt.growth, filt.degree
    except Exception as exc:  # e.g. a point with no rational chart
        defaults = []
        notes.append(f"no filtration at the point ({exc})")
    if use_default_targets:
        targets += [list(t) for t in defaults]
    for t in extra_targets:
        if list(t) not in targets:
            targets.append(list(t))
    chained_n = as_chained(system) if all(sp.sympify(c) == 0 for c in z0) else None
    flow, reason = held_flow(system, z0)
    if chained_n is not None:
        reason = f"the (2,{chained_n}) chained system (6) at the origin: rows of verify horizon --n {chained_n}; " + reason
    stop_when_reached = nc_max is None and chained_n is None
    if nc_max is None and chained_n is not None:
        nc_max = chained_n + 1  # the rows of verify horizon --n: Nc = 1..n+1
    limit = nc_max if nc_max is not None else 2 * system.dimension
    rows = []
    chained_rng = random.Random(f"{settings.seed}:horizon:{chained_n}") if chained_n else None
    for nc in range(1, limit + 1):
        if deadline is not None and time.perf_counter() > deadline:
            notes.append(f"stopped before Nc = {nc}: over the time budget")
            break
        if progress is not None:
            progress(f"Nc = {nc}")
        row = profile_row(flow, nc, targets, settings, chained_n, chained_rng)
        rows.append(row)
        if stop_when_reached and targets and all(
                _certified(r) or (flow.kind == "numerical" and r.reached) for r in row.targets):
            break
    full = next((r.nc for r in rows if r.jacobian_rank == system.dimension and r.rank.get("strength") != "numerical"), None)
    full_num = next((r.nc for r in rows if r.jacobian_rank == system.dimension), None)
    all_t = next((r.nc for r in rows if targets and all(_certified(t) for t in r.targets)), None)
    all_num = next((r.nc for r in rows if targets and all(t.reached for t in r.targets)), None)
    minimal = {"full_rank": full, "all_targets": all_t, "full_rank_numerical": full_num,
               "all_targets_numerical": all_num}
    return Profile(rows, flow.kind, reason, [[str(c) for c in t] for t in targets], minimal, growth, degree,
                   chained_n, notes)
