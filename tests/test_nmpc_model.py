"""The paper's NMPC on a user's model (issue 11, point 3): the same controller, the model's flows."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from liealg.field_model import FieldModel
from liealg.models import car, chained
from liealg.nmpc import (PAPER_X0, NMPCSettings, model_settings, move_matrix, paper_settings, simulate, solve)
from liealg.replay import replay

from test_hostile import assert_one_line_error, invoke  # the same subprocess runner and one-line check

CAR = ["--vars", "xc,yc,theta,phi", "--field", "cos(theta),sin(theta),tan(phi),0", "--field", "0,0,0,1"]


@pytest.mark.parametrize("sim", [1, 2, 3, 4])
def test_the_model_route_on_chained_fields_is_the_chained_controller(sim):
    # the (2,5) chained system given as fields: exact flows, and every solve equal to the chained
    # controller's from the same start (residuals, Jacobian and the hold-the-last-move matrix E)
    model = FieldModel(chained(5))
    assert model.kind == "exact"
    s = paper_settings(sim)
    guess = np.random.default_rng(sim).uniform(-1, 1, (s.Nc, 2))
    a = solve(PAPER_X0[4], np.zeros(5), s, guess=guess)
    b = solve(PAPER_X0[4], np.zeros(5), s, guess=guess, model=model)
    assert b.cost == pytest.approx(a.cost, rel=1e-9)
    assert np.allclose(a.u, b.u, atol=1e-6)


def test_move_matrix_holds_the_last_free_move_or_zeros():
    E = move_matrix(4, 2, 2)
    z = np.array([1.0, 2.0, 3.0, 4.0])
    assert (E @ z).reshape(4, 2).tolist() == [[1, 2], [3, 4], [3, 4], [3, 4]]
    assert (move_matrix(3, 2, 1, tail="zero") @ np.array([5.0, 6.0])).tolist() == [5, 6, 0]
    assert (move_matrix(2, 1, 1, repeat=3) @ np.array([7.0])).tolist() == [7] * 6


def test_settings_take_the_models_inputs_and_unbounded_states():
    s = model_settings(FieldModel(car()), u_max=(2, 1), x_max=(math.inf, math.inf, math.inf, 1.2))
    assert (s.n, s.m, s.Nc) == (4, 2, 4)
    assert s.bounds()[1].tolist() == [2, 1] * 4
    with pytest.raises(ValueError, match="3 positive bounds"):
        NMPCSettings(n=4, m=3, u_max=(1, 1))
    with pytest.raises(ValueError, match="x_max must be finite"):
        NMPCSettings(x_max=(math.nan,) * 5)


@pytest.fixture(scope="module")
def car_loop():
    model = FieldModel(car())
    s = model_settings(model, x_max=(math.inf, math.inf, math.inf, 1.2), multistart=6)
    return model, s, simulate(s, [0, 0.5, 0, 0], 12, model=model)


def test_car_nmpc_from_a_lateral_offset_reaches_the_target_within_the_steering_bound(car_loop):
    model, s, cl = car_loop
    assert cl.residual(12) < 1e-4
    assert not cl.failures()
    assert cl.between_samples_max_abs()[3] <= 1.2 + 1e-7
    assert cl.max_violation() <= 1e-7


def test_car_nmpc_states_are_the_flow_of_its_moves_to_1e9(car_loop):
    # the reported states against solve_ivp (DOP853, rtol = atol = 1e-13), an integrator that
    # shares no code with the model's (CasADi, fixed-step order 8)
    model, s, cl = car_loop
    got = replay(model.system, cl.x[0], cl.u, s.Te)
    assert got["success"]
    assert np.max(np.abs(got["x"] - cl.x)) <= 1e-9


def test_the_nmpc_command_runs_the_car_and_writes_the_simulation_keys(tmp_path):
    out = tmp_path / "car.json"
    code, stdout, err, _ = invoke(["nmpc"] + CAR + ["--x0", "0,0.5,0,0", "--xmax", "phi=1.2", "--steps", "6",
                                                    "--multistart", "4", "--json", str(out)])
    assert code == 0, err
    data = json.loads(out.read_text())
    for key in ("x", "u", "residual", "cost", "max_abs_u", "max_abs_x", "max_violation", "solve_ms", "failures"):
        assert key in data
    assert data["x_max"] == [None, None, None, 1.2]
    assert data["replay"]["max_abs_difference"] <= 1e-9
    assert len(data["u"]) == 6 and len(data["u"][0]) == 2


@pytest.mark.parametrize("extra, message", [
    (["--x0", "0,0.5,0,0", "--xmax", "psi=1"], "'psi' is not one of the states"),
    (["--x0", "0,0.5,0,0", "--xmax", "phi=nan"], "finite"),
    (["--x0", "0,0.5,0,0", "--xmax", "phi=-1"], "must be > 0"),
    (["--x0", "0,0.5,0"], "--x0 has 3 number(s) but --vars names 4"),
    ([], "needs --x0"),
    (["--x0", "0,0.5,0,0", "--target", "1,2"], "--target has 2 number(s)"),
    (["--x0", "0,0.5,0,0", "--umax", "1,2,3"], "--umax: give one number or 2"),
    (["--x0", "0,0.5,0,0", "--xmax", "1,2"], "--xmax: give one number, 4"),
    (["--x0", "0,0.5,0,0", "--sim", "1"], "not both"),
    (["--x0", "0,0.5,0,0", "--finish", "0.1"], "--finish"),
])
def test_bad_input_for_the_model_nmpc_is_one_line(extra, message):
    code, out, err, _ = invoke(["nmpc"] + CAR + extra + ["--steps", "2"])
    assert_one_line_error(code, err, message)


def test_nmpc_without_sim_or_model_is_one_line():
    code, out, err, _ = invoke(["nmpc", "--steps", "2"])
    assert_one_line_error(code, err, "--sim 1..4")
    code, out, err, _ = invoke(["nmpc", "--sim", "1", "--xmax", "x1=2"])
    assert_one_line_error(code, err, "NAME=VALUE needs --vars")
