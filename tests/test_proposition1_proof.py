"""Proposition 1 for every n: the identities of the argument, checked in symbols (issue 19, point 9)."""

import sympy as sp

import paper_checks
from paper_checks.claim import Context
from paper_checks.proposition1_proof import NECESSITY_STEPS, STEPS, SUFFICIENCY_STEPS, check_steps, flow_solves


def test_every_step_of_the_argument_is_checked_and_holds():
    steps = check_steps()
    assert set(STEPS) == set(NECESSITY_STEPS) | set(SUFFICIENCY_STEPS)
    assert all(steps[k] for k in STEPS) and steps["all"]


def test_a_wrong_flow_is_refused():
    z, v, w, t, X0 = sp.symbols("z v w t X0")
    assert flow_solves(sp.exp(z * v * t) * X0 + w * (sp.exp(z * v * t) - 1) / (z * v))
    assert not flow_solves(sp.exp(z * v * t) * X0 + w * (sp.exp(z * v * t) - 1) / v)


def test_p1_claims_earn_proof_and_keep_their_certificates():
    for cid in ("P1-necessary", "P1-sufficient"):
        c = paper_checks.run_check(cid, Context(n=4))
        assert (c.status, c.strength) == ("holds", "proof"), (cid, c.evidence["summary"])
        assert c.evidence["proof"]["all_hold"] and "every n" in c.sizes["proof_covers"]
    assert paper_checks.run_check("P1-necessary", Context(n=2)).status == "fails"  # n = 2: one move is onto
