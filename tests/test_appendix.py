"""The objects of the proof (A.19)-(A.33): derived by the engine versus printed, exact and numeric."""

from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from liealg.chained import appendix as ap
from liealg.chained.group import endpoint
from liealg.exact.polyring import (
    ControlPoint,
    bareiss,
    berkowitz_det,
    berkowitz_det_flint,
    control_ring,
    det_fraction,
    det_ring,
    evaluate,
    to_flint,
)

rationals = st.fractions(min_value=-6, max_value=6, max_denominator=10)
nonzero = rationals.filter(lambda x: x != 0)


def controls(min_nc=3, max_nc=6):
    return st.integers(min_nc, max_nc).flatmap(lambda Nc: st.lists(rationals, min_size=Nc, max_size=Nc))


def point(vs, lam=()):
    return ControlPoint(len(vs), tuple(vs), lam=tuple(lam))


def generic(vs):
    """No factor of the proof vanishes at ``vs`` (v_Nc already closed)."""
    Nc = len(vs)
    C = point(vs)
    bad = [C.run(a, b) for a, b in ap.genericity_factors(Nc)] + list(vs)
    if Nc > 3:
        bad.append(ap.Q_sum(Nc, C))
    return all(x != 0 for x in bad)


# ----------------------------------------------------------------------------- (A.19)-(A.23), exact


@given(controls(1, 6), st.integers(3, 7), st.data())
def test_a19_endpoint_is_linear_in_w_with_matrix_B(vs, n, data):
    ws = data.draw(st.lists(rationals, min_size=len(vs), max_size=len(vs)))
    s = endpoint(vs, ws, n=n)
    B = ap.B_at(n, vs)
    assert s[0] == sum(vs) and s[1] == sum(ws)
    assert s[2:] == [sum(B[i][j] * ws[j] for j in range(len(vs))) for i in range(n - 2)]


@given(controls(1, 6), st.integers(3, 7))
def test_a20_B_printed_equals_derived_at_rational_controls(vs, n):
    assert ap.B_at(n, vs) == ap.B_printed(n, len(vs), point(vs))


@pytest.mark.parametrize("Nc,n", [(2, 4), (3, 5), (4, 6)])
def test_a20_B_printed_equals_derived_in_the_ring(Nc, n):
    C, B = ap.B_derived(n, Nc)
    assert B == ap.B_printed(n, Nc, C)


@given(controls(3, 6), st.integers(3, 7), st.data())
def test_a21_elimination_kills_s1_s2_and_leaves_Bbar(vbar, n, data):
    Nc = len(vbar) + 1
    wbar = data.draw(st.lists(rationals, min_size=Nc - 1, max_size=Nc - 1))
    vs = ap.close_chain(vbar)
    s = endpoint(vs, wbar + [-sum(wbar)], n=n)
    Bb = ap.Bbar_at(n, vbar)
    assert s[:2] == [0, 0]
    assert s[2:] == [sum(Bb[i][j] * wbar[j] for j in range(Nc - 1)) for i in range(n - 2)]


@given(controls(2, 6), st.integers(3, 7))
def test_a22_Bbar_minus_reading_equals_derived(vbar, n):
    Nc = len(vbar) + 1
    assert ap.Bbar_at(n, vbar) == ap.Bbar_printed(n, Nc, point(ap.close_chain(vbar)), -1)


def test_a22_plus_reading_fails():
    vbar = [Fraction(1), Fraction(2)]
    assert ap.Bbar_at(4, vbar) != ap.Bbar_printed(4, 3, point(ap.close_chain(vbar)), +1)


@given(controls(2, 7), st.integers(3, 9))
def test_a22_sum_vanishes(vbar, n):
    Nc = len(vbar) + 1
    Bp = ap.Bbar_printed(n, Nc, point(ap.close_chain(vbar)), -1)
    assert all(sum(vbar[j] * Bp[i][j] for j in range(Nc - 1)) == 0 for i in range(n - 2))


@pytest.mark.parametrize("Nc", [3, 4, 5])
def test_a22_sum_vanishes_in_the_ring(Nc):
    C = control_ring(Nc)
    Bp = ap.Bbar_printed(Nc + 2, Nc, C, -1)
    assert all(sum((C.v[j] * Bp[i][j] for j in range(Nc - 1)), C.zero) == 0 for i in range(Nc))


@pytest.mark.parametrize("Nc,n", [(3, 5), (4, 5), (5, 6)])
def test_a23_lambda_change_leaves_D(Nc, n):
    C, D, residual = ap.D_derived(n, Nc)
    _, Bbar, _ = ap.Bbar_derived(n, Nc, C)
    assert all(r == 0 for r in residual)
    assert D == [row[: Nc - 2] for row in Bbar]


# ----------------------------------------------------------------------------- numerics against the ODE

