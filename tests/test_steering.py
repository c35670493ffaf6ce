"""Exact steering with n held moves (Proposition 1, sufficiency), replayed by exact flow composition."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from liealg.chained.group import endpoint
from liealg.chained.steering import default_v, relative_target, steer, steer_float

rationals = st.fractions(min_value=-10, max_value=10, max_denominator=9)


def _points(n):
    return st.lists(rationals, min_size=n, max_size=n)


@given(st.integers(2, 7).flatmap(lambda n: st.tuples(_points(n), _points(n))))
def test_p1_sufficient_exact_steering_reaches_random_rational_targets(pair):
    start, target = pair
    vs, ws = steer(start, target)
    n = len(start)
    assert len(vs) == len(ws) == n
    assert all(isinstance(x, Fraction) for x in vs + ws)
    assert endpoint(vs, ws, x0=start) == target


@given(st.integers(2, 5).flatmap(lambda n: st.tuples(_points(n), _points(n))), st.integers(1, 3))
def test_steering_with_more_moves(pair, extra):
    start, target = pair
    vs, ws = steer(start, target, nc=len(start) + extra)
    assert len(vs) == len(start) + extra and endpoint(vs, ws, x0=start) == target


@given(st.integers(3, 6).flatmap(lambda n: _points(n - 1)), rationals.filter(lambda x: x != 0))
def test_steering_with_n_minus_1_moves_off_the_hyperplane(tail, s1):
    target = [s1] + tail
    vs, ws = steer([0] * len(target), target, nc=len(target) - 1)
    assert endpoint(vs, ws, n=len(target)) == target


@pytest.mark.parametrize("n", range(3, 7))
def test_steering_with_n_minus_1_moves_refuses_e_n(n):
    with pytest.raises(ValueError):
        steer([0] * n, [0] * (n - 1) + [1], nc=n - 1)


def test_steering_step_parameter_and_defaults():
    vs, ws = steer([0, 0, 0], [0, 0, 1], step=Fraction(1, 2))
    assert vs[:2] == [Fraction(1, 2)] * 2 and endpoint(vs, ws, n=3) == [0, 0, 1]
    assert default_v(Fraction(12), 4, 4) == [3, 3, 3, 3]
    with pytest.raises(ValueError):
        steer([0, 0, 0], [1, 1, 1], step=0)


def test_relative_target_is_left_invariant():
    start, target = [Fraction(1), Fraction(2), Fraction(-1)], [Fraction(3), Fraction(0), Fraction(5)]
    s = relative_target(start, target)
    vs, ws = steer([0, 0, 0], s)
    assert endpoint(vs, ws, x0=start) == target


@given(
    st.integers(2, 6).flatmap(
        lambda n: st.tuples(
            st.lists(st.floats(-3, 3), min_size=n, max_size=n), st.lists(st.floats(-3, 3), min_size=n, max_size=n)
        )
    )
)
def test_steer_float_matches_target(pair):
    start, target = pair
    v, w = steer_float(start, target)
    assert isinstance(v, np.ndarray) and v.shape == w.shape == (len(start),)
    reached = endpoint(list(v), list(w), x0=list(start))
    assert np.allclose(reached, target, atol=1e-7 * (1 + np.max(np.abs(target))))


def test_steer_float_agrees_with_exact_steering():
    start, target = [0, 1, -2, 3, 0], [1, 0, 2, -1, 4]
    vs, ws = steer(start, target)
    v, w = steer_float(start, target)
    assert np.allclose(v, [float(x) for x in vs]) and np.allclose(w, [float(x) for x in ws], atol=1e-8)


# --------------------------------------------------------------------------- a user's model, through its chained form

import sympy as sp  # noqa: E402

from liealg import models  # noqa: E402
from liealg.chained.group import endpoint as chained_endpoint  # noqa: E402
from liealg.chained_form.transform import verify_transform  # noqa: E402
from liealg.lie.fields import DriftlessSystem  # noqa: E402
from liealg.nmpc.model_steering import ChainedChart, SingularPath, chained_moves, first_within, steer_model  # noqa: E402


@given(
    st.integers(2, 6).flatmap(
        lambda n: st.tuples(
            st.lists(st.floats(-2, 2), min_size=n, max_size=n), st.lists(st.floats(-2, 2), min_size=n, max_size=n)
        )
    )
)
def test_chained_moves_reach_the_target_in_the_chained_group(pair):
    start, target = pair
    moves = chained_moves(start, target)
    assert moves.shape == (len(start), 2)
    reached = chained_endpoint(list(moves[:, 0]), list(moves[:, 1]), x0=list(start))
    assert np.allclose(reached, target, atol=1e-9 * (1 + np.max(np.abs(target)) + np.max(np.abs(start))))


def test_chained_moves_are_of_the_size_of_the_homogeneous_error():
    # an error 1e-9 along x4 needs moves of size about (1e-9)^(1/3) = 1e-3, not 1
    moves = chained_moves([0.0, 0.0, 0.0, 1e-9], [0.0] * 4)
    assert 1e-4 < np.max(np.abs(moves)) < 1e-2


def _car_transform():
    (v, w), u = models.car_chained_feedback()
    return verify_transform(models.car(), models.car_chained_coordinates(), (v, w), u)


@pytest.mark.parametrize("start", [[0.0, 0.5, 0.0, 0.0], [0.1, -0.2, 0.3, -0.4], [-1.0, 1.0, 0.5, 0.2]])
def test_the_car_is_steered_exactly_through_its_chained_form(start):
    got = steer_model(models.car(), _car_transform(), start, [0.0] * 4)
    assert got.final_error <= 1e-10
    assert got.replay_error <= 1e-10  # phi of the integrated states against the exact chained flow
    assert got.x.shape == (5, 4) and got.moves.shape == (4, 2)
    assert np.allclose(got.x[0], start) and got.max_abs_x[3] < np.pi / 2  # never through the singular phi


def _disguised():
    """The (2,4) chained form pushed forward by a polynomial diffeomorphism with a polynomial inverse.

    x = phi(z): x1 = z1, x2 = z2 - z1^2, x3 = z3 - z1 x2, x4 = z4 - x3^2 - z1 (triangular, Jacobian
    determinant 1); the fields are g_i = (dphi/dz)^-1 X_i(phi(z)), so (v, w) = (u1, u2)."""
    z = sp.symbols("z1:5", real=True)
    z1, z2, z3, z4 = z
    x2 = z2 - z1**2
    x3 = z3 - z1 * x2
    phi = sp.Matrix([z1, x2, x3, z4 - x3**2 - z1])
    Jinv = phi.jacobian(z).inv()
    fields = tuple(sp.expand(Jinv * X) for X in (sp.Matrix([1, 0, x2, x3]), sp.Matrix([0, 1, 0, 0])))
    system = DriftlessSystem(z, fields)
    u1, u2 = sp.symbols("u1 u2", real=True)
    return system, verify_transform(system, list(phi), (u1, u2), (u1, u2))


def test_the_disguised_chained_system_is_polynomial_and_its_inverse_disguise_exact():
    system, t = _disguised()
    assert all(e.is_polynomial(*system.coords) for g in system.fields for e in g)
    assert t.exact and t.det_jacobian == 1 and t.det_feedback == 1


@pytest.mark.parametrize("start", [[0.0, 0.0, 0.0, 0.5], [0.3, -0.2, 0.1, 0.4], [-0.5, 0.5, 0.0, -1.0]])
def test_the_disguised_chained_system_is_steered_to_the_origin(start):
    system, t = _disguised()
    got = steer_model(system, t, start, [0.0] * 4)
    assert got.final_error <= 1e-10 and got.replay_error <= 1e-10
    assert np.allclose(got.u_first, got.moves)  # (v, w) = (u1, u2): the moves are the inputs


def test_steering_refuses_a_transform_singular_at_the_target():
    with pytest.raises(SingularPath, match="singular at the target"):
        steer_model(models.car(), _car_transform(), [0.0, 0.1, 0.0, 0.0], [0.0, 0.0, float(np.pi / 2), 0.0])


def test_steering_refuses_a_path_through_the_singular_set():
    # the (2,3) chained form with the second field scaled by 1 - z1: the feedback w = (1 - z1) u2 is
    # singular on z1 = 1, which the path from z1 = 0.5 to z1 = 2 must cross
    z = sp.symbols("p q r", real=True)
    system = DriftlessSystem(z, (sp.Matrix([1, 0, z[1]]), sp.Matrix([0, 1 - z[0], 0])))
    u1, u2 = sp.symbols("u1 u2", real=True)
    t = verify_transform(system, list(z), (u1, (1 - z[0]) * u2), (u1, u2))
    assert t.exact
    with pytest.raises(SingularPath, match="singular on the path"):
        steer_model(system, t, [0.5, 0.0, 0.0], [2.0, 0.0, 0.0])


def test_a_chart_needs_two_inputs_and_an_exact_transform():
    system, t = _disguised()
    with pytest.raises(ValueError, match="2 inputs"):
        ChainedChart(DriftlessSystem(system.coords, system.fields[:1]), t)
    u1, u2 = t.inputs
    wrong = verify_transform(system, list(system.coords), (u1, u2), (u1, u2))
    assert not wrong.exact
    with pytest.raises(ValueError, match="not an exact"):
        ChainedChart(system, wrong)


def test_the_hand_over_is_the_first_state_within_the_radius():
    x = np.array([[1.0, 0.0], [0.2, 0.0], [0.05, 0.0], [0.2, 0.0]])
    assert first_within(x, [0.0, 0.0], 0.1) == 2
    assert first_within(x, [0.0, 0.0], 0.01) is None
