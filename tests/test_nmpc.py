"""Tests of the NMPC of Sections IV-V (liealg.nmpc, verify nmpc)."""

from __future__ import annotations

import json
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from liealg.chained import group
from liealg.nmpc import (
    PAPER_X0,
    NMPCSettings,
    cost,
    expand_moves,
    flow_float,
    homogeneous_norm,
    interval_max_abs,
    paper_settings,
    predict,
    predict_with_jacobian,
    simulate,
    solve,
    stationary_zero_plan,
    zero_plan_gradient,
)

small = st.fractions(min_value=-2, max_value=2, max_denominator=50)


def _exact_states(x0, u, s: NMPCSettings, substeps: int = 1):
    """Exact (Fraction) states of the prediction at every sub-step, via liealg.chained.group."""
    moves = expand_moves(np.zeros((s.Nc, 2)), s.Np, s.tail)  # shape only
    idx = [min(j, s.Nc - 1) if (j < s.Nc or s.tail == "hold") else None for j in range(len(moves))]
    x = list(x0)
    out = []
    for i in idx:
        v, w = (u[i][0], u[i][1]) if i is not None else (Fraction(0), Fraction(0))
        for m in range(1, substeps + 1):
            out.append(group.flow(x, v, w, Fraction(m, substeps) * Fraction(s.Te)))
        x = out[-1]
    return out


# -- the exact discrete model -------------------------------------------------------------------
@given(st.lists(small, min_size=5, max_size=5), small, small, st.sampled_from([Fraction(1), Fraction(1, 3)]))
def test_flow_float_matches_exact_group_flow(x, v, w, t):
    exact = group.flow(x, v, w, t)
    approx = flow_float([float(c) for c in x], float(v), float(w), float(t))
    assert np.allclose(approx, [float(c) for c in exact], rtol=1e-12, atol=1e-12)


@settings(max_examples=25)
@given(
    st.lists(small, min_size=5, max_size=5),
    st.lists(st.tuples(small, small), min_size=3, max_size=3),
    st.sampled_from(["hold", "zero"]),
    st.sampled_from([1, 3]),
)
def test_eq11_prediction_matches_exact_group_law(x0, u, tail, substeps):
    s = NMPCSettings(n=5, Np=6, Nc=3, tail=tail)
    exact = np.array([[float(c) for c in row] for row in _exact_states(x0, u, s, substeps)])
    X, _ = predict_with_jacobian([float(c) for c in x0], np.array(u, dtype=float), s, substeps=substeps)
    assert np.allclose(X, exact, rtol=1e-11, atol=1e-11)
    if substeps == 1:
        assert np.allclose(predict([float(c) for c in x0], np.array(u, dtype=float), s), exact, rtol=1e-11, atol=1e-11)


@pytest.mark.parametrize("n,Np,Nc,tail", [(5, 6, 3, "hold"), (4, 5, 5, "hold"), (5, 4, 2, "zero"), (3, 3, 1, "hold")])
def test_analytic_jacobian_matches_exact_polynomial_derivative(n, Np, Nc, tail):
    """The Jacobian is checked against the exact derivative of the group-law polynomials (sympy ring over QQ)."""
    from sympy import QQ
    from sympy.polys.rings import ring

    names = [f"{c}{i}" for i in range(Nc) for c in "vw"]
    R, *gens = ring(",".join(names), QQ)
    rng = np.random.default_rng(7)
    x0 = [Fraction(int(a), 7) for a in rng.integers(-7, 8, size=n)]
    s = NMPCSettings(n=n, Np=Np, Nc=Nc, tail=tail)
    u_sym = [(gens[2 * i], gens[2 * i + 1]) for i in range(Nc)]
    states = _exact_states([R(c) for c in x0], u_sym, s)
    point = [Fraction(int(a), 5) for a in rng.integers(-6, 7, size=2 * Nc)]
    X, S = predict_with_jacobian([float(c) for c in x0], np.array(point, dtype=float).reshape(Nc, 2), s)
    for j, row in enumerate(states):
        for k, poly in enumerate(row):
            poly = R(poly)
            assert float(poly(*point)) == pytest.approx(X[j, k], rel=1e-11, abs=1e-11)
            for l, g in enumerate(gens):
                exact = poly.diff(g)(*point) if poly.diff(g) != 0 else 0
                assert float(exact) == pytest.approx(S[j, k, l], rel=1e-10, abs=1e-10)


