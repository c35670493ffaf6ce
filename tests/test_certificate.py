"""The node-polynomial certificate s_n = sum c_k s_k: flint against sympy, points against expansion, wrong ones out."""

from __future__ import annotations

import random
from fractions import Fraction

import flint
import pytest

from liealg.chained import certificate as cert
from liealg.chained.reachability import check_nullstellensatz, horizon_row, nullstellensatz_certificate
from liealg.exact.polyring import to_flint


def _flint_cofactors_in_v(n: int, nc: int, R):
    """The closed-form cofactors computed in flint, in the variables of the sympy ring ``R`` (v, w)."""
    ctx = flint.fmpq_mpoly_ctx.get(tuple(str(g) for g in R.gens), "lex")
    gens = ctx.gens()
    v, w = gens[:nc], gens[nc:]
    X = sum(v, ctx.from_dict({}))
    Y, acc = [], ctx.from_dict({})
    for j in range(nc):
        Y.append(X - acc)
        acc = acc + v[j]
    one = ctx.from_dict({(0,) * (2 * nc): 1})
    return ctx, cert.node_cofactors(n, nc, Y, w[nc - 1], one, lambda q: flint.fmpq(q.numerator, q.denominator))


@pytest.mark.parametrize("n", range(3, 7))
def test_flint_closed_form_cofactors_equal_the_sympy_derivation(n):
    """c_1 in closed form (flint) equals c_1 found by exact division by s_1 (sympy); the others too."""
    for nc in range(1, n):
        R, sym = nullstellensatz_certificate(n, nc)
        assert check_nullstellensatz(n, nc, sym, R)
        ctx, fl = _flint_cofactors_in_v(n, nc, R)
        assert [to_flint(c, ctx) for c in sym] == fl


@pytest.mark.parametrize("n", range(3, 10))
def test_points_route_agrees_with_the_exact_route(n):
    rng = random.Random(n)
    for nc in range(1, n):
        exact = cert.check_certificate(n, nc, "exact")
        points = cert.check_certificate(n, nc, "points", rng=rng)
        assert exact["holds"] is points["holds"] is True
        assert exact["strength"] == "exact" and points["strength"] == "probabilistic"
        assert exact["term_products"] == cert.expansion_terms(n, nc)
        assert points["error_bound"] == float(Fraction(n - 1, 2 * cert.BOUND + 1) ** cert.POINTS)


def _mutated(n, nc, Y, w, one, scalar):
    c = cert.node_cofactors(n, nc, Y, w[nc - 1], one, scalar)
    c[1] = c[1] + Y[0] * scalar(Fraction(1, 3))  # a wrong c_2: off by s_1/3
    return c


@pytest.mark.parametrize("n,nc", [(4, 3), (6, 2), (7, 6), (9, 5)])
def test_a_wrong_cofactor_is_rejected_by_both_routes(n, nc):
    assert cert.check_certificate(n, nc, "exact", cofactors=_mutated)["holds"] is False
    assert cert.check_certificate(n, nc, "points", rng=random.Random(0), cofactors=_mutated)["holds"] is False


def test_the_certificate_needs_nc_at_most_n_minus_1():
    with pytest.raises(ValueError):
        cert.check_certificate(5, 5)
    with pytest.raises(ValueError):
        cert.check_certificate(2, 1)


def test_partial_sum_variables_keep_s_small():
    """In Y_j = s_1 - S_j, s_k has at most Nc (k-1) terms (vs C(n+Nc-3, Nc-1) Nc in v, w)."""
    ctx, Y, w, s = cert.endpoint_flint(10, 9)
    assert all(len(s[k - 1]) <= 9 * (k - 1) for k in range(2, 11))


def test_auto_route_switches_to_points_above_the_term_limit():
    small = cert.check_certificate(8, 7, "auto", term_limit=10**9)
    big = cert.check_certificate(8, 7, "auto", term_limit=10, rng=random.Random(1))
    assert small["route"] == "exact" and big["route"] == "points"
    assert "Schwartz-Zippel" not in small and "(7/" in big["schwartz_zippel"]


def test_horizon_row_above_groebner_size_is_certified_exactly_without_groebner():
    row = horizon_row(9, 8, random.Random(0))
    c = row.certificate
    assert row.surjective is False and c["strength"] == "exact" and c["kind"] == "nullstellensatz"
    assert "skipped" in c["groebner"] and c["nullstellensatz"]["expanded_to_zero"] is True


def test_horizon_row_on_the_points_route_is_probabilistic():
    row = horizon_row(7, 6, random.Random(0), groebner=False, term_limit=0)
    ns = row.certificate["nullstellensatz"]
    assert ns["route"] == "points" and ns["strength"] == "probabilistic" and ns["holds"]
    # the sympy derivation still runs at this size: the row's strength is the strongest confirming route
    assert row.certificate["strength"] == "exact"
    row = horizon_row(10, 9, random.Random(0), term_limit=0)
    assert row.certificate["strength"] == "probabilistic" and row.surjective is False
    assert row.certificate["nullstellensatz"]["check"]["points"] == cert.POINTS


def test_the_points_of_a_probabilistic_row_replay_from_its_seed():
    row = horizon_row(12, 11, random.Random(3), term_limit=0)
    ev = row.certificate["nullstellensatz"]["check"]
    again = cert.check_points(12, 11, random.Random(ev["seed"]))
    assert again["holds"] and again["first_point"] == ev["first_point"]


def test_p1_necessary_is_as_strong_as_its_weakest_row(monkeypatch):
    import paper_checks
    from paper_checks import proposition1
    from paper_checks.claim import Context

    monkeypatch.setattr(cert, "EXACT_TERM_LIMIT", 0)
    monkeypatch.setattr(proposition1, "_ROWS", {})
    claim = paper_checks.run_check("P1-necessary", Context(n=10, seed=7))
    # the verdict rests on the argument for every n (proof); the rows of this n confirm it, as strong as the weakest
    assert claim.status == "holds" and claim.strength == "proof"
    assert (
        claim.evidence["proof"]["rows_strength"] == "probabilistic" and claim.evidence["proof"]["confirmed_by_this_n"]
    )
    assert claim.sizes["Nc_probabilistic"] and claim.evidence["random_points"]["seed"] == 7
    assert all(
        b["degree"] == 9 and b["values"] == 4294967297 and b["points"] == 3
        for b in claim.evidence["random_points"]["bounds"]
    )
    assert all("(9/4294967297)^3" in b for b in claim.evidence["random_points"]["schwartz_zippel"].values())
