"""Remark 3: held-control flows of the car (7), lateral motion and pure rotation with 3 moves."""
from __future__ import annotations

import math
import random

import mpmath as mp
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from liealg.car import (
    heading_integral_float,
    heading_integral_mp,
    is_retracing,
    move_mp,
    moves_float,
    moves_mp,
    solve_three_moves_float,
    solve_three_moves_mp,
    theta_max_abs,
)
from liealg.models import car


def _ivp(u1s, u2s):
    """The ODE of liealg.models.car(1), integrated move by move (independent of liealg.car)."""
    system = car(1)
    z = sp.Matrix(system.coords)
    u1, u2 = sp.symbols("u1 u2")
    rhs = sp.lambdify((z, u1, u2), list(system.fields[0] * u1 + system.fields[1] * u2), "math")
    state = np.zeros(4)
    path = [state]
    for a, b in zip(u1s, u2s):
        sol = solve_ivp(lambda t, y: rhs(y, a, b), (0, 1), state, rtol=1e-12, atol=1e-13, dense_output=True)
        path.append(sol.sol(np.linspace(0, 1, 2001)).T)
        state = sol.y[:, -1]
    return state, np.vstack(path[1:])


CASES = [([1.3, -2.0, 0.7], [0.4, -0.9, 0.5]), ([0.5, 2.0, -1.0], [1.0, -1.5, 0.3]), ([2.0, 0.0, -1.0], [0.0, 0.6, -0.6])]


@pytest.mark.parametrize("u1s,u2s", CASES)
def test_car_flow_matches_the_ode_of_model_7(u1s, u2s):
    ref, path = _ivp(u1s, u2s)
    fast, tmax = moves_float(u1s, u2s)
    with mp.workdps(25):
        high = [float(c) for c in moves_mp(u1s, u2s)]
    assert np.allclose(fast, ref, atol=1e-9) and np.allclose(high, ref, atol=1e-9)
    assert abs(tmax - np.max(np.abs(path[:, 2]))) < 1e-6
    assert abs(theta_max_abs(u1s, u2s) - tmax) < 1e-9


def test_heading_integral_small_steering_rate():
    for phi0 in (0.0, 0.3, -1.2):
        assert abs(heading_integral_float(phi0, 1e-9) - float(heading_integral_mp(phi0, mp.mpf("1e-9")))) < 1e-12


def test_move_refuses_steering_angle_pi_over_2():
    with pytest.raises(ValueError):
        move_mp([0, 0, 0, 0], 1, 2)
    assert moves_float([1], [2])[0] is None


def test_retracing_sequences_return_to_the_start():
    u2s = [0.5, -1.25, 0.75]
    u1s = [2 * b for b in u2s]  # all moves parallel in the (sigma, phi) plane, sum zero
    assert is_retracing(u1s, u2s)
    with mp.workdps(30):
        end = moves_mp(u1s, u2s)
        assert max(abs(c) for c in end) < mp.mpf(10) ** -25


def test_r3_lateral_solution_passes_pi_over_2():
    """A 3-move lateral motion found from seeded starts, polished at 30 digits."""
    rng = random.Random(7)
    for _ in range(400):
        sol = solve_three_moves_float((0, 0.5, 0, 0), (rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)),
                                      (rng.uniform(-5, 5), rng.uniform(-5, 5)))
        if sol is not None and sol[2] < 1e-9 and max(map(abs, sol[0])) < 12:
            break
    else:
        pytest.fail("no lateral solution found")
    with mp.workdps(30):
        u1s, u2s, res = solve_three_moves_mp((0, mp.mpf("0.5"), 0, 0), sol[1][:2], sol[0][:2], dps=30)
    assert res < mp.mpf(10) ** -25
    assert theta_max_abs(u1s, u2s) > math.pi / 2
    ref, _ = _ivp([float(x) for x in u1s], [float(x) for x in u2s])
    assert np.allclose(ref, [0, 0.5, 0, 0], atol=1e-8)


def test_r3_rotation_solution_stays_inside_the_chart():
    rng = random.Random(3)
    for _ in range(400):
        sol = solve_three_moves_float((0, 0, math.pi / 4, 0), (rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)),
                                      (rng.uniform(-5, 5), rng.uniform(-5, 5)))
        if sol is not None and sol[2] < 1e-9 and not is_retracing(sol[0], sol[1], 1e-6) and sol[3] < math.pi / 2:
            break
    else:
        pytest.fail("no rotation found")
    ref, _ = _ivp(sol[0], sol[1])
    assert np.allclose(ref, [0, 0, math.pi / 4, 0], atol=1e-8)


def test_r3_chained_kernel_identity_and_rotation_witness():
    """Chained form n = 4, Nc = 3: s_1 = s_2 = s_3 = 0 forces w = λ v; yet (0, 0, 1, 0) is reached."""
    from fractions import Fraction

    from liealg.group import endpoint
    from liealg.reachability import solve_exact, w_matrix
    from paper_checks import remark3

    assert remark3._chained_kernel_identity()
    vs = [Fraction(1), Fraction(-2), Fraction(1)]
    ws = solve_exact(w_matrix(vs, 4), [0, 1, 0])
    assert endpoint(vs, ws, n=4) == [0, 0, 1, 0]
    assert solve_exact(w_matrix(vs, 4), [0, 0, 1]) is None  # the lateral target is not


@pytest.mark.slow
def test_r3_lateral_many_solutions_all_pass_pi_over_2():
    """Many random starts (seeded): every 3-move lateral motion found has max|θ| >= π/2."""
    rng = random.Random(11)
    found = []
    for _ in range(1500):
        sol = solve_three_moves_float((0, 0.5, 0, 0), (rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)),
                                      (rng.uniform(-8, 8), rng.uniform(-8, 8)))
        if sol is not None and sol[2] < 1e-9 and max(map(abs, sol[0])) < 20:
            found.append(sol[3])
    assert len(found) >= 20
    assert min(found) > math.pi / 2


@pytest.mark.slow
def test_r3_family_inside_the_chart_retraces():
    """On {xc = θ = φ = 0 after 3 moves}, every point with max|θ| < π/2 retraces and has yc = 0."""
    from paper_checks.claim import Context
    from paper_checks import remark3

    old = remark3.FAMILY_POINTS
    remark3.FAMILY_POINTS = 400
    try:
        scan = remark3._family_scan(Context(n=4, seed=5))
    finally:
        remark3.FAMILY_POINTS = old
    assert scan["points_with_max_abs_theta_below_pi/2"] > 100
    assert scan["of_which_retracing"] == scan["points_with_max_abs_theta_below_pi/2"]
    assert scan["their_max_abs_yc"] < 1e-9
    assert scan["non_retracing_min_of_max_abs_theta"] > math.pi / 2