def test_substep_jacobian_matches_central_differences():
    s = paper_settings(3)
    rng = np.random.default_rng(1)
    x0, z = rng.normal(size=5), rng.normal(size=10)
    _, S = predict_with_jacobian(x0, z.reshape(5, 2), s, substeps=4)
    h = 1e-6
    fd = np.stack(
        [
            (
                predict_with_jacobian(x0, (z + h * e).reshape(5, 2), s, 4)[0]
                - predict_with_jacobian(x0, (z - h * e).reshape(5, 2), s, 4)[0]
            )
            / (2 * h)
            for e in np.eye(10)
        ],
        axis=2,
    )
    assert np.abs(fd - S).max() < 1e-6 * max(1.0, np.abs(S).max())


def test_eq13_14_cost_has_weights_alpha_power():
    s = NMPCSettings(alpha=3.0, q1=(1, 2, 3, 4, 5))
    rng = np.random.default_rng(2)
    x0, u = rng.normal(size=5), rng.normal(size=(5, 2))
    X = predict(x0, u, s)
    expected = sum(3.0**j * np.dot(np.array([1, 2, 3, 4, 5]) * X[j], X[j]) for j in range(10))
    assert cost(x0, u, np.zeros(5), s) == pytest.approx(expected, rel=1e-12)


def test_moves_after_nc_are_held_at_the_last_free_move():
    u = np.array([[1.0, 2.0], [3.0, 4.0]])
    assert expand_moves(u, 4).tolist() == [[1, 2], [3, 4], [3, 4], [3, 4]]
    assert expand_moves(u, 4, "zero").tolist() == [[1, 2], [3, 4], [0, 0], [0, 0]]


# -- constraints between samples -----------------------------------------------------------------
@given(st.lists(st.floats(-2, 2), min_size=5, max_size=5), st.floats(-2, 2), st.floats(-2, 2))
def test_interval_max_abs_matches_dense_sampling(x, v, w):
    exact = interval_max_abs(x, v, w, 1.0)
    dense = np.max(np.abs([flow_float(x, v, w, t) for t in np.linspace(0, 1, 801)]), axis=0)
    assert np.all(exact >= dense - 1e-12)
    assert np.all(exact <= dense + 1e-4)  # the dense grid misses at most O(h^2) of a smooth peak


# -- settings and bad input ----------------------------------------------------------------------
@pytest.mark.parametrize(
    "changes,message",
    [
        ({"Nc": 11}, "exceeds"),
        ({"Nc": 0}, ">= 1"),
        ({"alpha": 0.5}, "alpha"),
        ({"q1": (1, 1)}, "q1"),
        ({"u_max": (2.0, -1.0)}, "u_max"),
    ],
)
def test_settings_reject_bad_values(changes, message):
    with pytest.raises(ValueError, match=message):
        NMPCSettings(**changes)


