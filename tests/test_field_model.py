"""liealg.flows.field_model: the NMPC prediction model of a user's driftless system (issue 11, point 3)."""

from fractions import Fraction

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from liealg.chained.group import trajectory
from liealg.flows import PolynomialFlow
from liealg.flows.field_model import FieldModel, ModelDomainError, domain_guards
from liealg.models import car, chained, trailers

pytest.importorskip("casadi")

CAR, TRAILER = FieldModel(car()), FieldModel(trailers(1))


def car_moves(start, pairs):
    """Moves with ``|u1| <= 2``, ``|u2| <= 1`` keeping ``phi`` in [-1.2, 1.2] (a step that would leave is reflected)."""
    phi, U = start, []
    for v, w in pairs:
        if abs(phi + w) > 1.2:
            w = -w
        phi += w
        U.append((v, w))
    return np.array(U)


unit = st.floats(-1, 1, allow_nan=False)
moves = st.lists(st.tuples(st.floats(-2, 2), unit), min_size=10, max_size=10)


@settings(max_examples=6, deadline=None)
@given(x0=st.tuples(unit, unit, unit, st.floats(-1.2, 1.2)), pairs=moves)
def test_car_prediction_is_the_flow_to_1e_9(x0, pairs):
    U = car_moves(x0[3], pairs)
    assert np.max(np.abs(CAR.predict(x0, U) - CAR.reference(x0, U))) <= 1e-9  # solve_ivp, DOP853, tol 1e-13


@settings(max_examples=6, deadline=None)
@given(x0=st.tuples(unit, unit, unit, unit), pairs=moves)
def test_trailer_prediction_is_the_flow_to_1e_9(x0, pairs):
    U = np.array(pairs)
    assert np.max(np.abs(TRAILER.predict(x0, U) - TRAILER.reference(x0, U))) <= 1e-9


@pytest.mark.parametrize("model", [CAR, TRAILER], ids=["car", "trailer"])
def test_jacobian_matches_central_differences(model):
    rng = np.random.default_rng(3)
    x0 = rng.uniform(-0.5, 0.5, model.n)
    U = car_moves(x0[-1], rng.uniform(-1, 1, (6, 2)) * [2, 1])
    X, J = model.predict_jacobian(x0, U)
    assert X.shape == (6, model.n) and J.shape == (6 * model.n, 6 * model.m)
    assert np.array_equal(X, model.predict(x0, U))
    h, fd = 1e-6, np.zeros_like(J)
    for c in range(U.size):
        e = np.zeros(U.size)
        e[c] = h
        fd[:, c] = (
            model.predict(x0, (U.ravel() + e).reshape(U.shape)) - model.predict(x0, (U.ravel() - e).reshape(U.shape))
        ).ravel() / (2 * h)
    assert np.max(np.abs(J - fd)) <= 1e-7 * np.max(np.abs(J))
    # a move cannot act on the states before it
    assert np.all(J[: model.n, model.m :] == 0)


def test_reference_is_plain_solve_ivp():
    from scipy.integrate import solve_ivp

    x0, (v, w) = np.array([0.1, 0.2, 0.3, 0.4]), (1.3, -0.7)
    plain = solve_ivp(
        lambda t, z: [v * np.cos(z[2]), v * np.sin(z[2]), v * np.tan(z[3]), w],
        (0, 1),
        x0,
        method="DOP853",
        rtol=1e-13,
        atol=1e-13,
    ).y[:, -1]
    assert np.max(np.abs(CAR.reference(x0, [[v, w]])[0] - plain)) <= 1e-12


def test_chained_is_exact_and_matches_the_group_law():
    model = FieldModel(chained(4))
    assert model.kind == "exact"
    x0 = [Fraction(1, 3), Fraction(-1, 2), Fraction(2, 5), Fraction(1, 7)]
    U = [[Fraction(3, 4), Fraction(-1, 3)], [Fraction(-5, 4), Fraction(1, 2)], [Fraction(1, 1), Fraction(2, 3)]]
    states = trajectory([v for v, _ in U], [w for _, w in U], x0=x0)[1:]
    X, J = model.predict_jacobian([float(c) for c in x0], np.array(U, dtype=float))
    assert np.max(np.abs(X - np.array(states, dtype=float))) <= 1e-15
    z, Jlast = PolynomialFlow(chained(4), x0).evaluate(U)
    assert np.max(np.abs(J[-4:] - Jlast)) <= 1e-14


def test_te_rescales_the_inputs():
    U = np.array([[1.0, 0.3], [-0.5, 0.2]])
    half = FieldModel(car(), Te=0.5)
    assert np.max(np.abs(half.predict([0, 0, 0, 0.1], U) - CAR.predict([0, 0, 0, 0.1], U / 2))) <= 1e-12
    X, J = half.predict_jacobian([0, 0, 0, 0.1], U)
    assert np.max(np.abs(J - CAR.predict_jacobian([0, 0, 0, 0.1], U / 2)[1] / 2)) <= 1e-12


def test_the_scipy_fallback_agrees():
    model = FieldModel(car(), method="scipy")
    assert model.kind == "scipy-dop853"
    U = np.array([[1.5, 0.4], [-1.0, -0.6]])
    X, J = model.predict_jacobian([0.1, 0.2, 0.3, 0.2], U)
    X1, J1 = CAR.predict_jacobian([0.1, 0.2, 0.3, 0.2], U)
    assert np.max(np.abs(X - X1)) <= 1e-9 and np.max(np.abs(J - J1)) <= 1e-8


