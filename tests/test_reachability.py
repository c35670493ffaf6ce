"""Proposition 1: certificates of (un)reachability, re-verified independently of how they were found."""

from __future__ import annotations

import json
import random
from fractions import Fraction

import pytest
from hypothesis import given
from hypothesis import strategies as st
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from liealg.chained.group import endpoint
from liealg.chained.reachability import (
    check_nullstellensatz,
    endpoint_polys,
    exact_rank,
    full_rank_v,
    generating_function_holds,
    generic_jacobian_rank,
    groebner_certificate,
    hardest_target,
    hermite_multiplicity,
    horizon_row,
    horizon_table,
    jacobian_rank_at,
    moment_identity_holds,
    nonzero_maximal_minor,
    nullstellensatz_certificate,
    solve_exact,
    solve_min_norm,
    surjectivity_witness,
    w_matrix,
)

rationals = st.fractions(min_value=-20, max_value=20, max_denominator=12)


def _dm_rank(matrix) -> int:
    rows = [[QQ(x.numerator, x.denominator) for x in r] for r in matrix]
    return DomainMatrix(rows, (len(rows), len(rows[0])), QQ).rank()


# --- exact linear algebra, cross-checked with sympy's DomainMatrix --------------------------------


@given(st.lists(st.lists(rationals, min_size=4, max_size=4), min_size=1, max_size=4))
def test_exact_rank_matches_domainmatrix(rows):
    assert exact_rank(rows) == _dm_rank(rows)


@given(
    st.lists(st.lists(rationals, min_size=5, max_size=5), min_size=3, max_size=3),
    st.lists(rationals, min_size=3, max_size=3),
)
def test_solvers_return_exact_solutions(rows, rhs):
    x = solve_exact(rows, rhs)
    if x is None:
        aug = [r + [b] for r, b in zip(rows, rhs)]
        assert exact_rank(aug) > exact_rank(rows)
    else:
        assert [sum(a * b for a, b in zip(r, x)) for r in rows] == rhs
    if exact_rank(rows) == 3:
        y = solve_min_norm(rows, rhs)
        assert [sum(a * b for a, b in zip(r, y)) for r in rows] == rhs


def test_nonzero_maximal_minor_is_a_replayable_certificate():
    A = w_matrix([1, 1, 1, -3], 4)
    cols, det = nonzero_maximal_minor(A)
    sub = [[r[c] for c in cols] for r in A]
    rows = [[QQ(x.numerator, x.denominator) for x in r] for r in sub]
    assert det != 0 and DomainMatrix(rows, (3, 3), QQ).det() == QQ(det.numerator, det.denominator)


# --- the endpoint map and its structure ------------------------------------------------------------


@pytest.mark.parametrize("n", range(2, 8))
def test_moment_form_of_the_endpoint_map_holds(n):
    for nc in range(1, n + 2):
        assert moment_identity_holds(n, nc)


@pytest.mark.parametrize("n", range(2, 10))
def test_group_law_is_the_generating_function_product(n):
    assert generating_function_holds(n)


@pytest.mark.parametrize("n", range(2, 8))
def test_generic_jacobian_rank_is_min_n_2nc(n):
    rng = random.Random(n)
    for nc in range(1, n + 2):
        result = generic_jacobian_rank(n, nc, rng)
        assert result["certified"] and result["rank"] == min(n, 2 * nc)


def test_jacobian_rank_drops_at_a_degenerate_point():
    # all moves zero in v: only the w directions and v directions of the first row survive
    assert jacobian_rank_at(5, [0, 0, 0], [0, 0, 0]) < 5


def test_w_matrix_columns_replay_the_endpoint():
    vs = [Fraction(1, 2), Fraction(-3), Fraction(2)]
    ws = [Fraction(5), Fraction(-1, 3), Fraction(7, 2)]
    A = w_matrix(vs, 5)
    s = endpoint(vs, ws, n=5)
    assert [sum(a * w for a, w in zip(row, ws)) for row in A] == s[1:]


# --- unreachable rows: Groebner bases by two algorithms, Nullstellensatz by expansion --------------


@pytest.mark.parametrize("n", range(3, 7))
def test_p1_necessary_groebner_basis_is_one_by_two_algorithms(n):
    for nc in range(1, n):
        assert groebner_certificate(n, nc, "buchberger") == [1]
        assert groebner_certificate(n, nc, "f5b") == [1]


@pytest.mark.parametrize("n", range(3, 6))
def test_p1_necessary_groebner_basis_is_one_without_eliminations(n):
    for nc in range(1, n):
        assert groebner_certificate(n, nc, "buchberger", eliminate=False) == [1]


@pytest.mark.parametrize("n", range(3, 8))
def test_p1_necessary_nullstellensatz_identity_expands_to_zero(n):
    for nc in range(1, n):
        R, cof = nullstellensatz_certificate(n, nc)
        assert check_nullstellensatz(n, nc, cof, R)
        # the identity 1 = sum c_k s_k - (s_n - 1) itself, expanded
        _, _, _, s = endpoint_polys(n, nc)
        one = sum((c * s[k] for k, c in enumerate(cof)), R.zero) - (s[n - 1] - 1)
        assert one == R.one


def test_nullstellensatz_check_rejects_a_wrong_certificate():
    R, cof = nullstellensatz_certificate(5, 4)
    bad = list(cof)
    bad[2] = bad[2] + R.gens[0]
    assert not check_nullstellensatz(5, 4, bad, R)


