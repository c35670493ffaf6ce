"""Every claim of the paper, stated as printed, each with a check that decides it.

One module per part of the paper.  Importing this package registers every check in
:data:`paper_checks.claim.REGISTRY`; :func:`run_all` runs them in paper order.
"""

from __future__ import annotations

import importlib
import traceback

from .claim import (
    ESTIMATES,
    REGISTRY,
    STATUSES,
    STRENGTHS,
    Claim,
    Context,
    NotApplicable,
    Part,
    Timer,
    TooLarge,
    apply_bound_rule,
    apply_parts_rule,
    apply_strength_rule,
    check,
    plan,
)
from .printed import printed_tex

#: The modules holding checks, in the order of the paper.
SECTIONS = (
    "paper_checks.section2",
    "paper_checks.appendix",
    "paper_checks.proposition1",
    "paper_checks.remark3",
    "paper_checks.simulations",
)

for _name in SECTIONS:
    importlib.import_module(_name)

__all__ = [
    "Claim",
    "Part",
    "Context",
    "NotApplicable",
    "TooLarge",
    "STATUSES",
    "STRENGTHS",
    "REGISTRY",
    "ESTIMATES",
    "check",
    "plan",
    "run_check",
    "run_all",
]


def run_check(claim_id: str, ctx: Context) -> Claim:
    """Run one registered check; an exception becomes an ``unresolved`` verdict with the error.

    Three rules are applied to every verdict, in this order: the parts rule
    (:func:`~paper_checks.claim.apply_parts_rule`: a claim that asserts several things is the
    conjunction of its ``evidence["parts"]``), the strength rule
    (:func:`~paper_checks.claim.apply_strength_rule`: a claim over a continuum decided on
    numerical evidence alone is ``unresolved``) and the bound rule
    (:func:`~paper_checks.claim.apply_bound_rule`: a probabilistic verdict states its
    Schwartz-Zippel bound as numbers).
    """
    func = REGISTRY[claim_id]

    def undecided(method: str, evidence: dict) -> Claim:
        return Claim(
            id=claim_id,
            ref=getattr(func, "ref", ""),
            statement=(func.__doc__ or "").strip().splitlines()[0] if func.__doc__ else "",
            reading="",
            status="unresolved",
            method=method,
            evidence=evidence,
        )

    with Timer() as timer:
        try:
            claim = func(ctx)
        except NotApplicable:
            raise
        except TooLarge as exc:  # refused before any work: its estimate is over the budget
            claim = undecided(
                "not run: refused before any work, its estimated time is over the budget",
                {"summary": f"refused: {exc}", "refused_for_budget": True},
            )
        except Exception as exc:  # a crashed check is reported, never hidden
            claim = undecided(
                "the check raised an exception",
                {"summary": f"error: {type(exc).__name__}: {exc}", "traceback": traceback.format_exc(limit=6)},
            )
    claim.seconds = round(timer.seconds, 4)
    if claim.statement_tex is None:
        claim.statement_tex = printed_tex(claim_id)
    return apply_bound_rule(apply_strength_rule(apply_parts_rule(claim)))


def run_all(ctx: Context, only: list[str] | None = None, on_start=None, skipped: list | None = None) -> list[Claim]:
    """Run every registered check (or those in ``only``) and return the claims in order.

    Checks that raise :class:`~paper_checks.claim.NotApplicable` are left out of the result; pass a
    list as ``skipped`` to receive ``{"id": ..., "reason": ...}`` for each of them.
    """
    ids = [cid for cid in REGISTRY if only is None or cid in only]
    results = []
    for index, claim_id in enumerate(ids, 1):
        if on_start is not None:
            on_start(index, len(ids), claim_id)
        try:
            results.append(run_check(claim_id, ctx))
        except NotApplicable as exc:
            if skipped is not None:
                skipped.append({"id": claim_id, "reason": str(exc)})
    return results