@pytest.mark.parametrize("method", ["casadi", "scipy"])
def test_car_through_the_steering_singularity_is_refused(method):
    model = CAR if method == "casadi" else FieldModel(car(), method="scipy")
    with pytest.raises(ModelDomainError, match="cos\\(phi\\)") as info:
        model.predict([0, 0, 0, 1.4], [[1, 0], [1, 0.3], [1, 0]])  # phi crosses pi/2 in move 1
    assert info.value.move == 1 and info.value.guard == sp.cos(car().coords[3])
    with pytest.raises(ModelDomainError):
        model.flow([0, 0, 0, float(sp.pi / 2)], [1, 0])
    # close to the singularity but not across it: defined
    assert np.all(np.isfinite(model.flow([0, 0, 0, 1.5], [0.1, 0.06])))


def test_non_finite_results_raise():
    x = sp.Symbol("x")
    model = FieldModel(car().__class__((x,), (sp.Matrix([sp.exp(x**2)]),)), method="casadi")
    with pytest.raises(ModelDomainError, match="not finite"):
        model.predict([30.0], [[1.0]])


def test_free_symbols_other_than_coordinates_are_refused_by_name():
    with pytest.raises(ValueError, match="free symbol\\(s\\) l .*parameters"):
        FieldModel(car(sp.Symbol("l")))
    given_l = FieldModel(car(sp.Symbol("l")), parameters={"l": 1})
    assert np.max(np.abs(given_l.predict([0, 0, 0, 0], [[1, 0.5]]) - CAR.predict([0, 0, 0, 0], [[1, 0.5]]))) == 0


def test_attributes_and_shapes():
    assert (CAR.n, CAR.m, CAR.names, CAR.kind) == (4, 2, ("xc", "yc", "theta", "phi"), "casadi-dop853")
    assert domain_guards(list(car().fields[0])) == [(sp.cos(car().coords[3]), False)]
    with pytest.raises(ValueError, match="shape"):
        CAR.predict([0, 0, 0, 0], [1, 0])
    with pytest.raises(ValueError, match="finite"):
        CAR.predict([0, 0, 0, np.nan], [[1, 0]])


def test_without_casadi_auto_falls_back_to_scipy(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "casadi", None)  # import casadi raises ImportError
    assert FieldModel(car()).kind == "scipy-dop853"
    assert FieldModel(chained(3)).kind == "exact"
    with pytest.raises(ImportError, match="chained-nmpc\\[model\\]"):
        FieldModel(car(), method="casadi")


def test_to_casadi_agrees_with_sympy_and_refuses_the_unknown():
    import casadi as ca

    from liealg.flows.field_model import to_casadi

    x, y = sp.symbols("x y")
    X, Y = ca.SX.sym("x"), ca.SX.sym("y")
    exprs = [
        x**-2 * y**3,
        sp.sqrt(x) + x ** sp.Rational(3, 2),
        sp.sec(y) + sp.csc(y) + sp.cot(y),
        sp.asin(y / 2),
        sp.atan(x) * sp.tanh(y) - sp.acos(y / 3) + sp.log(x) * sp.exp(-y) + sp.sinh(x) / sp.cosh(y),
        sp.pi * x + sp.E,
    ]
    for e in exprs:
        f = ca.Function("f", [X, Y], [to_casadi(e, {x: X, y: Y})])
        assert abs(float(f(1.3, -0.7)) - float(e.subs({x: 1.3, y: -0.7}))) <= 1e-13
    with pytest.raises(ValueError, match="gamma"):
        to_casadi(sp.gamma(x), {x: X})
    with pytest.raises(ValueError, match="unknown symbol y"):
        to_casadi(x + y, {x: X})


# -- the compiled route (liealg.flows.compiled_move): the same values as CasADi's virtual machine -------
def _compiled_car():
    from liealg.flows.compiled_move import compiler

    if compiler() is None:
        pytest.skip("no C compiler (the compiled route is off)")
    model = FieldModel(car(), jit=True)  # compiled once per machine, then loaded from the cache
    assert model._jit_state == "compiled"
    return model


@settings(max_examples=6, deadline=None)
@given(x0=st.tuples(unit, unit, unit, st.floats(-1.2, 1.2)), pairs=moves)
def test_compiled_car_moves_match_the_virtual_machine(x0, pairs):
    compiled, vm = _compiled_car(), FieldModel(car(), jit=False)
    U = car_moves(x0[3], pairs)
    for N in (1, 4, 10):
        X0, J0 = vm.predict_jacobian(x0, U[:N])
        X1, J1 = compiled.predict_jacobian(x0, U[:N])
        assert np.allclose(X1, X0, rtol=1e-13, atol=1e-13) and np.allclose(J1, J0, rtol=1e-12, atol=1e-12)
        assert np.allclose(compiled.predict(x0, U[:N]), X0, rtol=1e-13, atol=1e-13)


def test_compiled_car_refuses_the_steering_singularity_as_the_virtual_machine():
    compiled, vm = _compiled_car(), FieldModel(car(), jit=False)
    for model in (compiled, vm):
        with pytest.raises(ModelDomainError) as err:
            model.predict([0, 0, 0, 1.4], [[1, 0], [1, 0.3], [1, 0]])  # phi crosses pi/2 in move 1
        assert err.value.move == 1 and err.value.guard == sp.cos(car().coords[3])


def test_jit_off_keeps_the_virtual_machine(monkeypatch):
    assert FieldModel(car(), jit=False).compile() is False
    monkeypatch.setenv("CHAINED_NMPC_JIT", "0")
    monkeypatch.setenv("CHAINED_NMPC_CACHE", "/nonexistent/cache")  # nothing cached there: nothing loads
    model = FieldModel(car())
    assert model.compile() is False and model._jit_state == "off"
    assert FieldModel(chained(3)).compile() is False  # the exact route has nothing to compile
