"""Every verdict says how sure it is, and the strength rule holds over the whole registry (issue 10).

The rule: a claim about a continuum ("every", "only", "requires", ...) may be decided only on a
rigorous strength (``proof``, ``exact``, ``probabilistic``, ``validated``); on ``numerical``
evidence alone it is ``unresolved``.  A claim about one given computation (``scope="instance"``)
may be decided on ``numerical`` strength.
"""

import json

import pytest

import paper_checks
from paper_checks.claim import (
    REGISTRY,
    RIGOROUS,
    SCOPES,
    STRENGTHS,
    Claim,
    Context,
    Part,
    apply_bound_rule,
    apply_strength_rule,
    check,
    compose,
    missing_bounds,
    sz_bound,
)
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


def test_probabilistic_verdicts_state_their_bound_as_numbers(claims_n4):
    """Degree, values, points and the resulting probability, as numbers (not a pointer to the method)."""
    probabilistic = [c for c in claims_n4 if c.strength == "probabilistic"]
    assert probabilistic, "the Appendix checks at random points should be probabilistic"
    for c in probabilistic:
        assert missing_bounds(c.evidence) is None, (c.id, missing_bounds(c.evidence))
        for b in c.evidence["random_points"]["bounds"]:
            assert b["error_bound"] == pytest.approx(min(1.0, (b["degree"] / b["values"]) ** b["points"]), rel=1e-3), (
                c.id
            )


def test_a_probabilistic_verdict_without_a_numeric_bound_is_undecided():
    """The old detF-factored record ('schwartz_zippel': 'see method') would now be unresolved."""
    old = {"summary": "s", "random_points": {"seed": 0, "points_per_size": 3, "schwartz_zippel": "see method"}}
    c = apply_bound_rule(Claim("T", "", "every x", "", status="holds", strength="probabilistic", evidence=old))
    assert c.status == "unresolved" and "bound" in c.evidence["bound_rule"]
    bad = dict(
        old, random_points={"seed": 0, "bounds": [{"degree": "6", "values": 19, "points": 1, "error_bound": 0.3}]}
    )
    assert missing_bounds(bad) and "degree" in missing_bounds(bad)
    good = dict(old, random_points={"seed": 0, "bounds": [sz_bound(6, 2**32 + 1, 3)]})
    assert missing_bounds(good) is None


def test_every_claim_says_which_words_set_its_scope(claims_n4):
    for c in claims_n4:
        assert c.scope_words.strip(), c.id


def test_a_claim_with_a_failing_part_does_not_hold():
    """The rule of issue 19, point 1: S2's 'the state amplitude is also greater' failing makes S2 corrected."""
    ok = Part("converges", "the state converges", "holds", "numerical", "instance")
    amplitude = Part("state_amplitude_greater", "the amplitude is greater", "fails", "numerical", "instance")
    c = Claim(
        "S2", "", "s", "", scope="instance", evidence={"summary": "s", "parts": [ok.to_json(), amplitude.to_json()]}
    )
    assert c.status == "fails"  # no correction: fails
    c = Claim(
        "S2",
        "",
        "s",
        "",
        scope="instance",
        correction="converges; the amplitude is smaller",
        evidence={"summary": "s", "parts": [ok.to_json(), amplitude.to_json()]},
    )
    assert (c.status, c.strength) == ("corrected", "numerical")
    # a check that says 'holds' anyway is overruled, and the record says so
    c = Claim(
        "S2",
        "",
        "s",
        "",
        status="holds",
        strength="numerical",
        scope="instance",
        evidence={"summary": "s", "parts": [ok.to_json(), amplitude.to_json()]},
    )
    assert c.status == "fails" and "parts give" in c.evidence["parts_rule"]
    assert compose([ok, ok]) == ("holds", "numerical", "instance")


def test_a_part_about_a_continuum_decided_on_numerics_leaves_the_claim_undecided():
    ok = Part("exact part", "x", "holds", "exact")
    numeric = Part("numeric part", "every y", "holds", "numerical", "continuum")
    assert compose([ok, numeric])[0] == "unresolved"
    assert compose([ok, Part("refuted", "every y", "fails", "numerical", "continuum")])[0] == "unresolved"


def test_s2_is_the_conjunction_of_its_parts(claims_n4):
    s2 = next(c for c in claims_n4 if c.id == "S2")
    parts = s2.evidence["parts"]
    assert {p["name"] for p in parts} >= {"converges", "constraints", "a_bit_longer", "state_amplitude_greater"}
    assert (s2.status == "holds") == all(p["status"] == "holds" for p in parts)
    if any(p["status"] != "holds" for p in parts):
        assert s2.status in ("corrected", "fails")


def _claim(status, strength, scope="continuum"):
    return Claim(
        "T", "ref", "every x", "reading", status=status, strength=strength, scope=scope, evidence={"summary": "s"}
    )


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
