"""The claims of Section V and IV.6: verdicts composed from the computed values (issue 19, points 1, 2, 7)."""

from fractions import Fraction

import pytest

from liealg.chained.group import trajectory
from liealg.nmpc import PAPER_X0, paper_settings
from paper_checks import simulations as sims
from paper_checks.claim import Context


def test_iv6_bound_rests_on_an_exact_plan_of_problem_1():
    b = sims.terminal_bound(PAPER_X0[1], paper_settings(1))
    assert b["holds"] and b["S"] > 0
    vs, ws = sims.problem1_plan(PAPER_X0[1], paper_settings(1), Fraction(b["step"]))
    assert trajectory(vs, ws, x0=[Fraction(str(c)) for c in PAPER_X0[1]])[-1] == [0] * 5  # exactly at the target
    assert len(vs) == paper_settings(1).Np


def test_iv6_text_follows_the_alphas_it_computed(monkeypatch):
    """Change the alpha list and the summary changes: no sentence is written in advance."""
    texts = {}
    for alphas in ((2.0, 5.0), (5.0, 20.0)):
        monkeypatch.setattr(sims, "ALPHAS", alphas)
        claim = sims.check_iv6(Context(n=5, seed=0))
        assert (claim.status, claim.strength, claim.scope) == ("holds", "exact", "continuum")
        assert set(claim.evidence["optima_against_alpha"]) == {f"{a:g}" for a in alphas}
        texts[alphas] = claim.evidence["summary"]
    assert texts[(2.0, 5.0)] != texts[(5.0, 20.0)]
    assert "alpha=20" in texts[(5.0, 20.0)] and "alpha=20" not in texts[(2.0, 5.0)]


def test_s1_short_verdict_against_the_threshold():
    by = sims.short_verdict_by_threshold({"3": 2.6e-4, "4": 6.5e-5}, 3.9e-7)
    assert by["holds_below"] == 6.5e-5 and by["contrast_with_nc5_holds_in"] == [3.9e-7, 6.5e-5]
    assert sims.short_verdict_by_threshold({"4": 1e-8}, 3.9e-7)["contrast_with_nc5_holds_in"] is None


def test_at_most_reports_where_its_verdict_changes():
    t = sims.at_most(6.5e-5, 1e-4, sims.REACHED_RANGE)
    assert t["holds"] and not t["stands_over_stated_range"] and t["holds_for_thresholds_from"] == 6.5e-5
    assert sims.at_most(2e-3, 1e-4, sims.REACHED_RANGE)["stands_over_stated_range"]


def test_r4_band_factors():
    readings = {
        "cold": {"holds_for_band_factor_from": sims.band_factor_needed(2.89)},
        "warm": {"holds_for_band_factor_from": sims.band_factor_needed(0.54)},
    }
    by = sims.r4_verdict_by_band(readings)
    assert by["corrected_from"] == pytest.approx(3 / 2.89) and by["holds_from"] == pytest.approx(3 / 0.54)
    assert by["verdict_at_range_ends"] == ["corrected", "corrected"] and by["stands_over_stated_range"]
