"""Every verdict says how sure it is, and the strength rule holds over the whole registry (issue 10).

The rule: a claim about a continuum ("every", "only", "requires", ...) may be decided only on a
rigorous strength (``proof``, ``exact``, ``probabilistic``, ``validated``); on ``numerical``
evidence alone it is ``unresolved``.  A claim about one given computation (``scope="instance"``)
may be decided on ``numerical`` strength.
"""
import json

import pytest

import paper_checks
from paper_checks.claim import RIGOROUS, SCOPES, STRENGTHS, Claim, Context, apply_strength_rule, check, REGISTRY
from verify.cli import main


@pytest.fixture(scope="module")
def claims_n4():
    """The whole registry run once at n = 4 (the smallest size at which every claim speaks)."""
    return paper_checks.run_all(Context(n=4, seed=0))


def test_every_claim_of_the_registry_has_a_strength_and_a_scope(claims_n4):
    assert {c.id for c in claims_n4} == set(REGISTRY)
    for c in claims_n4:
        assert c.scope in SCOPES, c.id
        if c.status != "unresolved":
            assert c.strength in STRENGTHS, c.id


def test_no_continuum_claim_is_decided_on_numerical_strength(claims_n4):
    for c in claims_n4:
        if c.scope == "continuum" and c.status != "unresolved":
            assert c.strength in RIGOROUS, (c.id, c.status, c.strength)


def test_probabilistic_verdicts_state_points_seed_and_bound(claims_n4):
    probabilistic = [c for c in claims_n4 if c.strength == "probabilistic"]
    assert probabilistic, "the Appendix checks at random points should be probabilistic"
    for c in probabilistic:
        text = json.dumps(c.evidence) + c.method
        assert "Schwartz-Zippel" in text or "schwartz_zippel" in text, c.id
        assert "seed" in text, c.id


def _claim(status, strength, scope="continuum"):
    return Claim("T", "ref", "every x", "reading", status=status, strength=strength, scope=scope,
                 evidence={"summary": "s"})


@pytest.mark.parametrize("status", ["holds", "corrected", "fails"])
def test_a_numerical_verdict_on_a_continuum_claim_becomes_unresolved(status):
    c = apply_strength_rule(_claim(status, "numerical"))
    assert c.status == "unresolved"
    assert c.evidence["numerical_verdict"] == status
    assert "continuum" in c.evidence["strength_rule"]


@pytest.mark.parametrize("strength", sorted(RIGOROUS))
def test_a_rigorous_verdict_on_a_continuum_claim_stands(strength):
    assert apply_strength_rule(_claim("holds", strength)).status == "holds"


def test_a_numerical_verdict_on_one_given_computation_stands():
    assert apply_strength_rule(_claim("holds", "numerical", scope="instance")).status == "holds"


def test_a_decided_verdict_without_a_strength_becomes_unresolved():
    c = apply_strength_rule(_claim("holds", None))
    assert c.status == "unresolved" and "without saying how sure" in c.evidence["strength_rule"]


def test_an_unknown_strength_is_rejected():
    with pytest.raises(ValueError, match="unknown strength"):
        _claim("holds", "certain")


def test_the_runner_applies_the_rule_to_a_registered_check():
    @check("TEST-numerical-search")
    def fake(ctx):
        return _claim("holds", "numerical")

    try:
        out = paper_checks.run_check("TEST-numerical-search", Context(n=3))
    finally:
        del REGISTRY["TEST-numerical-search"]
    assert out.status == "unresolved" and out.evidence["numerical_verdict"] == "holds"


def test_the_json_and_the_summary_line_carry_the_strength(tmp_path, capsys):
    path = tmp_path / "r.json"
    assert main(["--n", "4", "--only", "D2,A.17,S1", "--json", str(path), "-q"]) == 0
    out = capsys.readouterr().out
    data = json.loads(path.read_text())
    strengths = {c["id"]: c["strength"] for c in data["claims"]}
    assert strengths == {"D2": "exact", "A.17": "probabilistic", "S1": "numerical"}
    assert all("scope" in c for c in data["claims"])
    assert "3 holds (1 exact, 1 probabilistic, 1 numerical)" in out
    header = next(line for line in out.splitlines() if line.startswith("id "))
    assert "strength" in header.split()
