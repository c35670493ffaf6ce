"""The compiled NMPC engine (liealg.nmpc.compiled, numba) against the pure-numpy reference loop.

Same method step for step: on random problems the two give the same Gram matrices, states and
Jacobians to rounding, and the same plans and costs to 1e-8 (relative).  Skipped without numba.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from liealg.nmpc import (
    PAPER_X0,
    NMPCSettings,
    cost,
    first_search,
    paper_settings,
    predict_with_jacobian,
    simulate,
    solve,
)
from liealg.nmpc.engine import compiled_available, resolve_engine

needs_numba = pytest.mark.skipif(not compiled_available(), reason="numba is not installed (the compiled engine)")


@st.composite
def problems(draw, bounded_states: bool = False):
    """Random settings (n, Np, Nc, tail, bounds), start state, target and warm start, by a seed."""
    n = draw(st.integers(2, 6))
    Np = draw(st.integers(1, 10))
    Nc = draw(st.integers(1, min(Np, 6)))
    tail = draw(st.sampled_from(["hold", "zero"]))
    u_max = draw(st.sampled_from([None, (2.0, 2.0), (0.5, 1.5)]))
    x_max = draw(st.sampled_from([None, 4.0])) if bounded_states else None
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    s = NMPCSettings(n=n, Np=Np, Nc=Nc, tail=tail, u_max=u_max, x_max=x_max, alpha=draw(st.sampled_from([1.0, 5.0])))
    x0 = rng.normal(size=n) * rng.choice([0.1, 1.0])
    if x_max is not None:
        x0 = np.clip(x0, -3.0, 3.0)
    return s, x0, rng.normal(size=n) * 0.3, rng.normal(size=(Nc, 2))


def _engines(s):
    return replace(s, engine="numpy"), replace(s, engine="compiled")


@needs_numba
@settings(max_examples=40, deadline=None)
@given(problems())
def test_compiled_gram_matches_the_numpy_gram(problem):
    from liealg.nmpc.solver import Problem

    s, x0, yd, z = problem
    ref, com = (Problem(x0, yd, e) for e in _engines(s))
    G0, G1 = ref.gram(z.ravel()), com.gram(z.ravel())
    assert np.allclose(G1, G0, rtol=1e-11, atol=1e-11 * np.abs(G0).max())
    (r0, J0), (r1, J1) = ref.residual_jac(z.ravel()), com.residual_jac(z.ravel())
    assert np.allclose(r1, r0, rtol=1e-12, atol=1e-12 * np.abs(r0).max())
    assert np.allclose(J1, J0, rtol=1e-12, atol=1e-12 * max(np.abs(J0).max(), 1.0))
    assert com.cost_of(z.ravel()) == pytest.approx(ref.cost_of(z.ravel()), rel=1e-12, abs=1e-300)


@needs_numba
@settings(max_examples=40, deadline=None)
@given(problems(), st.sampled_from([1, 3, 4]))
def test_compiled_states_and_jacobian_match_predict_with_jacobian(problem, substeps):
    s, x0, _, z = problem
    X0, S0 = predict_with_jacobian(x0, z, s, substeps=substeps)
    kernels = resolve_engine("compiled")
    idx = np.array([j if j < s.Nc else (s.Nc - 1 if s.tail == "hold" else -1) for j in range(s.Np)], dtype=np.int64)
    X1, S1 = kernels.states(np.asarray(x0, float), z.ravel(), idx, float(s.Te), substeps, True)
    scale = max(np.abs(X0).max(), 1.0)
    assert np.allclose(X1, X0, rtol=1e-12, atol=1e-12 * scale)
    assert np.allclose(S1, S0, rtol=1e-11, atol=1e-11 * max(np.abs(S0).max(), 1.0))
    xm = np.full(s.n, 0.5)
    viol = kernels.max_violation(np.asarray(x0, float), z.ravel(), idx, float(s.Te), substeps, xm)
    assert viol == pytest.approx(max(0.0, float((np.abs(X0) - 0.5).max())), rel=1e-12, abs=1e-12 * scale)


def _plan_gap(s, x0, yd, u, v) -> tuple:
    """``(||J (v - u)||^2, r^T r)`` at ``u`` (scaled residuals): how far apart two plans are as the cost sees them."""
    from liealg.nmpc.solver import Problem

    G = Problem(x0, yd, replace(s, engine="numpy")).gram(np.ravel(u))
    d = np.ravel(v) - np.ravel(u)
    return float(d @ G[1:, 1:] @ d), float(G[0, 0])


@needs_numba
@settings(max_examples=60, deadline=None)
@given(problems())
def test_compiled_solve_matches_the_numpy_solve(problem):
    """Warm-started solves (Levenberg-Marquardt, bounds on (v, w)): the same cost and plan to 1e-8.

    The plans are compared as the cost sees them, ``||J du||^2 <= 1e-8 r^T r``: along a flat valley
    a plan is only as determined as the cost tolerance (1e-10) makes it, and two runs whose
    arithmetic differs in rounding stop at points of the valley up to ~1e-5 apart (hypothesis finds
    such problems: 42 iterations of the same steps, costs equal to 16 digits, plans 3e-8 apart).
    A solve that stops at ``max_iter`` has no minimum to compare; the statuses differ only at the
    edge of that limit.
    """
    s, x0, yd, warm = problem
    ref, com = (solve(x0, yd, e, guess=warm) for e in _engines(s))
    if com.status != ref.status:  # one converged at the edge of the iteration limit, the other stopped there
        assert min(com.iterations, ref.iterations) >= 0.9 * s.max_iter
        return
    if ref.status != "converged":  # both stopped at max_iter along a slow valley: not a minimum to compare
        return
    floor = 1e-16 * cost(x0, warm, yd, s) / s.weights()[-1]  # a cost reached to rounding is zero for both
    assert com.cost == pytest.approx(ref.cost, rel=1e-8, abs=floor * s.weights()[-1])
    gap, f = _plan_gap(s, x0, yd, ref.u, com.u)
    assert gap <= 1e-8 * f + floor


@needs_numba
@settings(max_examples=25, deadline=None)
@given(problems(bounded_states=True))
def test_compiled_solve_matches_the_numpy_solve_under_state_bounds(problem):
    """With state bounds (the SLSQP stage on the compiled evaluations): the same cost to 1e-8, feasibility alike."""
    s, x0, yd, warm = problem
    ref, com = (solve(x0, yd, e, guess=warm) for e in _engines(s))
    assert (com.violation <= 1e-6) == (ref.violation <= 1e-6)
    if ref.success and com.success:
        assert com.cost == pytest.approx(ref.cost, rel=1e-8, abs=1e-16 * cost(x0, warm, yd, s))


@needs_numba
@settings(max_examples=60, deadline=None)
@given(st.integers(1, 8), st.integers(0, 2**32 - 1), st.booleans())
def test_compiled_box_qp_matches_the_numpy_box_qp(nv, seed, warm):
    from liealg.nmpc.solver import _box_qp, lapack_dposv

    rng = np.random.default_rng(seed)
    M = rng.normal(size=(nv + 2, nv))
    A = M.T @ M + 1e-3 * np.eye(nv)
    g = rng.normal(size=nv) * rng.choice([0.1, 1.0, 10.0])
    lo = -rng.uniform(0, 1, size=nv) * (rng.uniform(size=nv) > 0.2)
    hi = rng.uniform(0, 1, size=nv) * (rng.uniform(size=nv) > 0.2)
    at_lo, at_hi = (lo == 0) & (g > 0), (hi == 0) & (g < 0)
    p0 = np.clip(rng.normal(size=nv), lo, hi) if warm else None
    ref, info0 = _box_qp(A, g, lo, hi, at_lo, at_hi, lapack_dposv(), p0=p0)
    got, info1 = resolve_engine("compiled").box_qp(A, g, lo, hi, at_lo, at_hi, np.zeros(nv) if p0 is None else p0, warm)
    assert info0 == info1 == 0
    assert np.allclose(got, ref, rtol=1e-9, atol=1e-9)


@needs_numba
@pytest.mark.parametrize("sim", [1, 2, 3, 4])
def test_compiled_solves_of_the_paper_closed_loops_match_to_1e_8(sim):
    """The problems of the first closed-loop steps of Section V with their warm starts (those of
    benchmarks/bench_nmpc.py): plans and costs equal to 1e-8 (relative), component by component."""
    s = paper_settings(sim, multistart=4)
    cl = simulate(s, PAPER_X0[sim], 6)
    for k in range(1, 6):
        warm = np.vstack([cl.reports[k - 1].u[1:], cl.reports[k - 1].u[-1:]])
        ref, com = (solve(cl.x[k], np.zeros(5), e, guess=warm) for e in _engines(s))
        assert com.cost == pytest.approx(ref.cost, rel=1e-8)
        assert np.allclose(com.u, ref.u, rtol=1e-8, atol=1e-8 * np.abs(ref.u).max())


@needs_numba
@pytest.mark.parametrize("sim,nc", [(1, 5), (2, 3), (3, 5), (4, 6)])
def test_compiled_first_search_finds_the_numpy_first_plan(sim, nc):
    reps = [first_search(PAPER_X0[sim], np.zeros(5), e)[0] for e in _engines(paper_settings(sim, Nc=nc))]
    assert reps[1].cost == pytest.approx(reps[0].cost, rel=1e-8)
    assert np.allclose(reps[1].u, reps[0].u, rtol=1e-6, atol=1e-6)


def test_engine_names_are_checked_and_compiled_needs_numba(monkeypatch):
    from liealg.nmpc import engine

    with pytest.raises(ValueError, match="engine"):
        NMPCSettings(engine="fortran")
    assert resolve_engine("numpy") is None
    monkeypatch.setattr(engine, "_kernels", lambda: None)
    assert engine.resolve_engine("auto") is None
    with pytest.raises(ImportError, match="numba"):
        engine.resolve_engine("compiled")


@needs_numba
def test_environment_variable_makes_auto_the_numpy_engine(monkeypatch):
    monkeypatch.setenv("CHAINED_NMPC_ENGINE", "numpy")
    assert resolve_engine("auto") is None and resolve_engine("compiled") is not None
    monkeypatch.delenv("CHAINED_NMPC_ENGINE")
    assert resolve_engine("auto") is not None
