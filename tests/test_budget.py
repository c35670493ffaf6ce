"""Budgets: every check whose cost grows with n estimates it up front and refuses work over the budget."""
from __future__ import annotations

import time

import pytest

import paper_checks
from paper_checks.claim import ESTIMATES, Context, TooLarge, plan

LONG_CHECKS = sorted(ESTIMATES)


def test_every_long_check_has_an_estimate():
    expected = {"D2", "P1-necessary", "P1-sufficient"} | {c for c in paper_checks.REGISTRY if c.startswith("A.")}
    expected |= {"P-closed-form", "detE-factored", "detF-factored"}
    assert expected <= set(ESTIMATES)


@pytest.mark.parametrize("claim_id", LONG_CHECKS)
def test_a_tiny_budget_refuses_the_check_before_any_work(claim_id):
    ctx = Context(n=12, budget=1e-3)
    start = time.perf_counter()
    claim = paper_checks.run_check(claim_id, ctx)
    assert time.perf_counter() - start < 2.0
    assert claim.status == "unresolved"
    assert claim.evidence["summary"].startswith("refused: ") and "budget" in claim.evidence["summary"]
    assert claim.evidence["refused_for_budget"] is True


@pytest.mark.parametrize("claim_id", LONG_CHECKS)
def test_estimates_grow_with_n(claim_id):
    est = [ESTIMATES[claim_id](Context(n=n)) for n in (6, 12, 20)]
    assert 0 < est[0] <= est[1] <= est[2]


def test_the_run_plan_fits_n_12_and_refuses_n_20():
    ids = list(paper_checks.REGISTRY)
    assert sum(plan(Context(n=12), ids).values()) < Context(n=12).budget
    with pytest.raises(TooLarge, match="over the budget"):
        plan(Context(n=20), ids)


def test_main_run_refuses_n_20_up_front_in_one_line(capsys):
    from verify.cli import main

    start = time.perf_counter()
    assert main(["--n", "20", "-q"]) == 2
    assert time.perf_counter() - start < 30
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "over the budget" in err


def test_horizon_estimate_admits_n_16_and_refuses_huge_n():
    from liealg.reachability import estimate_seconds

    assert estimate_seconds(16) < 60
    assert estimate_seconds(40) > 120
