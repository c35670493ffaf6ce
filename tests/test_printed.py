"""The printed formulas in LaTeX (paper_checks.printed): one per formula claim, well formed."""

import pytest

import paper_checks
from paper_checks.claim import REGISTRY
from paper_checks.printed import PRINTED_TEX


def test_every_printed_formula_belongs_to_a_registered_claim():
    assert set(PRINTED_TEX) <= set(REGISTRY)


def test_every_appendix_formula_claim_has_its_printed_formula():
    formulas = [cid for cid in REGISTRY if cid.startswith("A.")]
    assert [cid for cid in formulas if cid not in PRINTED_TEX] == []


@pytest.mark.parametrize("cid", sorted(PRINTED_TEX))
def test_printed_formula_has_balanced_braces_and_environments(cid):
    tex = PRINTED_TEX[cid]
    depth = 0
    for ch in tex.replace(r"\{", "").replace(r"\}", ""):
        depth += {"{": 1, "}": -1}.get(ch, 0)
        assert depth >= 0, cid
    assert depth == 0, cid
    assert tex.count(r"\begin{") == tex.count(r"\end{"), cid
    assert tex.count(r"\big(") + tex.count(r"\Big(") == tex.count(r"\big)") + tex.count(r"\Big)"), cid


def test_the_runner_attaches_the_printed_formula():
    claim = paper_checks.run_check("A.27", paper_checks.Context(n=4))
    assert claim.statement_tex == PRINTED_TEX["A.27"]
