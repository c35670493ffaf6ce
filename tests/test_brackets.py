"""The Lie bracket [X, Y] = DY X - DX Y: antisymmetry, bilinearity, Jacobi on random polynomial fields."""

import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from liealg.lie.fields import bracket, is_zero_field

Z = sp.symbols("z1:4")
MONOMIALS = [sp.Integer(1), *Z, Z[0] * Z[1], Z[2] ** 2]

coefficients = st.lists(st.integers(-3, 3), min_size=len(MONOMIALS) * 3, max_size=len(MONOMIALS) * 3)


def field(coeffs):
    k = len(MONOMIALS)
    return sp.Matrix([sum(c * m for c, m in zip(coeffs[i * k : (i + 1) * k], MONOMIALS)) for i in range(3)])


def zero(v):
    return all(sp.Poly(e, *Z).is_zero for e in v)


@given(coefficients, coefficients)
def test_bracket_is_antisymmetric(a, b):
    X, Y = field(a), field(b)
    assert zero(bracket(X, Y, Z) + bracket(Y, X, Z))


@settings(max_examples=20)
@given(coefficients, coefficients, coefficients, st.integers(-5, 5), st.integers(-5, 5))
def test_bracket_is_bilinear(a, b, c, s, t):
    X, Y, W = field(a), field(b), field(c)
    assert zero(bracket(s * X + t * Y, W, Z) - s * bracket(X, W, Z) - t * bracket(Y, W, Z))


@settings(max_examples=12)
@given(coefficients, coefficients, coefficients)
def test_bracket_satisfies_jacobi(a, b, c):
    X, Y, W = field(a), field(b), field(c)
    total = bracket(X, bracket(Y, W, Z), Z) + bracket(Y, bracket(W, X, Z), Z) + bracket(W, bracket(X, Y, Z), Z)
    assert zero(total)


def test_bracket_of_coordinate_fields_is_the_textbook_one():
    # [∂1, z1 ∂2] = ∂2: a bracket that is not zero, so the sign convention is checked too
    X = sp.Matrix([1, 0, 0])
    Y = sp.Matrix([0, Z[0], 0])
    assert bracket(X, Y, Z) == sp.Matrix([0, 1, 0])
    assert not is_zero_field(bracket(X, Y, Z))
