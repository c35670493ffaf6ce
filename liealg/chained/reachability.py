"""Which control horizons reach what, for the (2,n) chained system: the table of Proposition 1.

:func:`horizon_row` decides, for given ``n`` and ``Nc``, whether the hardest target ``e_n`` is
reached and whether the endpoint map ``s`` of ``Nc`` held moves is onto, each with a certificate;
:func:`horizon_table` runs it for ``Nc = 1, 2, ...``.  The pieces live in their own modules:

- :mod:`liealg.chained.endpoint_jacobian` — ``s`` as exact polynomials and the generic rank of ``ds/dnu``;
- :mod:`liealg.chained.surjectivity` — ``A(v)`` with ``(s_2..s_n) = A(v) w`` and exact witnesses that ``s`` is onto;
- :mod:`liealg.chained.unreachability` — Groebner and Nullstellensatz certificates that ``e_n`` is not reached,
  and the moment identities behind them (:mod:`liealg.chained.certificate` for the closed-form route);
- :mod:`liealg.exact.qq` — the exact linear algebra over ``QQ``.

Their names are also importable from here, as before the split.  The rows are data: what each
certificate means in words is written by the callers (:mod:`paper_checks.horizon_prose`).
Indices are 0-based in code (``s[0]`` is the paper's ``s_1``).
"""

from __future__ import annotations

import random
import time
from dataclasses import dataclass, field

from ..exact.qq import exact_rank, nonzero_maximal_minor, solve_exact, solve_min_norm, to_fraction
from . import certificate
from .certificate import FORMULA, check_certificate
from .certificate import estimate_seconds as cert_seconds
from .endpoint_jacobian import (
    controls_ring,
    endpoint_polys,
    generic_jacobian_rank,
    jacobian_at,
    jacobian_rank_at,
    jacobian_rank_mod_p,
)
from .group import endpoint
from .steering import steer
from .surjectivity import full_rank_v, hardest_target, hermite_multiplicity, surjectivity_witness, w_matrix
from .unreachability import (
    check_nullstellensatz,
    generating_function_holds,
    groebner_certificate,
    moment_identity_holds,
    nullstellensatz_certificate,
    sympy_route_terms,
)

__all__ = [
    # re-exported from liealg.exact.qq, liealg.chained.endpoint_jacobian, liealg.chained.surjectivity,
    # liealg.chained.unreachability
    "to_fraction",
    "exact_rank",
    "solve_min_norm",
    "solve_exact",
    "nonzero_maximal_minor",
    "controls_ring",
    "endpoint_polys",
    "jacobian_rank_at",
    "generic_jacobian_rank",
    "w_matrix",
    "hardest_target",
    "hermite_multiplicity",
    "full_rank_v",
    "surjectivity_witness",
    "groebner_certificate",
    "nullstellensatz_certificate",
    "check_nullstellensatz",
    "sympy_route_terms",
    "jacobian_at",
    "jacobian_rank_mod_p",
    "moment_identity_holds",
    "generating_function_holds",
    # the table
    "HorizonRow",
    "horizon_row",
    "horizon_table",
    "estimate_seconds",
    "row_estimate_seconds",
    "GROEBNER_MAX_N",
    "SYMPY_TERM_LIMIT",
]


@dataclass
class HorizonRow:
    """One control horizon ``Nc``: what it reaches and the certificate."""

    nc: int
    """The control horizon (number of held moves)."""
    jacobian_rank: int
    """Generic rank of ``ds/dnu`` (what it proves: :data:`paper_checks.horizon_prose.RANK_EXPLANATION`)."""
    jacobian: dict
    """The rank certificate of :func:`~liealg.chained.endpoint_jacobian.generic_jacobian_rank`."""
    hardest_reachable: bool | None
    """Whether ``e_n`` is reached (``None``: undecided)."""
    surjective: bool | None
    """Whether every target is reached (``None``: undecided)."""
    certificate: dict
    """``{"kind": ..., "strength": ..., ...}``: kind ``"groebner+nullstellensatz"``, ``"nullstellensatz"``
    (Groebner route skipped), ``"full-rank-in-w"`` or ``"none"``; strength ``"exact"``,
    ``"probabilistic"`` or ``None`` (undecided).  Data only (Groebner bases and cofactors as sympy
    expressions, skipped routes as ``{"skipped": "size", ...}`` with the sizes); the words that go
    with each kind are added by :func:`paper_checks.horizon_prose.certificate_json`."""
    witness: dict | None = None
    """Exact controls reaching ``e_n`` (``"p/q"`` strings), or ``None``."""
    seconds: float = 0.0
    """Wall time of the row."""
    notes: list = field(default_factory=list)
    """Remarks on the row (e.g. what the rank shows)."""

    def to_json(self) -> dict:
        return {
            "nc": self.nc,
            "jacobian_rank": self.jacobian_rank,
            "jacobian": self.jacobian,
            "hardest_reachable": self.hardest_reachable,
            "surjective": self.surjective,
            "certificate": self.certificate,
            "witness": self.witness,
            "seconds": round(self.seconds, 4),
            "notes": self.notes,
        }