floats = st.floats(min_value=-1.2, max_value=1.2, allow_nan=False, allow_infinity=False)


def _ode(t, x, v, w):
    return np.concatenate(([v, w], x[1:-1] * v))


def _integrate(vs, ws, n):
    x = np.zeros(n)
    for v, w in zip(vs, ws):
        x = solve_ivp(_ode, (0.0, 1.0), x, args=(v, w), rtol=1e-10, atol=1e-12).y[:, -1]
    return x


@settings(max_examples=15, deadline=None)
@given(st.lists(floats, min_size=2, max_size=5), st.integers(3, 6))
def test_a20_B_matches_solve_ivp(vs, n):
    """Column j of B is s(v, e_j) minus nothing: integrate the ODE (6) with w = e_j."""
    Nc = len(vs)
    B = np.array(ap.B_printed(n, Nc, ControlPoint(Nc, tuple(vs), one=1.0, zero=0.0)), dtype=float)
    for j in range(Nc):
        e = [0.0] * Nc
        e[j] = 1.0
        assert np.allclose(_integrate(vs, e, n)[2:], B[:, j], rtol=1e-8, atol=1e-9)


@settings(max_examples=15, deadline=None)
@given(st.lists(floats, min_size=3, max_size=5), st.data())
def test_a19_s_matches_solve_ivp(vs, data):
    ws = data.draw(st.lists(floats, min_size=len(vs), max_size=len(vs)))
    n = 6
    assert np.allclose(_integrate(vs, ws, n), np.array(endpoint(vs, ws, n=n), dtype=float), rtol=1e-8, atol=1e-9)


# ----------------------------------------------------------------------------- the constraint set


def _constraint(vbar, a, b, n):
    vs, ws = ap.constraint_point(vbar, a, b)
    s = endpoint(vs, ws, n=n)
    return vs, ws, s


@given(st.integers(3, 6).flatmap(lambda Nc: st.lists(nonzero, min_size=Nc - 1, max_size=Nc - 1)), nonzero, nonzero)
def test_a33_holds_for_random_controls(vbar, a, b):
    Nc = len(vbar) + 1
    n = Nc + 3
    assume(generic(ap.close_chain(vbar)))
    vs, ws, s = _constraint(vbar, a, b, n)
    assert all(x == 0 for x in s[: Nc - 1])  # a point of s_1 = ... = s_{Nc-1} = 0
    for q in range(1, n - Nc + 1):
        P = ap.P_printed(Nc, q, point(vs))
        assert s[Nc + q - 1] == s[Nc - 1] * P
        assert P == ap.P_closed_form_poly(Nc, q, point(vs))


@given(st.integers(3, 6).flatmap(lambda Nc: st.lists(nonzero, min_size=Nc - 1, max_size=Nc - 1)), nonzero, nonzero)
def test_a27_and_a32_hold_on_the_constraint_set(vbar, a, b):
    Nc = len(vbar) + 1
    n = Nc + 2
    assume(generic(ap.close_chain(vbar)))
    vs, ws, s = _constraint(vbar, a, b, n)
    lam = ap.lambdas(vs, ws)
    D = ap.D_at(n, vbar)
    dE = det_fraction(ap.E_matrix(D, Nc)) if Nc > 3 else Fraction(1)
    for q in range(n - Nc + 1):
        dF = det_fraction(ap.F_matrix(D, Nc, q))
        assert s[Nc + q - 1] * (-1) ** (Nc - 3) * dE == dF * lam[0]  # (A.27)
        num, den = ap.s_A32_printed(Nc, q, point(vs, lam), "sums")
        assert s[Nc + q - 1] * den == num  # (A.32), 'sums' reading


def test_a32_products_reading_fails():
    vbar = [Fraction(1), Fraction(2), Fraction(4)]
    vs, ws, s = _constraint(vbar, 1, 1, 5)
    lam = ap.lambdas(vs, ws)
    num, den = ap.s_A32_printed(4, 0, point(vs, lam), "products")
    assert s[3] * den != num


def test_a24_row_index_reading_fails_and_s_index_holds():
    vbar = [Fraction(1), Fraction(2), Fraction(4)]
    Nc, n = 4, 6
    vs, ws, s = _constraint(vbar, 1, 2, n)
    lam = ap.lambdas(vs, ws)
    D = ap.D_at(n, vbar)
    _, _, b, R = ap.partition(D, Nc, Nc, "s-index")
    assert s[Nc - 1] == b * lam[0] + R[0] * lam[1]
    _, _, b, R = ap.partition(D, Nc, Nc, "row-index")
    assert s[Nc - 1] != b * lam[0] + R[0] * lam[1]


# ----------------------------------------------------------------------------- determinants, P, factored forms


