"""The rows of the horizon table are data; the words that explain them are added by paper_checks."""

import random

import sympy as sp

from liealg.chained.reachability import groebner_certificate, horizon_row
from paper_checks.horizon_prose import RANK_EXPLANATION, certificate_json, row_json

#: Strings of the engine's certificates that are formulas or replay recipes, not explanations.
FORMULA_KEYS = {"formula", "ring", "coordinates", "replay", "schwartz_zippel"}


def _sentences(value, key=None):
    """Strings of several words anywhere in ``value`` (outside the formula keys)."""
    if isinstance(value, dict):
        return [s for k, v in value.items() if k not in FORMULA_KEYS for s in _sentences(v, k)]
    if isinstance(value, (list, tuple)):
        return [s for v in value for s in _sentences(v, key)]
    if isinstance(value, str) and len(value.split()) >= 5:
        return [f"{key}: {value}"]
    return []


def test_the_engine_rows_carry_no_sentences():
    rows = [
        horizon_row(5, 4, random.Random(0)),
        horizon_row(5, 5, random.Random(0)),
        horizon_row(9, 8, random.Random(0), groebner=False, term_limit=0),
    ]
    for row in rows:
        assert _sentences(row.certificate) == [], row.nc
        assert row.jacobian["method"] in ("mod-p", "exact")


def test_certificate_json_adds_the_words_under_the_old_keys():
    onto = certificate_json(horizon_row(5, 5, random.Random(0)).certificate)
    assert list(onto)[:3] == ["kind", "strength", "argument"]
    assert "homogeneous of degree k-2" in onto["argument"]
    gb = certificate_json(horizon_row(5, 4, random.Random(0)).certificate)
    assert gb["ideal"].startswith("(s_1, ..., s_{n-1}, s_n - 1)") and gb["groebner_basis"] == ["1"]
    assert gb["eliminated"].startswith("v_Nc = ") and gb["nullstellensatz"]["identity"].startswith("s_n = sum")
    assert gb["nullstellensatz"]["sympy_route"]["method"].startswith("c_2..c_(n-1)")
    assert all(isinstance(c, str) for c in gb["nullstellensatz"]["cofactors"])
    assert gb["onto_off_s1_zero"]["statement"].startswith("every target with s_1 != 0")
    big = horizon_row(9, 8, random.Random(0), groebner=False, term_limit=0)
    text = certificate_json(big.certificate)
    assert text["groebner"]["skipped"].startswith("n = 9 > 8: the Groebner route costs about ")
    assert text["nullstellensatz"]["sympy_route"] == {"skipped": "s_n has 27456 terms in Q[v, w] (> 7000)"}
    assert big.certificate["groebner"]["skipped"] == "size"  # the engine's own record stays data


def test_row_json_writes_the_rank_method_in_words():
    data = row_json(horizon_row(4, 2, random.Random(0)))
    assert data["jacobian"]["method"].startswith(("rank mod ", "exact rank over Q"))
    assert "Sard" in RANK_EXPLANATION


def test_groebner_certificate_returns_polynomials():
    basis = groebner_certificate(4, 3)
    assert basis == [1] and isinstance(basis[0], sp.Expr)
    assert all(isinstance(g, sp.Expr) for g in groebner_certificate(4, 4))
