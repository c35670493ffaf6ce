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
  flows), or ``reached = None`` and the search that was made (its record: caps, boxes, runs,
  evaluations, time, why it ended).

The default targets are ``exp(s Y)(z0)`` for the top-layer bracket fields ``Y``
(:mod:`liealg.profile.targets`): the same points in any coordinates.  Numerical flows are searched
on CasADi's fixed-step DOP853 and every witness is polished and replayed by ``solve_ivp``
(:mod:`liealg.profile.casadi_flow`).

For the (2,n) chained system given as fields (at the origin), rows come from
:func:`liealg.chained.reachability.horizon_row`, so the profile is that of ``verify horizon --n``.

This module drives the rows; the pieces are :mod:`liealg.profile.data` (the records),
:mod:`liealg.profile.targets` (the default targets), :mod:`liealg.profile.ranks` (the ranks),
:mod:`liealg.profile.witness_search` (one target: exact moves, search, Groebner) and
:mod:`liealg.profile.existence` (the existence test); their public names are importable from here.
"""

from __future__ import annotations

import random
import time
from collections.abc import Sequence
from fractions import Fraction

import numpy as np
import sympy as sp

from ..chained.reachability import estimate_seconds as chained_estimate
from ..chained.reachability import horizon_row
from ..lie.fields import DriftlessSystem
from .casadi_flow import search_flow
from .data import (
    STRENGTH_ORDER,  # noqa: F401 -- importable from here, as before the split
    Profile,
    ProfileRow,
    ProfileSettings,
    TargetResult,
    exact_str,
)
from .existence import krawczyk
from .ranks import rank_ball_or_numerical, rank_exact
from .targets import as_chained, default_targets, top_layer_directions, top_layer_targets
from .witness_search import (
    Clock,
    continuation,
    exact_components,
    levenberg_marquardt,
    numerical_witness,
    target_exact,
    target_search,
)

__all__ = [
    "ProfileSettings",
    "TargetResult",
    "ProfileRow",
    "Profile",
    "as_chained",
    "top_layer_directions",
    "top_layer_targets",
    "default_targets",
    "krawczyk",
    "profile_row",
    "horizon_profile",
    "estimate_seconds",
]

# ---------------------------------------------------------------------------------------------
# rows and the profile
# ---------------------------------------------------------------------------------------------


def _chained_sign(target, n: int) -> int | None:
    """``1`` or ``-1`` when the target is ``+-e_n`` (exactly), else ``None``."""
    values = [sp.sympify(c) for c in target]
    if any(v != 0 for v in values[:-1]) or values[-1] not in (1, -1):
        return None
    return int(values[-1])


def _mirror(n: int) -> tuple:
    """Input signs ``(a, b)`` of the symmetry of (6) mapping ``e_n`` to ``-e_n``.

    With ``(v, w) -> (a v, b w)`` the solution from 0 is ``x_1 -> a x_1``, ``x_k -> b a^(k-2) x_k``
    (``k >= 2``); ``a = -1`` and ``b = (-1)^(n+1)`` give ``x_n -> -x_n``.
    """
    return -1, (-1) ** (n + 1)


def _chained_row(n: int, nc: int, rng: random.Random, flow, targets, settings, trng, deadline=None) -> ProfileRow:
    hr = horizon_row(n, nc, rng)
    results = []
    for target in targets:
        sign = _chained_sign(target, n)
        if sign is None:
            results.append(target_exact(flow, target, nc, trng, settings, {"rank": hr.jacobian_rank}, deadline))
            continue
        cert = dict(hr.certificate)
        cert["strength"] = hr.certificate.get("strength") if hr.hardest_reachable is not None else None
        if sign < 0:
            a, b = _mirror(n)
            cert["transferred"] = (
                f"a certificate for e_{n}; the symmetry (v, w) -> ({a:+d} v, {b:+d} w) of (6) maps "
                f"the solutions reaching e_{n} to those reaching -e_{n} and back"
            )
        strs = [str(c) for c in target]
        if hr.hardest_reachable:
            a, b = _mirror(n) if sign < 0 else (1, 1)
            U = [[sp.Rational(v) * a, sp.Rational(w) * b] for v, w in zip(hr.witness["v"], hr.witness["w"])]
            z, _ = flow.evaluate_exact([[_fraction(c) for c in u] for u in U])
            if z != [_fraction(c) for c in target]:  # the exact replay decides, not the symmetry argument
                results.append(TargetResult(strs, None, coverage="the transferred witness does not replay exactly"))
                continue
            wit = {
                "u": [[exact_str(c) for c in u] for u in U],
                "strength": "exact",
                "replayed": hr.witness["replayed"] if sign > 0 else "s(u) == target exactly (rational arithmetic)",
            }
            results.append(TargetResult(strs, True, certificate=cert, witness=wit))
        else:
            results.append(
                TargetResult(
                    strs,
                    hr.hardest_reachable,
                    certificate=cert,
                    coverage=None if hr.hardest_reachable is not None else "undecided",
                )
            )
    rank = dict(hr.jacobian)
    rank.update({"strength": "exact", "source": "liealg.chained.reachability.horizon_row (as verify horizon --n)"})
    return ProfileRow(nc, hr.jacobian_rank, "exact", rank, results, onto=hr.surjective, notes=list(hr.notes))


def _fraction(c) -> Fraction:
    c = sp.Rational(c)
    return Fraction(int(c.p), int(c.q))


def _witness_array(witness: dict) -> np.ndarray:
    return np.array([[float(sp.Rational(c)) if "/" in c else float(c) for c in u] for u in witness["u"]])


def _from_previous(flow, target, previous: TargetResult, settings, deadline=None) -> tuple:
    """The witness of ``Nc - 1`` moves followed by a zero move: ``(result or None, start for the search)``.

    Exact witnesses are checked exactly, enclosed ones re-certified (Krawczyk), numerical ones replayed.
    """
    if previous is None or previous.reached is not True or not previous.witness:
        return None, None
    strs = [str(c) for c in target]
    how = "the witness of Nc - 1 moves followed by a zero move"
    if previous.witness.get("strength") == "exact" and flow.kind == "exact":
        U = [[_fraction(c) for c in u] for u in previous.witness["u"]] + [[Fraction(0)] * flow.m]
        exact = exact_components(target)
        z, _ = flow.evaluate_exact(U)
        if exact is not None and z == [_fraction(c) for c in exact]:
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
            ), None
    U = np.vstack([_witness_array(previous.witness), np.zeros((1, flow.m))])
    if flow.kind in ("exact", "validated") and previous.witness.get("strength") == "numerical":
        return None, None  # Krawczyk failed there: a fresh search may find a point where it holds
    if flow.kind in ("exact", "validated"):
        cert = krawczyk(flow, target, U)
        if cert is not None:
            cert["certificate"]["found_by"] = how
            return TargetResult(strs, True, certificate=cert["certificate"], witness=cert["witness"]), None
        return None, U
    got = numerical_witness(flow, target, U, settings, how, None, deadline)
    return got, (U if got is None else None)


def _continue_from_reached(flow, targets, results, settings, deadline=None) -> None:
    """For undecided targets, continue in the target from the witnesses of reached targets of the same row."""
    clock = Clock(settings.search_seconds, deadline)
    for k, res in enumerate(results):
        if res.reached is not None:
            continue
        for j, other in enumerate(results):
            if other.reached is not True or other.witness is None or clock.over():
                continue
            U0 = _witness_array(other.witness)
            if res.search is not None:  # the record says what was tried after the search
                res.search.setdefault("continued_from_targets", []).append(j + 1)
            U, r, _ = continuation(flow, U0, targets[j], targets[k], clock, settings.move_limit)
            if U is None:
                continue
            tgt = np.array([float(c) for c in targets[k]])
            U, r = levenberg_marquardt(flow, tgt, U, settings.max_iterations, 1e-13, settings.move_limit, clock)
            how = f"continuation in the target from the witness of target {j + 1}"
            if U is None or r >= 1e-8:
                continue
            if flow.kind != "numerical":
                cert = krawczyk(flow, targets[k], U)
                if cert is not None:
                    cert["certificate"]["found_by"] = how
                    results[k] = TargetResult(
                        res.target, True, certificate=cert["certificate"], witness=cert["witness"], search=res.search
                    )
                    break
            got = numerical_witness(
                flow, targets[k], U, settings, how + "; Gauss-Newton on solve_ivp", res.search, deadline
            )
            if got is not None:
                results[k] = got
                break


def profile_row(
    flow,
    nc: int,
    targets: list,
    settings: ProfileSettings,
    chained_n: int | None = None,
    chained_rng: random.Random | None = None,
    previous: ProfileRow | None = None,
    deadline: float | None = None,
) -> ProfileRow:
    """The row of ``nc`` moves: rank and one :class:`~liealg.profile.data.TargetResult` per target.

    ``previous`` (the row of ``nc - 1`` moves) lends its witnesses, followed by a zero move;
    ``deadline`` (``time.perf_counter()``) stops every search in the row cleanly, between flow
    evaluations, each target then saying what its search covered.
    """
    start = time.perf_counter()
    rng = random.Random(f"{settings.seed}:profile:{nc}")
    if chained_n is not None:
        row = _chained_row(chained_n, nc, chained_rng, flow, targets, settings, rng, deadline)
    else:
        if flow.kind == "exact":
            rank = rank_exact(flow, nc, rng, settings)
            kind = "exact"
        else:
            kind, rank = rank_ball_or_numerical(flow, nc, rng, settings)
        results = []
        for k, target in enumerate(targets):
            before = previous.targets[k] if previous is not None and k < len(previous.targets) else None
            hit, start_u = _from_previous(flow, target, before, settings, deadline)
            if hit is not None:
                results.append(hit)
                continue
            extra = [start_u] if start_u is not None else []
            if flow.kind == "exact":
                results.append(target_exact(flow, target, nc, rng, settings, rank, deadline, extra))
            else:
                results.append(target_search(flow, target, nc, rng, settings, rank, deadline, extra))
        _continue_from_reached(flow, targets, results, settings, deadline)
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
    # 0.2-5 s with CasADi's flows (each witness search is capped by ProfileSettings.search_seconds, and every
    # search stops at the deadline of horizon_profile)
    per = {"exact": 0.3, "validated": 3.0, "numerical": 1.5}[flow_kind]
    return sum(per * nc * (n / 4.0) for nc in range(1, nc_max + 1)) + 1.0


def _certified(res: TargetResult) -> bool:
    return res.reached is True and res.strength in ("exact", "validated")


def horizon_profile(
    system: DriftlessSystem,
    point: dict,
    extra_targets: Sequence = (),
    nc_max: int | None = None,
    settings: ProfileSettings = ProfileSettings(),
    use_default_targets: bool = True,
    progress=None,
    deadline: float | None = None,
) -> Profile:
    """Rows ``Nc = 1..nc_max`` (stopping once every target is reached) of a system from ``point``.

    ``point`` maps every coordinate to an exact sympy number; ``extra_targets`` are full states.
    The default targets are ``exp(s Y)(z0)`` for the top-layer bracket fields ``Y`` of the
    filtration at the point, ``s = settings.target_time``
    (:func:`~liealg.profile.targets.top_layer_targets`): the same points in any coordinates.  With
    ``nc_max`` given, every row up to it is computed; for the (2,n) chained system at the origin the
    default is ``n + 1`` rows, as ``verify horizon --n``.  ``deadline`` (``time.perf_counter()``) is
    checked between rows and inside every search, which then stops cleanly and says what it covered.
    """
    notes = []
    z0 = [point[c] for c in system.coords]
    growth = degree = None
    targets, sources = [], []
    try:
        defaults, default_sources, filt = top_layer_targets(system, point, settings.seed, settings.target_time)
        growth, degree = filt.growth, filt.degree
    except Exception as exc:  # e.g. a point with no rational chart, a bracket flow leaving the domain
        defaults, default_sources = [], []
        notes.append(f"no default targets at the point ({exc})")
    if use_default_targets:
        targets += [list(t) for t in defaults]
        sources += list(default_sources)
    for t in extra_targets:
        if list(t) not in targets:
            targets.append(list(t))
            sources.append({"kind": "given"})
    chained_n = as_chained(system) if all(sp.sympify(c) == 0 for c in z0) else None
    flow, reason = search_flow(system, z0)
    if chained_n is not None:
        reason = (
            f"the (2,{chained_n}) chained system (6) at the origin: rows of verify horizon --n {chained_n}; " + reason
        )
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
        row = profile_row(flow, nc, targets, settings, chained_n, chained_rng, rows[-1] if rows else None, deadline)
        rows.append(row)
        if deadline is not None and time.perf_counter() > deadline:
            notes.append(f"the row Nc = {nc} ended at the time budget: its searches say what they covered")
            break
        if (
            stop_when_reached
            and targets
            and all(_certified(r) or (flow.kind == "numerical" and r.reached) for r in row.targets)
        ):
            break
    full = next(
        (r.nc for r in rows if r.jacobian_rank == system.dimension and r.rank.get("strength") != "numerical"), None
    )
    full_num = next((r.nc for r in rows if r.jacobian_rank == system.dimension), None)
    all_t = next((r.nc for r in rows if targets and all(_certified(t) for t in r.targets)), None)
    all_num = next((r.nc for r in rows if targets and all(t.reached for t in r.targets)), None)
    minimal = {
        "full_rank": full,
        "all_targets": all_t,
        "full_rank_numerical": full_num,
        "all_targets_numerical": all_num,
    }
    return Profile(
        rows,
        flow.kind,
        reason,
        [[str(c) for c in t] for t in targets],
        minimal,
        growth,
        degree,
        chained_n,
        notes,
        sources,
    )