@pytest.mark.parametrize("Nc", [3, 4, 5])
def test_a30_a31_determinants_two_routes_and_printed(Nc):
    n = Nc + 2
    C, D, _ = ap.D_derived(n, Nc)
    import flint

    ctx = flint.fmpq_mpoly_ctx.get(tuple(str(g) for g in C.ring.gens), "lex")
    for q in range(3):
        F = ap.F_matrix(D, Nc, q)
        d = det_ring(F)
        assert to_flint(d, ctx) == berkowitz_det_flint(F)
        assert d == ap.det_F_printed(Nc, q, C)
        # (A.28): leading minors are the products of the printed U_ii
        prods, acc = [], C.one
        for u in ap.U_printed(Nc, q, C):
            acc *= u
            prods.append(acc)
        assert bareiss(F) == prods
    if Nc > 3:
        assert det_ring(ap.E_matrix(D, Nc)) == ap.det_E_printed(Nc, C)


@given(
    st.integers(1, 6).flatmap(lambda m: st.lists(st.lists(rationals, min_size=m, max_size=m), min_size=m, max_size=m))
)
def test_determinant_routes_agree_on_rational_matrices(M):
    assert det_fraction(M) == berkowitz_det(M, Fraction(0), Fraction(1))
    assert det_fraction(M) == sympy.Matrix(M).det()


@pytest.mark.parametrize("Nc,q", [(3, 0), (3, 2), (4, 1), (5, 2), (6, 1), (7, 2)])
def test_p_closed_form_equals_printed_a29(Nc, q):
    C = control_ring(Nc)
    assert ap.P_printed(Nc, q, C) == ap.P_closed_form_poly(Nc, q, C)
    S = sympy.symbols(f"S_1:{Nc}")
    v = sympy.symbols(f"v1:{Nc}")
    expr = ap.P_closed_form(Nc, q).subs({S[m]: sum(v[: m + 1]) for m in range(Nc - 1)}, simultaneous=True)
    assert sympy.Poly(expr, *v) == sympy.Poly(ap.P_printed(Nc, q, C).as_expr(), *v)


@pytest.mark.parametrize("Nc", [3, 4, 5])
def test_detf_factored_matches_derived(Nc):
    C, D, _ = ap.D_derived(Nc + 1, Nc)
    d = det_ring(ap.F_matrix(D, Nc, 1))
    expr = ap.det_F_factored(Nc, 1)
    S = sympy.symbols(f"S_1:{Nc}")
    v = sympy.symbols(f"v1:{Nc}")
    expr = expr.subs({S[m]: sum(v[: m + 1]) for m in range(Nc - 1)}, simultaneous=True)
    assert sympy.expand(expr - d.as_expr()) == 0


@pytest.mark.parametrize("Nc", [4, 5, 6])
def test_dete_factored_matches_derived(Nc):
    C, D, _ = ap.D_derived(Nc - 1, Nc)
    d = det_ring(ap.E_matrix(D, Nc))
    expr = ap.det_E_factored(Nc)
    S = sympy.symbols(f"S_1:{Nc - 1}")
    T = sympy.symbols(f"T_1:{Nc - 1}")
    v = sympy.symbols(f"v1:{Nc}")
    subs = {S[m]: sum(v[: m + 1]) for m in range(Nc - 2)}
    subs.update({T[m]: sum(v[Nc - 2 - j] for j in range(m + 1)) for m in range(Nc - 2)})
    assert sympy.expand(expr.subs(subs, simultaneous=True) - d.as_expr()) == 0


def test_step4_top_direction_breaks_exactly_on_the_factors():
    """Nc = n = 5: unreachable on S_{Nc-2} = 0 (allowed by the paper's condition), reachable with v_1 = 0."""
    n = 5
    assert ap.top_direction_reachable([Fraction(x) for x in (1, 2, 3, 5)], n)
    assert not ap.top_direction_reachable([Fraction(x) for x in (1, 2, -3, 5)], n)  # S_3 = 0
    assert not ap.top_direction_reachable([Fraction(x) for x in (1, 2, -2, 5)], n)  # v_2 + v_3 = 0
    assert ap.top_direction_reachable([Fraction(x) for x in (0, 2, 3, 5)], n)  # v_1 = 0
    assert ap.top_direction_reachable([Fraction(x) for x in (1, 2, 3, 0)], n)  # v_4 = 0


def test_evaluate_matches_point_arithmetic():
    C = control_ring(4)
    vals = [Fraction(1, 2), Fraction(-3), Fraction(2, 7), Fraction(5)]
    pt = dict(zip(C.v, vals))
    assert evaluate(ap.Q_sum(4, C), pt) == ap.Q_sum(4, ControlPoint(4, tuple(vals)))


@pytest.mark.parametrize("module", ["liealg.chained.appendix", "liealg.exact.polyring", "liealg.chained.group"])
def test_module_examples_run(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module))
    assert result.attempted > 0 and result.failed == 0