#: Largest ``n`` for which the Groebner route (a second, independent certificate) runs by default;
#: beyond it its cost grows about 12x per ``n`` (69 s at n = 9, Nc = 8) and it is reported as skipped.
GROEBNER_MAX_N = 8
#: Largest size (terms of ``s_n`` in ``Q[v, w]``, :func:`~liealg.chained.unreachability.sympy_route_terms`) of the sympy
#: derivation route.
SYMPY_TERM_LIMIT = 7000


def _groebner_seconds(n: int, nc: int) -> float:
    """Both Groebner algorithms for one row (measured to n = 8, Nc = 7: about 20 s; 4x cheaper per Nc below)."""
    top = {2: 0.05, 3: 0.05, 4: 0.05, 5: 0.15, 6: 0.3, 7: 1.5, 8: 20.0}
    top_cost = top.get(n, top[8] * 12.0 ** (n - 8))
    return top_cost / 4.0 ** (n - 1 - nc)


def row_estimate_seconds(n: int, nc: int, groebner: bool | None = None) -> float:
    """A conservative wall-time estimate of :func:`horizon_row` (2-core machine, measured, noisy).

    Examples
    --------
    >>> row_estimate_seconds(16, 15) < 10
    True
    """
    jac = 0.01 + 1e-4 * n * n * nc
    if n < 3 or nc >= n:
        return jac + 0.05 + 2e-5 * n * n * nc * nc
    groebner = n <= GROEBNER_MAX_N if groebner is None else groebner
    total = jac + 1.5 * cert_seconds(n, nc)
    if groebner:
        total += _groebner_seconds(n, nc)
    if sympy_route_terms(n, nc) <= SYMPY_TERM_LIMIT:
        total += 1e-4 * sympy_route_terms(n, nc)
    if nc == n - 1:
        total += 4e-5 * n * n * nc * nc
    return total


def estimate_seconds(n: int, nc_max: int | None = None, groebner: bool | None = None) -> float:
    """A conservative wall-time estimate of :func:`horizon_table` (for budgets): the sum of the rows.

    The node-polynomial certificate (:mod:`liealg.chained.certificate`) costs its term products; the
    Groebner route, where it runs (``n <= GROEBNER_MAX_N``), dominates up to n = 8.

    Examples
    --------
    >>> estimate_seconds(16) < 60
    True
    """
    nc_max = n + 1 if nc_max is None else nc_max
    return 0.1 + sum(row_estimate_seconds(n, nc, groebner) for nc in range(1, nc_max + 1))


def _witness_row(n, nc, jac, notes, rng) -> HorizonRow | None:
    wit = surjectivity_witness(n, nc, rng)
    if wit is None:
        return None
    vs, ws = steer([0] * n, hardest_target(n), nc=nc)
    reached = endpoint(vs, ws, n=n) == hardest_target(n)
    return HorizonRow(
        nc=nc,
        jacobian_rank=jac["rank"],
        jacobian=jac,
        hardest_reachable=reached,
        surjective=True,
        certificate={"kind": "full-rank-in-w", "strength": "exact", **wit},
        witness={"v": [str(x) for x in vs], "w": [str(x) for x in ws], "replayed": reached},
        notes=notes,
    )