@pytest.mark.parametrize(
    "argv,fragment",
    [
        (["--sim", "1", "--nc", "11"], "exceeds"),
        (["--sim", "1", "--nc", "0"], ">= 1"),
        (["--sim", "1", "--x0", "0,0,1"], "--x0 has 3"),
        (["--sim", "3", "--x0", "0,0,0,0,5"], "infeasible"),
        (["--sim", "1", "--alpha", "0.5"], "alpha"),
        (["--sim", "7"], "invalid choice"),
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(argv, fragment, capsys):
    from verify.cli import main

    assert main(["nmpc", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and fragment in err


def test_cli_json_has_the_documented_keys(tmp_path, capsys):
    from verify.cli import main

    out = tmp_path / "run.json"
    assert main(["nmpc", "--sim", "2", "--steps", "12", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    for key in (
        "sim",
        "n",
        "np",
        "nc",
        "x",
        "u",
        "residual",
        "max_abs_u",
        "max_abs_x",
        "max_violation",
        "solve_ms",
        "failures",
    ):
        assert key in data
    assert len(data["x"]) == 13 and len(data["u"]) == 12 and set(data["residual"]) == {"10"}
    assert data["max_abs_u"] <= 2.0 + 1e-12


# -- the solver ----------------------------------------------------------------------------------
def test_lm_reaches_scipy_least_squares_cost_with_bounds():
    from scipy.optimize import least_squares

    from liealg.nmpc.solver import Problem

    s = paper_settings(2)
    x0 = np.array([0.3, -0.2, 0.1, 0.05, -0.02])
    start = np.full((5, 2), 0.3)
    rep = solve(x0, np.zeros(5), s, guess=start)
    prob = Problem(x0, np.zeros(5), s)
    lb, ub = s.bounds()
    ref = least_squares(
        lambda z: prob.residual_jac(z)[0],
        start.ravel(),
        jac=lambda z: prob.residual_jac(z)[1],
        bounds=(lb, ub),
        method="trf",
        xtol=1e-14,
        ftol=1e-14,
        gtol=1e-14,
    )
    ref_cost = prob.cost_of(ref.x)
    assert rep.success and rep.status == "converged"
    assert rep.cost <= ref_cost * (1 + 1e-6) + 1e-9
    assert np.all(np.abs(rep.u) <= 2.0)


def test_zero_plan_is_stationary_for_errors_along_high_brackets():
    s = NMPCSettings()
    for d in range(5):
        x = np.zeros(5)
        x[d] = 0.01
        g = zero_plan_gradient(x, np.zeros(5), s)
        assert (np.abs(g).max() < 1e-12) == (d >= 2) == stationary_zero_plan(x)
    assert not stationary_zero_plan([0, 0, 0, 1, 1])


def test_solve_reports_status_iterations_and_time():
    rep = solve(PAPER_X0[1], np.zeros(5), paper_settings(1), guess=np.full((5, 2), 0.5))
    assert rep.iterations > 0 and rep.njev > 0 and rep.seconds > 0 and rep.status in ("converged", "max_iter")
    assert rep.success == (rep.status == "converged")


# -- closed loops --------------------------------------------------------------------------------
def test_s1_reaches_the_origin_with_nc5_but_not_with_nc2():
    cl5 = simulate(paper_settings(1, multistart=4), PAPER_X0[1], 20)
    cl2 = simulate(paper_settings(1, Nc=2, multistart=4), PAPER_X0[1], 20)
    assert cl5.residual(20) < 1e-4
    assert cl2.residual(20) > 1e-2


def test_s3_state_constraints_hold_between_samples():
    cl = simulate(paper_settings(3, multistart=4), PAPER_X0[3], 12)
    assert cl.max_violation() <= 1e-9
    assert np.abs(cl.u).max() <= 2.0 + 1e-12
    dense = max(np.abs(flow_float(cl.x[k], *cl.u[k], t)).max() for k in range(12) for t in np.linspace(0, 1, 41))
    assert dense <= 4.0 + 1e-9
    assert cl.residual(12) < 1e-3


def test_imc_correction_removes_an_output_disturbance_offset():
    d = np.array([0.1, -0.1, 0.05, 0.0, 0.08])
    s = paper_settings(1, multistart=4)
    x0 = np.array([0.2, 0.1, 0.0, 0.0, 0.1])
    with_imc = simulate(s, x0, 25, output_disturbance=d)
    without = simulate(s, x0, 25, output_disturbance=d, imc="off")
    assert with_imc.residual(25) < 1e-3  # the measured output reaches the reference
    assert without.residual(25) > 0.5 * np.linalg.norm(d)  # the model does, the process output keeps the offset


def test_imc_reset_and_parallel_agree_for_a_perfect_model():
    s = paper_settings(1, multistart=2)
    a = simulate(s, PAPER_X0[4], 8, imc="parallel")
    b = simulate(s, PAPER_X0[4], 8, imc="reset")
    assert np.allclose(a.x, b.x, atol=1e-9)


def test_residual_floor_is_removed_by_the_steering_terminal_mode():
    x0 = np.array([0, 0, 0, 0, 1e-2])
    plain = simulate(paper_settings(1, multistart=4), x0, 20)
    fixed = simulate(paper_settings(1, multistart=4), x0, 20, finish=0.1)
    assert plain.residual(20) > 1e-9  # the stall of claim IV.6
    assert fixed.residual(20) < 1e-13


def test_homogeneous_norm_scales_with_the_dilation():
    x = np.array([0.3, -0.1, 0.2, 0.05, -0.4])
    d = 0.1
    dil = x * d ** np.array([1, 1, 2, 3, 4])
    assert homogeneous_norm(dil) == pytest.approx(d * homogeneous_norm(x))


def test_paper_checks_simulations_claims_are_computed():
    import paper_checks
    from paper_checks.claim import Context

    claim = paper_checks.run_check("S1", Context(n=3))
    assert claim.status == "holds" and claim.sizes["n"] == 5 and claim.sizes["n_asked"] == 3
    json.dumps(claim.to_json())


# -- the fast solver internals (two-product samples, Cholesky Gauss-Newton) ----------------------
@settings(max_examples=25)
@given(
    st.lists(small, min_size=5, max_size=5),
    st.lists(st.tuples(small, small), min_size=3, max_size=3),
    st.sampled_from(["hold", "zero"]),
    st.sampled_from([Fraction(1), Fraction(1, 2)]),
)
def test_eq11_two_product_samples_match_exact_group_law(x0, u, tail, te):
    """The solver's evaluation (_samples) against the exact group law (Fractions) and predict_with_jacobian."""
    from liealg.nmpc.samples import _samples

    s = NMPCSettings(n=5, Np=6, Nc=3, tail=tail, Te=float(te))
    moves = [min(j, 2) if (j < 3 or tail == "hold") else None for j in range(6)]
    x = list(x0)
    exact = []
    for i in moves:
        v, w = u[i] if i is not None else (Fraction(0), Fraction(0))
        x = group.flow(x, v, w, te)
        exact.append([float(c) for c in x])
    z = np.array(u, dtype=float).ravel()
    X, S = _samples(np.array([float(c) for c in x0]), z, s)
    assert np.allclose(X, exact, rtol=1e-11, atol=1e-11)
    X2, S2 = predict_with_jacobian([float(c) for c in x0], z.reshape(3, 2), s)
    assert np.allclose(X, X2, rtol=1e-12, atol=1e-12) and np.allclose(S, S2, rtol=1e-11, atol=1e-11)


@pytest.mark.parametrize("n,Np,Nc,tail", [(2, 3, 2, "hold"), (3, 4, 1, "hold"), (4, 5, 5, "hold"), (6, 8, 3, "zero")])
def test_two_product_jacobian_matches_exact_polynomial_derivative(n, Np, Nc, tail):
    """The solver's Jacobian against the exact derivative of the group-law polynomials (sympy ring over QQ)."""
    from sympy import QQ
    from sympy.polys.rings import ring

    from liealg.nmpc.samples import _samples

    names = [f"{c}{i}" for i in range(Nc) for c in "vw"]
    R, *gens = ring(",".join(names), QQ)
    rng = np.random.default_rng(11)
    x0 = [Fraction(int(a), 7) for a in rng.integers(-7, 8, size=n)]
    s = NMPCSettings(n=n, Np=Np, Nc=Nc, tail=tail)
    states = _exact_states([R(c) for c in x0], [(gens[2 * i], gens[2 * i + 1]) for i in range(Nc)], s)
    point = [Fraction(int(a), 5) for a in rng.integers(-6, 7, size=2 * Nc)]
    X, S = _samples(np.array([float(c) for c in x0]), np.array(point, dtype=float), s)
    for j, row in enumerate(states):
        for k, poly in enumerate(row):
            poly = R(poly)
            assert float(poly(*point)) == pytest.approx(X[j, k], rel=1e-11, abs=1e-11)
            for l, g in enumerate(gens):
                exact = poly.diff(g)(*point) if poly.diff(g) != 0 else 0
                assert float(exact) == pytest.approx(S[j, k, l], rel=1e-10, abs=1e-10)


@pytest.mark.parametrize("sim", [1, 2])
def test_cholesky_gauss_newton_agrees_with_scipy_least_squares(sim):
    """Closed-loop problems with their warm starts: each successful LM solve reaches the cost of scipy's
    least_squares (trf, tight tolerances) from the same start; the reported cost is the recomputed one."""
    from scipy.optimize import least_squares

    from liealg.nmpc.solver import Problem

    s = paper_settings(sim)
    cl = simulate(paper_settings(sim, multistart=4), PAPER_X0[sim], 7)
    solved = 0
    for k in range(1, 7):
        warm = np.vstack([cl.reports[k - 1].u[1:], cl.reports[k - 1].u[-1:]])
        rep = solve(cl.x[k], np.zeros(5), s, guess=warm)
        prob = Problem(cl.x[k], np.zeros(5), s)
        lb, ub = s.bounds()
        ref = least_squares(
            lambda z, prob=prob: prob.residual_jac(z)[0],
            warm.ravel(),
            jac=lambda z, prob=prob: prob.residual_jac(z)[1],
            bounds=(lb, ub),
            method="trf",
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
            max_nfev=3000,
        )
        assert rep.status in ("converged", "max_iter") and rep.success == (rep.status == "converged")
        assert rep.cost == pytest.approx(cost(cl.x[k], rep.u, np.zeros(5), s), rel=1e-12)
        assert np.all(np.abs(rep.u) <= (np.inf if s.u_max is None else 2.0))
        if rep.success:
            solved += 1
            assert rep.cost <= prob.cost_of(ref.x) * (1 + 1e-6) + 1e-15
    assert solved == 6  # the exact box subproblem: no bounded solve stalls at max_iter


def test_residual_jacobian_is_consistent_with_the_cost():
    """r^T r is the cost over alpha^(Np-1), and J is the derivative of r (central differences)."""
    from liealg.nmpc.solver import Problem

    s = paper_settings(1, q1=(1, 2, 3, 4, 5))
    rng = np.random.default_rng(5)
    x0, z, yd = rng.normal(size=5), rng.normal(size=10), rng.normal(size=5)
    prob = Problem(x0, yd, s)
    r, J = prob.residual_jac(z)
    assert float(r @ r) * s.alpha ** (s.Np - 1) == pytest.approx(cost(x0, z.reshape(5, 2), yd, s), rel=1e-12)
    h = 1e-6
    fd = np.column_stack(
        [(prob.residual_jac(z + h * e)[0] - prob.residual_jac(z - h * e)[0]) / (2 * h) for e in np.eye(10)]
    )
    assert np.abs(fd - J).max() < 1e-6 * max(1.0, np.abs(J).max())


def test_early_exit_loses_at_most_the_stated_relative_tolerance():
    """The solve that stops on the Gauss-Newton predicted decrease is within tol of a long tight run."""
    from liealg.nmpc.solver import Problem, levenberg_marquardt

    s = paper_settings(1)
    cl = simulate(paper_settings(1, multistart=4), PAPER_X0[1], 6)
    for k in range(1, 6):
        warm = np.vstack([cl.reports[k - 1].u[1:], cl.reports[k - 1].u[-1:]])
        rep = solve(cl.x[k], np.zeros(5), s, guess=warm)
        prob = Problem(cl.x[k], np.zeros(5), s)
        lb, ub = s.bounds()
        _, f_tight, _, _ = levenberg_marquardt(prob, warm.ravel(), lb, ub, 2000, 1e-15)
        assert rep.success
        assert rep.cost <= f_tight * prob.unscale * (1 + 1e-6) + 1e-15


# -- the box-constrained subproblem of the bounded Levenberg-Marquardt ----------------------------
def _box_qp_by_faces(A, g, lo, hi):
    """The minimiser of g.p + p.A.p/2 on the box, by trying every face (3^n): the reference."""
    import itertools

    n = len(g)
    best = None
    for face in itertools.product((-1, 0, 1), repeat=n):
        p = np.array([lo[i] if c < 0 else (hi[i] if c > 0 else 0.0) for i, c in enumerate(face)])
        free = np.array([c == 0 for c in face])
        if free.any():
            held = ~free
            p[free] = np.linalg.solve(A[np.ix_(free, free)], -(g[free] + A[np.ix_(free, held)] @ p[held]))
        if np.all(p >= lo - 1e-12) and np.all(p <= hi + 1e-12):
            val = float(g @ p + 0.5 * p @ A @ p)
            if best is None or val < best[0]:
                best = (val, p)
    return best


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 5), st.integers(0, 2**32 - 1))
def test_box_qp_matches_the_minimiser_over_all_faces(n, seed):
    from liealg.nmpc.solver import _box_qp, lapack_dposv

    rng = np.random.default_rng(seed)
    M = rng.normal(size=(n + 2, n))
    A = M.T @ M + 1e-3 * np.eye(n)
    g = rng.normal(size=n) * rng.choice([0.1, 1.0, 10.0])
    lo = -rng.uniform(0, 1, size=n) * (rng.uniform(size=n) > 0.2)  # some bounds are active at 0
    hi = rng.uniform(0, 1, size=n) * (rng.uniform(size=n) > 0.2)
    at_lo = (lo == 0) & (g > 0)
    at_hi = (hi == 0) & (g < 0)
    p, info = _box_qp(A, g, lo, hi, at_lo, at_hi, lapack_dposv())
    assert info == 0
    assert np.all(p >= lo) and np.all(p <= hi)
    val, ref = _box_qp_by_faces(A, g, lo, hi)
    assert float(g @ p + 0.5 * p @ A @ p) <= val + 1e-10 * (1 + abs(val))
    assert np.allclose(p, ref, atol=1e-7)
    # a rejected step's re-solve: more damping, started from this solution and its working set
    A2 = A + rng.uniform(0.1, 10.0) * np.diag(np.diag(A))
    p2, info = _box_qp(A2, g, lo, hi, p <= lo, p >= hi, lapack_dposv(), p0=p)
    val2, ref2 = _box_qp_by_faces(A2, g, lo, hi)
    assert info == 0 and np.all(p2 >= lo) and np.all(p2 <= hi)
    assert np.allclose(p2, ref2, atol=1e-7)


@pytest.mark.parametrize("sim", [2, 3, 4])
def test_s2_s4_closed_loops_have_no_failed_solve(sim):
    """With bounds on (v, w) every closed-loop solve of simulations 2-4 converges (none stops at max_iter)."""
    cl = simulate(paper_settings(sim, multistart=4), PAPER_X0[sim], 25)
    assert cl.failures() == []
    assert all(r.status == "converged" for r in cl.reports)


# -- the first-step search (issue 10, point 6) ---------------------------------------------------
#: Best first-step cost of simulation 1 with Nc = 5 found by the wide reference search of
#: benchmarks/bench_first_search.py (2 seeds x 200 random starts, 40 exploring iterations, the 10
#: lowest refined, continuation from Nc = 1..4; docs/_measurements/bench_first_search.json).
S1_NC5_BEST = 807.0062001


@pytest.mark.parametrize("seed", [0, 1])
def test_first_search_finds_the_reference_best_plan_of_s1_nc5(seed):
    from liealg.nmpc import first_search

    s = paper_settings(1, Nc=5, seed=seed)
    rep, fs = first_search(PAPER_X0[1], np.zeros(5), s)
    assert rep.success and fs.best_cost == rep.cost
    assert rep.cost == pytest.approx(S1_NC5_BEST, rel=1e-8)
    # the cost is the plan's, evaluated independently of the solver
    assert cost(PAPER_X0[1], rep.u, np.zeros(5), s) == pytest.approx(rep.cost, rel=1e-12)
    assert fs.distinct_minima >= 2 and fs.starts > s.random_starts()
    assert min(fs.minima) == pytest.approx(rep.cost, rel=1e-12)


def test_the_old_first_step_misses_the_best_plan_of_s1_nc5():
    # the case is hard: the pre-issue-10 first step (zero plan + 4 random plans, the lowest refined)
    # lands in a local minimum well above the best plan
    s = paper_settings(1, Nc=5)
    rng = np.random.default_rng(0)
    starts = [rng.uniform(-1, 1, size=(5, 2)) * 1.5 for _ in range(4)]
    rep = solve(PAPER_X0[1], np.zeros(5), s, starts=starts)
    assert rep.cost > 1.5 * S1_NC5_BEST


def test_best_first_cost_does_not_increase_with_nc_under_continuation():
    from liealg.nmpc import first_search

    # a plan of Nc - 1 moves padded with its last move has the same cost with Nc moves
    costs = [
        first_search(PAPER_X0[4], np.zeros(5), paper_settings(4, Nc=nc), starts=2, continuation=True)[0].cost
        for nc in (1, 2, 3)
    ]
    assert costs[0] >= costs[1] * (1 - 1e-12) and costs[1] >= costs[2] * (1 - 1e-12)


def test_steering_starts_reach_the_target_before_clipping():
    from liealg.nmpc import steering_starts

    s = paper_settings(1, Nc=6)
    plans = steering_starts(PAPER_X0[1], np.zeros(5), s)
    assert len(plans) == 6
    for plan in plans:
        x = np.array(PAPER_X0[1], dtype=float)
        for v, w in plan:
            x = flow_float(x, v, w)
        assert np.abs(x).max() < 1e-8
    assert steering_starts(PAPER_X0[1], np.zeros(5), paper_settings(1, Nc=4)) == []


def test_cli_json_reports_cost_of_each_solve_and_the_first_search(tmp_path, capsys):
    from verify.cli import main

    out = tmp_path / "run.json"
    assert main(["nmpc", "--sim", "1", "--nc", "3", "--steps", "4", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert len(data["cost"]) == 4 and all(isinstance(c, float) for c in data["cost"])
    assert set(data["first_search"]) == {"starts", "distinct_minima", "best_cost", "seconds"}
    fs = data["first_search"]
    assert isinstance(fs["starts"], int) and fs["starts"] >= 1 and 1 <= fs["distinct_minima"] <= fs["starts"]
    assert fs["best_cost"] == data["cost"][0] and fs["seconds"] > 0
    # the closed loop's costs are the plans' costs from the recorded states
    s = paper_settings(1, Nc=3)
    assert data["cost"][1] <= data["cost"][0]
    assert cost(data["x"][0], np.zeros((3, 2)), np.zeros(5), s) >= data["cost"][0]


def test_cli_json_to_stdout_is_json_alone(capsys):
    from verify.cli import main

    assert main(["nmpc", "--sim", "1", "--nc", "2", "--steps", "1", "--json", "-"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["cost"]) == 1 and data["first_search"]["best_cost"] == data["cost"][0]


# -- Remark 4 in both readings (issue 10, point 5) -----------------------------------------------
def test_r4_has_a_cold_and_a_warm_reading_with_ratios():
    from paper_checks.simulations import r4_cold, r4_verdict, r4_warm

    readings = {"cold": r4_cold(0, steps=1), "warm": r4_warm(0, steps=1)}
    for r in readings.values():
        base = r["bfgs_fd"]
        assert r["ratio"] == pytest.approx(base["10"]["nfev"] / base["5"]["nfev"], abs=1e-3)
        assert r["holds"] == (2.0 <= r["ratio"] <= 4.5)
        assert r["this_controller"]["5"]["flops"] > 0 and r["ratio_ours_flops"] > 0
    # the cold reading starts every solve from the zero plan: with Nc = 10 it has twice the unknowns
    assert readings["cold"]["bfgs_fd"]["10"]["nfev"] > readings["cold"]["bfgs_fd"]["5"]["nfev"]
    status, held = r4_verdict(readings)
    assert status == {2: "holds", 1: "corrected", 0: "fails"}[len(held)]
    assert r4_verdict({"cold": {"holds": True}, "warm": {"holds": False}}) == ("corrected", ["cold"])
    assert r4_verdict({"cold": {"holds": False}, "warm": {"holds": False}}) == ("fails", [])
    assert r4_verdict({"cold": {"holds": True}, "warm": {"holds": True}}) == ("holds", ["cold", "warm"])


@pytest.mark.parametrize(
    "changes",
    [
        dict(u_max=[2, 2]),
        dict(u_max=np.array([2.0, 2.0])),
        dict(x_max=np.array([4.0] * 5)),
        dict(x_max=[4, 4, 4, 4, 4]),
        dict(q1=[1, 2, 1, 1, 1]),
        dict(x_max=np.float64(4.0)),
    ],
)
def test_settings_accept_lists_and_arrays_and_stay_hashable(changes):
    s = NMPCSettings(**changes)
    hash(s)
    for name, value in changes.items():
        assert np.allclose(np.asarray(getattr(s, name), dtype=float), np.asarray(value, dtype=float))


@pytest.mark.parametrize(
    "changes",
    [
        dict(u_max=[2, float("nan")]),
        dict(x_max=float("nan")),
        dict(x_max=-float("inf")),
        dict(u_max=[2, float("inf")]),
        dict(q1=[1, 1, 1, 1, float("nan")]),
    ],
)
def test_settings_refuse_non_finite_bounds(changes):
    with pytest.raises(ValueError):
        NMPCSettings(**changes)
