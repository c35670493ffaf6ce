"""The generic rank of a profile row's endpoint map ``s : R^{m Nc} -> R^n``, with its strength.

``exact`` (exact rank of the exact Jacobian at rational controls, and the rank over ``QQ(u)``
when it falls short of ``min(n, m Nc)``), ``validated`` (a minor whose ball excludes 0, enclosed
flows) or ``numerical`` (singular values, the margin ``sigma_r / sigma_{r+1}`` stated).
"""

from __future__ import annotations

import random
from fractions import Fraction

import numpy as np

from ..exact.qq import exact_rank
from ..flows.held import NotEnclosable, PolynomialFlow
from .data import ProfileSettings, float_str, random_controls

__all__ = ["rank_exact", "rank_ball_or_numerical"]


def rank_exact(flow: PolynomialFlow, nc: int, rng: random.Random, settings: ProfileSettings) -> dict:
    """The generic rank of ``s`` for exact flows: the best rank at rational controls, certified over ``QQ(u)`` if short.

    The rank at ``settings.rank_points`` random rational controls is a lower bound; when it falls short of
    ``min(n, m Nc)``, the rank of the Jacobian over the field ``QQ(u)`` decides.  Returns the row's rank record
    (``rank``, ``upper_bound``, ``strength`` ``"exact"``, ``point``, ``certified``, ``method``).
    """
    n, m = flow.n, flow.m
    upper = min(n, m * nc)
    best, best_point = -1, None
    for _ in range(settings.rank_points):
        U = [[Fraction(rng.randint(-40, 40), rng.randint(1, 9)) for _ in range(m)] for _ in range(nc)]
        _, J = flow.evaluate_exact(U)
        r = exact_rank(J)
        if r > best:
            best, best_point = r, U
        if best == upper:
            break
    out = {
        "rank": best,
        "upper_bound": upper,
        "strength": "exact",
        "point": [[str(c) for c in u] for u in best_point],
        "certified": best == upper,
        "method": "exact rank of ds/du at rational controls (a lower bound of the generic rank) and min(n, m Nc)",
    }
    if best < upper:
        from sympy.polys.matrices import DomainMatrix

        R, _ = flow.polys(nc)
        Jp = flow.jacobian_polys(nc)
        K = R.to_domain().get_field()
        M = DomainMatrix([[K.convert(e) for e in row] for row in Jp], (n, m * nc), K)
        generic = M.rank()
        out.update(
            {
                "certified": generic == best,
                "rank_over_QQ(u)": generic,
                "method": out["method"] + "; the rank over QQ(u) (fraction-free elimination) is the generic rank",
            }
        )
        out["rank"] = generic
    return out


def _minor_rank_ball(J, Jf: np.ndarray) -> tuple[int, list, list, str]:
    """Largest ``r`` with an ``r x r`` minor (chosen by pivoted QR of the midpoints) whose ball excludes 0."""
    from flint import arb_mat
    from scipy.linalg import qr

    n, k = Jf.shape
    _, _, cols = qr(Jf, pivoting=True)
    _, _, rows = qr(Jf.T, pivoting=True)
    for r in range(min(n, k), 0, -1):
        for rr, cc in ((sorted(rows[:r]), sorted(cols[:r])),):
            M = arb_mat([[J[i, j] for j in cc] for i in rr])
            d = M.det()
            if not d.contains(0):
                return r, [int(i) for i in rr], [int(j) for j in cc], d.str(5, radius=True)
    return 0, [], [], ""


def _singular_margin(Jf: np.ndarray, rel: float = 1e-8):
    sv = np.linalg.svd(Jf, compute_uv=False)
    if sv.size == 0 or sv[0] == 0:
        return 0, sv, None
    r = int(np.sum(sv > rel * sv[0]))
    margin = None if r >= sv.size else (float(sv[r - 1] / sv[r]) if sv[r] > 0 else float("inf"))
    return r, sv, margin


def _evaluate_safely(flow, rng, nc, m, scale=0.5, tries=6):
    for _ in range(tries):
        U = random_controls(rng, nc, m, scale)
        got = flow.evaluate(U)
        if got is not None and np.all(np.isfinite(got[1])):
            return U, got
        scale /= 2
    return None, None


def rank_ball_or_numerical(flow, nc: int, rng: random.Random, settings: ProfileSettings) -> tuple[str, dict]:
    """The generic rank of ``s`` for enclosed or numerical flows: ``(strength, record)``.

    The numerical rank (singular values, with the margin to the next one) at random controls; for enclosed
    flows, a minor whose ball excludes 0 makes the rank ``validated``.
    """
    n, m = flow.n, flow.m
    upper = min(n, m * nc)
    best = {"rank": -1}
    for _ in range(settings.rank_points):
        U, got = _evaluate_safely(flow, rng, nc, m)
        if U is None:
            continue
        Jf = got[1]
        rnum, sv, margin = _singular_margin(Jf)
        entry = {
            "rank": rnum,
            "numerical_rank": rnum,
            "singular_values": [float(f"{s:.6g}") for s in sv],
            "margin": margin,
            "point": [[float_str(c) for c in u] for u in U],
        }
        if flow.kind == "validated":
            from flint import arb

            try:
                Ub = [[arb(float_str(c)) for c in u] for u in U]
                _, J = flow.evaluate_ball(Ub)
                r, rows, cols, det = _minor_rank_ball(J, Jf)
                entry.update({"rank": r, "minor": {"rows": rows, "columns": cols, "det": det}})
            except NotEnclosable as exc:
                entry.update({"rank": 0, "enclosure_failed": str(exc)})
        if entry["rank"] > best["rank"]:
            best = entry
        if best["rank"] == upper:
            break
    if best["rank"] < 0:
        return "numerical", {
            "rank": 0,
            "upper_bound": upper,
            "strength": "numerical",
            "certified": False,
            "method": "no random control sequence stayed in the domain of the fields",
        }
    best["upper_bound"] = upper
    if flow.kind == "validated" and best["rank"] > 0:
        best["strength"] = "validated"
        best["certified"] = best["rank"] == upper
        best["method"] = (
            "ball arithmetic: an r x r minor of ds/du whose enclosure excludes 0 at one control sequence "
            "proves generic rank >= r; min(n, m Nc) bounds it above; max over "
            f"{settings.rank_points} seeded points"
        )
        if best["numerical_rank"] > best["rank"]:
            best["note"] = "the singular values suggest a larger rank than the balls proved"
        return "validated", best
    best["strength"] = "numerical"
    best["certified"] = False
    best["method"] = (
        f"singular values of ds/du (variational equations), rank = #(sigma > 1e-8 sigma_1), max over "
        f"{settings.rank_points} seeded points; margin = sigma_r / sigma_(r+1)"
    )
    return "numerical", best