def _unreachable_row(n, nc, jac, notes, rng, groebner, second_method, term_limit) -> HorizonRow:
    cert = {"kind": "nullstellensatz"}
    # route 1: the node-polynomial identity, expanded in flint or at exact random points
    sub = rng.getrandbits(64)  # a seed of its own: the points replay with check_points(n, nc, random.Random(sub))
    ns = check_certificate(n, nc, "auto", rng=random.Random(sub), term_limit=term_limit, seed=sub)
    null = {
        "formula": FORMULA,
        "route": ns["route"],
        "strength": ns["strength"],
        "holds": ns["holds"],
        "check": {k: v for k, v in ns.items() if k not in ("formula", "holds", "route", "strength")},
    }
    if ns["route"] == "exact":
        null["expanded_to_zero"] = ns["holds"]
    strengths = [ns["strength"]] if ns["holds"] else []
    ok = ns["holds"]
    # route 2 (small sizes): the sympy derivation in Q[v, w], c_1 by exact division, expanded
    if sympy_route_terms(n, nc) <= SYMPY_TERM_LIMIT:
        try:
            R, cof = nullstellensatz_certificate(n, nc)
            expanded = check_nullstellensatz(n, nc, cof, R)
            null["sympy_route"] = {"expanded_to_zero": expanded}
            null["cofactors"] = list(cof)
            if "expanded_to_zero" not in null:
                null["expanded_to_zero"] = expanded
            ok = ok and expanded
            if expanded:
                strengths.append("exact")
        except ValueError as exc:
            null["sympy_route"] = {"error": str(exc)}
            ok = False
    else:
        null["sympy_route"] = {"skipped": "size", "terms": sympy_route_terms(n, nc), "limit": SYMPY_TERM_LIMIT}
    cert["nullstellensatz"] = null
    # route 3 (n <= GROEBNER_MAX_N by default): Groebner bases by two algorithms
    groebner = n <= GROEBNER_MAX_N if groebner is None else groebner
    if groebner:
        basis = groebner_certificate(n, nc, "buchberger")
        cert.update({"kind": "groebner+nullstellensatz", "groebner_basis": basis, "method": "buchberger"})
        gb_ok = basis == [1]
        if second_method:
            cert["groebner_basis_f5b"] = groebner_certificate(n, nc, "f5b")
            gb_ok = gb_ok and cert["groebner_basis_f5b"] == [1]
        ok = ok and gb_ok
        if gb_ok:
            strengths.append("exact")
    else:
        cert["groebner"] = {"skipped": "size", "n": n, "max_n": GROEBNER_MAX_N, "seconds": _groebner_seconds(n, nc)}
    strength = "exact" if "exact" in strengths else ("probabilistic" if strengths else None)
    cert["strength"] = strength if ok else None
    row = HorizonRow(
        nc=nc,
        jacobian_rank=jac["rank"],
        jacobian=jac,
        hardest_reachable=False if ok else None,
        surjective=False if ok else None,
        certificate=cert,
        notes=notes,
    )
    if not ok:
        notes.append("a certificate route did not confirm: undecided")
        return row
    if ns["strength"] == "probabilistic" and strength == "probabilistic":
        notes.append(
            f"the identity is checked at {ns['points']} exact random points (Schwartz-Zippel error <= "
            f"{ns['error_bound']:.1e}); its full expansion ({ns['expansion_terms']} term products) is over the "
            f"limit {term_limit}"
        )
    if jac["rank"] == n:
        notes.append("rank = n although e_n is unreachable: a rank count proves nothing here")
    if nc == n - 1:  # for Nc <= n-2, A(v) has Nc < n-1 columns: never rank n-1
        off = full_rank_v(n, nc, 1, rng)
        if off is not None:
            cert["onto_off_s1_zero"] = off
            notes.append("reaches every target with s_1 != 0: the image misses only part of the hyperplane s_1 = 0")
    return row