def test_appendix_claims_verdicts_at_n5():
    """The claims of paper_checks.appendix compute their verdicts (n = 5): every formula decided."""
    import json

    import paper_checks
    from paper_checks import appendix as pa
    from paper_checks.claim import REGISTRY, Context

    ids = [cid for cid, f in REGISTRY.items() if f.__module__ == pa.__name__]
    assert {
        "A.16",
        "A.16-left-invariance",
        "A.22-sum",
        "A.33",
        "P-closed-form",
        "detE-factored",
        "detF-factored",
    } <= set(ids)
    assert all(f"A.{k}" in ids for k in range(16, 34))
    claims = {cid: paper_checks.run_check(cid, Context(n=5)) for cid in ids}
    for c in claims.values():
        json.dumps(c.to_json())  # the evidence is JSON-serialisable
        assert c.method and c.sizes and c.evidence.get("summary")
    assert claims["A.32-numerator"].status == "corrected" and claims["A.32-numerator"].correction
    assert all(c.status == "holds" for cid, c in claims.items() if cid != "A.32-numerator"), {
        cid: c.evidence["summary"] for cid, c in claims.items() if c.status != "holds"
    }
    assert claims["A.22"].evidence["plus_reading"] is False
    assert claims["A.24"].evidence["readings"] == {"s-index": True, "row-index": False}
    assert claims["A.32"].evidence["readings"] == {"sums": True, "products": False}


@pytest.mark.parametrize("n", [5, 6, 7])
def test_a32_numerator_counterexamples_hold_under_every_reading(n):
    """Issue 19, point 6: the paper's condition holds under each reading the transcription allows, yet the
    numerator vanishes (and s_n is unreachable); a nonzero numerator with the condition failing under every reading."""
    import paper_checks
    from paper_checks import appendix as pa
    from paper_checks.claim import Context

    c = paper_checks.run_check("A.32-numerator", Context(n=n))
    assert c.status == "corrected" and c.correction
    cex, cex2 = c.evidence["sufficiency_counterexample"], c.evidence["necessity_counterexample"]
    assert set(cex["paper_condition_by_reading"]) == set(pa.STEP4_READINGS) == set(c.evidence["readings"])
    assert all(cex["paper_condition_by_reading"].values()) and cex["numerator"] == "0"
    assert cex["top_direction_reachable"] is False
    assert not any(cex2["paper_condition_by_reading"].values()) and cex2["numerator"] != "0"
    # replay the readings from the printed v
    Cp = ControlPoint(n, tuple(Fraction(x) for x in cex["v"]))
    assert all(pa._paper_condition(Cp, n, r) for r in pa.STEP4_READINGS)
    assert pa._numerator_at(Cp, n) == 0
    parts = {p["name"]: p["status"] for p in c.evidence["parts"]}
    assert (
        parts["condition gives a nonzero numerator"] == "fails"
        and parts["nonzero numerator gives solutions"] == "fails"
    )


@pytest.mark.parametrize("Nc", [4, 5, 6])
def test_a32_numerator_factors_are_the_step4_numerator_conditions(Nc):
    """step4_conditions()["numerator"] multiplies to the numerator of (A.32) (q = 0, lambda_1 = 1)."""
    C = control_ring(Nc)
    num, _ = ap.s_A32_printed(Nc, 0, C, "sums")
    v = sympy.symbols(f"v1:{Nc}")
    lam = sympy.Symbol("l1")
    prod = sympy.Mul(*ap.step4_conditions(Nc)["numerator"])
    assert sympy.expand(num.as_expr() - (-1) ** (Nc - 1) * prod * lam) == 0
    # the printed condition misses S_{Nc-2} (a sum of exactly Nc-2 successive controls)
    assert sympy.Add(*v[: Nc - 2]) not in ap.step4_conditions(Nc)["paper"]
    assert sympy.Add(*v[: Nc - 2]) in ap.step4_conditions(Nc)["numerator"]


def test_appendix_claims_come_from_one_registry_and_one_skeleton():
    """Issue 21, point 2: one table of identities, the size guard once, costs from a measurement."""
    from paper_checks import appendix as pa
    from paper_checks.appendix_costs import MEASURED_SECONDS
    from paper_checks.claim import REGISTRY, Context, NotApplicable

    ids = [cid for cid, f in REGISTRY.items() if f.__module__ == pa.__name__]
    assert ids == [i.id for i in pa.IDENTITIES]
    assert set(MEASURED_SECONDS) == set(ids)
    assert {i.work for i in pa.IDENTITIES} <= {"nc", "ncq", "n3", "const"}
    for identity in pa.IDENTITIES:
        if identity.guard is None:
            continue
        with pytest.raises(NotApplicable):
            pa._run_identity(identity, Context(n=2))
    # the points a check draws are its own: nothing is kept between checks
    assert pa._SAMPLES.get() is None
