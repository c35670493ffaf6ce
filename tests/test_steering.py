"""Exact steering with n held moves (Proposition 1, sufficiency), replayed by exact flow composition."""
from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, strategies as st

from liealg.group import endpoint
from liealg.steering import default_v, relative_target, steer, steer_float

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


@given(st.integers(2, 6).flatmap(lambda n: st.tuples(
    st.lists(st.floats(-3, 3), min_size=n, max_size=n), st.lists(st.floats(-3, 3), min_size=n, max_size=n))))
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