def horizon_row(
    n: int,
    nc: int,
    rng: random.Random | None = None,
    second_method: bool = True,
    groebner: bool | None = None,
    term_limit: int | None = None,
) -> HorizonRow:
    """Decide reachability of ``e_n`` and surjectivity for one horizon, with a certificate.

    For ``n >= 3`` and ``Nc <= n-1``, the node-polynomial identity ``s_n = sum c_k s_k``
    (:mod:`liealg.chained.certificate`) is checked by the route that fits: expanded in flint (``exact``)
    or at exact random points (``probabilistic``, Schwartz-Zippel bound in the row); for small
    sizes also derived and expanded in sympy (:func:`~liealg.chained.unreachability.nullstellensatz_certificate`), and
    for ``n <= GROEBNER_MAX_N`` (or ``groebner=True``) the Groebner basis of ``(s_1..s_{n-1}, s_n - 1)``
    is computed by two algorithms.  Every route that runs must confirm.  Otherwise exact
    surjectivity witnesses are searched (:func:`~liealg.chained.surjectivity.surjectivity_witness`) and ``e_n`` is
    reached by exact steering, replayed.  ``certificate["strength"]`` is the strongest route that confirmed.

    Parameters
    ----------
    n : int
        Dimension of the (2,n) chained system, ``n >= 2``.
    nc : int
        The control horizon (number of held moves), ``nc >= 1``.
    rng : random.Random, optional
        Source of the exact random points (default: seeded by ``n`` and ``nc``).
    second_method : bool
        Recompute the Groebner basis with a second algorithm (F5B) where it runs.
    groebner : bool, optional
        Force the Groebner route on or off (default: on for ``n <= GROEBNER_MAX_N``).
    term_limit : int, optional
        Largest expansion (term products) of the exact flint route; above it the random-point route.

    Returns
    -------
    HorizonRow
        The row: Jacobian rank, whether ``e_n`` is reached, whether ``s`` is onto, the certificate.
    """
    from ..arguments import integer

    n, nc = integer(n, "n", low=2), integer(nc, "nc", low=1)
    rng = rng or random.Random(f"horizon:{n}:{nc}")
    start = time.perf_counter()
    jac = generic_jacobian_rank(n, nc, rng)
    notes = []
    if jac["rank"] < n:
        notes.append("rank < n: the image has measure zero, so s is not onto (Sard)")
    if n >= 3 and nc <= n - 1:
        # the limit is read at each call, so that a caller (or a test) may lower it on the module
        limit = certificate.EXACT_TERM_LIMIT if term_limit is None else term_limit
        row = _unreachable_row(n, nc, jac, notes, rng, groebner, second_method, limit)
    else:
        row = _witness_row(n, nc, jac, notes, rng)
        if row is None:
            row = HorizonRow(
                nc=nc,
                jacobian_rank=jac["rank"],
                jacobian=jac,
                hardest_reachable=None,
                surjective=None,
                certificate={"kind": "none", "strength": None},
                notes=notes + ["no surjectivity witness found: undecided"],
            )
    row.seconds = time.perf_counter() - start
    return row


def horizon_table(
    n: int,
    nc_max: int | None = None,
    rng: random.Random | None = None,
    progress=None,
    groebner: bool | None = None,
    term_limit: int | None = None,
) -> list[HorizonRow]:
    """:func:`horizon_row` for ``Nc = 1 .. nc_max`` (default ``n + 1``).

    Parameters
    ----------
    n : int
        Dimension of the (2,n) chained system.
    nc_max : int, optional
        Largest control horizon (default ``n + 1``).
    rng : random.Random, optional
        Source of the exact random points, shared by the rows.
    progress : callable, optional
        Called with a short message before each row.
    groebner, term_limit
        As for :func:`horizon_row`.

    Returns
    -------
    list of HorizonRow
        One row per control horizon, ``Nc = 1 .. nc_max``.
    """
    from ..arguments import integer

    n = integer(n, "n", low=2)
    if nc_max is not None:
        nc_max = integer(nc_max, "nc_max", low=1)
    nc_max = n + 1 if nc_max is None else nc_max
    rows = []
    for nc in range(1, nc_max + 1):
        if progress is not None:
            progress(f"n = {n}, Nc = {nc}")
        rows.append(horizon_row(n, nc, rng, groebner=groebner, term_limit=term_limit))
    return rows


def __getattr__(name):
    # the words of verify horizon are no longer the engine's: say where they went
    if name == "RANK_EXPLANATION":
        raise AttributeError(
            "liealg.chained.reachability.RANK_EXPLANATION is prose: it is paper_checks.horizon_prose.RANK_EXPLANATION"
        )
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
