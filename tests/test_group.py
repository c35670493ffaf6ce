"""The chained group (A.16)-(A.18): group axioms, exponentials = flows, endpoint map vs the ODE."""

from fractions import Fraction
from math import factorial

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from sympy import QQ, ring

from liealg.chained.group import (
    endpoint,
    exp_point,
    exp_shift,
    flow,
    flow_by_integration,
    group_inverse,
    group_product,
    identity,
    trajectory,
)

rationals = st.fractions(min_value=-5, max_value=5, max_denominator=12)
floats = st.floats(min_value=-1.5, max_value=1.5, allow_nan=False, allow_infinity=False)


def vec(n):
    return st.lists(rationals, min_size=n, max_size=n)


@given(st.integers(2, 7).flatmap(lambda n: st.tuples(vec(n), vec(n), vec(n))))
def test_a16_group_law_is_associative_with_identity_and_inverse(xyz):
    x, y, z = xyz
    n = len(x)
    assert group_product(group_product(x, y), z) == group_product(x, group_product(y, z))
    assert group_product(x, identity(n)) == x == group_product(identity(n), x)
    assert all(c == 0 for c in group_product(x, group_inverse(x)))
    assert all(c == 0 for c in group_product(group_inverse(x), x))


@pytest.mark.parametrize("n", [2, 3, 5, 8])
def test_a16_exponential_is_the_flow_of_the_chained_ode(n):
    names = ",".join([f"x{k}" for k in range(n)] + ["v", "w", "t"])
    R, *g = ring(names, QQ)
    x, v, w, t = g[:n], g[n], g[n + 1], g[n + 2]
    assert group_product(x, exp_point(v, w, n, t)) == flow_by_integration(x, v, w, t)


@pytest.mark.parametrize("n", [3, 4, 6])
def test_a16_left_invariance_of_X1_and_X2(n):
    R, *g = ring(",".join([f"s{k}" for k in range(n)] + [f"t{k}" for k in range(n)]), QQ)
    sig, tau = g[:n], g[n:]
    prod = group_product(sig, tau)
    X1 = lambda p: [R.one, R.zero] + [p[k - 1] for k in range(2, n)]  # noqa: E731
    X2 = lambda p: [R.zero, R.one] + [R.zero] * (n - 2)  # noqa: E731
    for X in (X1, X2):
        push = [sum((prod[i].diff(tau[j]) * X(tau)[j] for j in range(n)), R.zero) for i in range(n)]
        assert push == X(prod)


def test_a16_other_reading_of_A_is_not_the_flow():
    """With a_{2,1} = 1 as well (reading i >= 1), x . e^Y(0) is no longer the flow of (6)."""
    x = [Fraction(1), Fraction(0), Fraction(0)]
    v, w = Fraction(1), Fraction(0)
    y = exp_point(v, w, 3)
    other = [x[0] + y[0], x[1] + y[0] * x[0] + y[1], x[2] + y[0] * x[1] + y[0] ** 2 / 2 * x[0] + y[2]]
    assert other != flow_by_integration(x, v, w)
    assert [a + b for a, b in zip(exp_shift(y[0], x), y)] == flow_by_integration(x, v, w)


@given(st.integers(2, 7).flatmap(lambda n: st.tuples(st.just(n), rationals, rationals)))
def test_a18_exp_point_as_printed(args):
    n, v, w = args
    printed = [v, w] + [v ** (k - 2) * w / factorial(k - 1) for k in range(3, n + 1)]
    assert exp_point(v, w, n) == printed == flow_by_integration([Fraction(0)] * n, v, w)


@given(st.integers(1, 5).flatmap(lambda Nc: st.tuples(vec(Nc), vec(Nc), vec(5))))
def test_a17_endpoint_is_the_composition_of_flows_from_any_x0(args):
    vs, ws, x0 = args
    state = list(x0)
    for v, w in zip(vs, ws):
        state = flow_by_integration(state, v, w)
    assert endpoint(vs, ws, x0=x0) == state == group_product(x0, endpoint(vs, ws, n=5))
    assert trajectory(vs, ws, x0=x0)[-1] == state


def _ode(t, x, v, w):
    return np.concatenate(([v, w], x[1:-1] * v))


@settings(max_examples=25, deadline=None)
@given(st.integers(2, 6), st.lists(st.tuples(floats, floats), min_size=1, max_size=6))
def test_a17_endpoint_matches_solve_ivp(n, controls):
    x = np.zeros(n)
    for v, w in controls:
        x = solve_ivp(_ode, (0.0, 1.0), x, args=(v, w), rtol=1e-10, atol=1e-12).y[:, -1]
    exact = endpoint([c[0] for c in controls], [c[1] for c in controls], n=n)
    assert np.allclose(x, np.array(exact, dtype=float), rtol=1e-8, atol=1e-9)


def test_a18_flow_with_holding_time():
    x = [Fraction(1), Fraction(2), Fraction(3), Fraction(4)]
    Te = Fraction(1, 3)
    assert flow(x, Fraction(2), Fraction(-1), Te) == flow_by_integration(x, Fraction(2), Fraction(-1), Te)
