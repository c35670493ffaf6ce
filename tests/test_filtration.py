"""Growth vector, degree of nonholonomy, rank condition and regular points (Definition 1)."""

import random

import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from liealg import models
from liealg.lie.fields import DriftlessSystem
from liealg.lie.filtration import (
    degree_of_nonholonomy,
    filtration_at,
    generic_filtration,
    growth_everywhere,
    is_regular,
    rank_condition,
)


@pytest.mark.parametrize("n", range(2, 13))
def test_d2_chained_growth_vector_is_2_to_n_everywhere(n):
    system = models.chained(n)
    assert generic_filtration(system).growth == tuple(range(2, n + 1))
    assert degree_of_nonholonomy(system) == n - 1
    growth, certificate = growth_everywhere(system)
    assert growth == tuple(range(2, n + 1))
    assert all(c["minor"] in ("1", "-1") for c in certificate)


def pull_back(system, psi, new_coords):
    """Fields of ``system`` in coordinates y with z = psi(y): Y = (Dpsi)^-1 Z(psi(y))."""
    J = psi.jacobian(sp.Matrix(new_coords))
    sub = dict(zip(system.coords, psi))
    Jinv = J.inv()
    fields = [sp.simplify(Jinv * Z.subs(sub, simultaneous=True)) for Z in system.fields]
    return DriftlessSystem(tuple(new_coords), tuple(fields))


@settings(max_examples=10)
@given(st.integers(0, 10**6), st.sampled_from([3, 4, 5]))
def test_growth_vector_is_invariant_under_random_linear_changes(seed, n):
    rng = random.Random(seed)
    while True:
        A = sp.Matrix(n, n, lambda i, j: rng.randint(-2, 2))
        if A.det() != 0:
            break
    y = sp.symbols(f"y1:{n + 1}")
    system = models.chained(n)
    moved = pull_back(system, A * sp.Matrix(y), y)
    assert generic_filtration(moved).growth == generic_filtration(system).growth
    # and at a point, mapped along
    y0 = {c: sp.Rational(rng.randint(-5, 5)) for c in y}
    assert filtration_at(moved, y0).growth == tuple(range(2, n + 1))


def test_growth_vector_is_invariant_under_a_nonlinear_change():
    y = sp.symbols("y1:5")
    psi = sp.Matrix([y[0] + y[3] ** 2, y[1] - y[0] ** 3, y[2] + y[0] * y[1], y[3]])  # triangular-ish polynomial diffeo
    det = sp.expand(psi.jacobian(sp.Matrix(y)).det())
    assert det != 0
    moved = pull_back(models.chained(4), psi, y)
    assert generic_filtration(moved).growth == (2, 3, 4)


def test_unicycle_and_car_have_the_textbook_growth():
    assert generic_filtration(models.unicycle()).growth == (2, 3)
    assert generic_filtration(models.car()).growth == (2, 3, 4)
    x, y, th, ph = models.car().coords
    assert filtration_at(models.car(), {th: sp.pi / 2, ph: 0}).growth == (2, 3, 4)


def test_trailers_are_regular_generically_and_singular_when_perpendicular():
    s2 = models.trailers(2)
    assert generic_filtration(s2).growth == (2, 3, 4, 5)
    x, y, a, b, c = s2.coords
    perpendicular = {x: 0, y: 0, a: 0, b: sp.pi / 2, c: sp.pi}
    f = filtration_at(s2, perpendicular)
    assert f.dims == (2, 3, 4, 4, 5)  # a pause at length 4 does not end it
    assert f.degree == 5 and not is_regular(s2, perpendicular)
    aligned = {x: 0, y: 0, a: 0, b: 0, c: 0}
    assert is_regular(s2, aligned)


def test_rank_condition_fails_for_an_integrable_distribution():
    x, y, z = sp.symbols("x y z")
    flat = DriftlessSystem((x, y, z), (sp.Matrix([1, 0, 0]), sp.Matrix([0, 1, 0])))
    f = generic_filtration(flat)
    assert f.growth == (2,) and f.degree is None and not rank_condition(flat)
    assert f.stopped == "stationary"
    at = filtration_at(flat, {x: 0, y: 0, z: 0})
    assert at.dims == (2,) and not at.larc


def test_rank_drops_at_a_singular_point_of_a_rational_field():
    # Z2 = (0, 1, x^2): the bracket [Z1, Z2] = (0, 0, 2x) spans the third direction except on x = 0
    x, y, z = sp.symbols("x y z")
    s = DriftlessSystem((x, y, z), (sp.Matrix([1, 0, 0]), sp.Matrix([0, 1, x**2])))
    assert generic_filtration(s).growth == (2, 3)
    # at x = 0 the first bracket 2x vanishes; [Z1,[Z1,Z2]] = (0,0,2) restores it: growth (2, 2, 3)
    assert filtration_at(s, {x: 0, y: 0, z: 0}).dims == (2, 2, 3)


def test_rational_fields_are_exact_generically_and_where_a_coefficient_vanishes():
    # Z2 = (0, 1, x/(1 + y^2)): [Z1, Z2] = (0, 0, 1/(1 + y^2)) never vanishes, so growth (2, 3) everywhere
    x, y, z = sp.symbols("x y z")
    s = DriftlessSystem((x, y, z), (sp.Matrix([1, 0, 0]), sp.Matrix([0, 1, x / (1 + y**2)])))
    assert generic_filtration(s).growth == (2, 3)
    assert filtration_at(s, {x: 0, y: 3, z: 0}).growth == (2, 3)
    # a rational coefficient whose bracket vanishes on a line: Z2 = (0, 1, x^2/(1 + y^2))
    s2 = DriftlessSystem((x, y, z), (sp.Matrix([1, 0, 0]), sp.Matrix([0, 1, x**2 / (1 + y**2)])))
    assert filtration_at(s2, {x: 0, y: sp.Rational(1, 2), z: 0}).dims == (2, 2, 3)
    assert filtration_at(s2, {x: 1, y: sp.Rational(1, 2), z: 0}).dims == (2, 3)