def test_groebner_basis_is_not_one_when_e_n_is_reachable():
    assert groebner_certificate(4, 4) != [1]
    assert groebner_certificate(2, 1) != [1]


@given(st.integers(3, 6), st.data())
def test_p1_degenerate_controls_do_not_reach_e_n(n, data):
    """v with sum 0, in the families (A.33) divides by, never lets s_2..s_{n-1} = 0 leave s_n free."""
    nc = data.draw(st.integers(2, n - 1))
    head = data.draw(st.lists(st.integers(-3, 3).map(Fraction), min_size=nc - 1, max_size=nc - 1))
    vs = head + [-sum(head, Fraction(0))]
    A = w_matrix(vs, n)
    assert exact_rank(A) == exact_rank(A[:-1])


# --- reachable rows: witnesses and full rank --------------------------------------------------------


@pytest.mark.parametrize("n", range(2, 8))
def test_p1_sufficient_full_rank_witnesses(n):
    for nc in (n, n + 1):
        wit = surjectivity_witness(n, nc)
        assert wit is not None and wit["homogeneous"]
        for key, total in (("sum0", 0), ("sum1", 1)):
            vs = [Fraction(x) for x in wit[key]["v"]]
            assert sum(vs) == total
            A = w_matrix(vs, n)
            assert _dm_rank(A) == n - 1


@given(st.integers(2, 6), st.data())
def test_distinct_partial_sums_give_full_rank(n, data):
    steps = data.draw(st.lists(st.fractions(-5, 5, max_denominator=6).filter(lambda x: x != 0), min_size=n, max_size=n))
    vs = steps
    sums = [sum(vs[:m], Fraction(0)) for m in range(n)]
    if len(set(sums)) == n:
        assert exact_rank(w_matrix(vs, n)) == n - 1


@given(st.integers(3, 6), st.data())
def test_sum_zero_and_short_horizon_is_rank_deficient(n, data):
    nc = data.draw(st.integers(1, n - 1))
    head = data.draw(st.lists(rationals, min_size=nc - 1, max_size=nc - 1))
    vs = head + [-sum(head, Fraction(0))]
    assert exact_rank(w_matrix(vs, n)) < n - 1


def test_nc_n_minus_1_reaches_everything_off_the_hyperplane_s1_zero():
    for n in range(3, 7):
        assert full_rank_v(n, n - 1, 1) is not None
        assert full_rank_v(n, n - 2, 1) is None


def test_n2_nc1_is_onto_a_counterexample_to_necessity():
    row = horizon_row(2, 1)
    assert row.surjective is True and row.hardest_reachable is True
    assert endpoint(
        [Fraction(x) for x in row.witness["v"]], [Fraction(x) for x in row.witness["w"]], n=2
    ) == hardest_target(2)


@pytest.mark.parametrize("n", range(2, 7))
def test_every_row_has_a_replayable_certificate(n):
    for row in horizon_table(n):
        if row.surjective:
            vs = [Fraction(x) for x in row.witness["v"]]
            ws = [Fraction(x) for x in row.witness["w"]]
            assert len(vs) == row.nc and endpoint(vs, ws, n=n) == hardest_target(n)
        else:
            assert row.surjective is False and row.nc < n
            assert row.certificate["groebner_basis"] == [1] == row.certificate["groebner_basis_f5b"]
            assert row.certificate["nullstellensatz"]["expanded_to_zero"] is True
    assert [r.surjective for r in horizon_table(n)] == [nc >= n or n == 2 for nc in range(1, n + 2)]


# --- command line ----------------------------------------------------------------------------------


def test_horizon_cli_json_shape(tmp_path, capsys):
    from verify.cli import main

    path = tmp_path / "h.json"
    assert main(["horizon", "--n", "4", "--json", str(path), "-q"]) == 0
    out = capsys.readouterr().out
    assert "rank" in out and "proves nothing" in out
    data = json.loads(path.read_text())
    assert data["n"] == 4 and [r["nc"] for r in data["rows"]] == [1, 2, 3, 4, 5]
    for r in data["rows"]:
        assert {"nc", "jacobian_rank", "hardest_reachable", "surjective", "certificate", "witness"} <= set(r)
        assert "kind" in r["certificate"]
        if r["witness"] is not None:
            assert all(isinstance(x, str) for x in r["witness"]["v"] + r["witness"]["w"])
            vs = [Fraction(x) for x in r["witness"]["v"]]
            ws = [Fraction(x) for x in r["witness"]["w"]]
            assert endpoint(vs, ws, n=4) == hardest_target(4)


def test_horizon_cli_refuses_a_too_large_n(capsys):
    from verify.cli import main

    assert main(["horizon", "--n", "40"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--budget" in err


def test_horizon_cli_bad_input_is_one_line(capsys):
    from verify.cli import main

    assert main(["horizon", "--n", "1"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


@given(st.integers(2, 6), st.lists(st.integers(-2, 2).map(Fraction), min_size=1, max_size=7))
def test_rank_of_w_map_is_full_iff_hermite_multiplicity_reaches_n(n, vs):
    """General argument: rank A(v) = n-1 iff (distinct partial sums S_0..S_Nc) + (nodes of zero moves) >= n."""
    assert (exact_rank(w_matrix(vs, n)) == n - 1) == (hermite_multiplicity(vs) >= n)
