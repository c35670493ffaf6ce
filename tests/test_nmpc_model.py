"""The paper's NMPC on a user's model (issue 11, point 3): the same controller, the model's flows."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import sympy as sp
from test_hostile import assert_one_line_error, invoke  # the same subprocess runner and one-line check

from liealg.flows.field_model import FieldModel
from liealg.flows.independent_replay import replay
from liealg.models import car, chained
from liealg.nmpc import PAPER_X0, NMPCSettings, model_settings, move_matrix, paper_settings, simulate, solve

CAR = ["--vars", "xc,yc,theta,phi", "--field", "cos(theta),sin(theta),tan(phi),0", "--field", "0,0,0,1"]
#: The paper's change of coordinates and inputs (8) for the car, as ``chained`` takes it.
CAR8 = [
    "--transform",
    "x=xc,tan(phi)/cos(theta)**3,tan(theta),yc",
    "--inputs",
    "v=u1*cos(theta),w=u2/(cos(theta)**3*cos(phi)**2)+3*tan(phi)**2*sin(theta)*u1/cos(theta)**4",
]
#: The (2,4) chained form in polynomial disguise (tests/test_steering.py builds it), and the inverse disguise.
DISGUISED = [
    "--vars",
    "z1,z2,z3,z4",
    "--field",
    "1,2*z1,2*z2-2*z1**2,-2*z1**5+4*z1**3*z2+z1**3-2*z1**2*z3-2*z1*z2**2-z1*z2+2*z2*z3+z3+1",
    "--field",
    "0,1,z1,0",
]
UNDISGUISE = ["--transform", "z1,z2-z1**2,z3-z1*(z2-z1**2),z4-(z3-z1*(z2-z1**2))**2-z1", "--inputs", "v=u1,w=u2"]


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
    code, stdout, err, _ = invoke(
        ["nmpc"]
        + CAR
        + ["--x0", "0,0.5,0,0", "--xmax", "phi=1.2", "--steps", "6", "--multistart", "4", "--json", str(out)]
    )
    assert code == 0, err
    data = json.loads(out.read_text())
    for key in ("x", "u", "residual", "cost", "max_abs_u", "max_abs_x", "max_violation", "solve_ms", "failures"):
        assert key in data
    assert data["x_max"] == [None, None, None, 1.2]
    assert data["replay"]["max_abs_difference"] <= 1e-9
    assert len(data["u"]) == 6 and len(data["u"][0]) == 2


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--x0", "0,0.5,0,0", "--xmax", "psi=1"], "'psi' is not one of the states"),
        (["--x0", "0,0.5,0,0", "--xmax", "phi=nan"], "finite"),
        (["--x0", "0,0.5,0,0", "--xmax", "phi=-1"], "must be > 0"),
        (["--x0", "0,0.5,0"], "--x0 has 3 number(s) but --vars names 4"),
        ([], "needs --x0"),
        (["--x0", "0,0.5,0,0", "--target", "1,2"], "--target has 2 number(s)"),
        (["--x0", "0,0.5,0,0", "--umax", "1,2,3"], "--umax: give one number or 2"),
        (["--x0", "0,0.5,0,0", "--xmax", "1,2"], "--xmax: give one number, 4"),
        (["--x0", "0,0.5,0,0", "--sim", "1"], "not both"),
        (["--x0", "0,0.5,0,0", "--finish", "--transform", "x=xc,theta,phi,yc"], "--transform and --inputs go together"),
        (["--x0", "0,0.5,0,0", "--transform", "x=xc,theta,phi,yc", "--inputs", "v=u1,w=u2"], "give --finish too"),
        (
            ["--x0", "0,0.5,0,0", "--finish", "--transform", "x=xc,theta,phi,yc", "--inputs", "v=u1,w=u2"],
            "not a transformation to the chained form",
        ),
        (["--x0", "0,0.5,0,0", "--finish", "--target", "0,0,1.5707963267948966,0"] + CAR8, "singular at the target"),
        (["--x0", "0,0.5,0,0", "--finish", "0"], "--finish must be > 0"),
    ],
)
def test_bad_input_for_the_model_nmpc_is_one_line(extra, message):
    code, out, err, _ = invoke(["nmpc"] + CAR + extra + ["--steps", "2"])
    assert_one_line_error(code, err, message)


def test_nmpc_without_sim_or_model_is_one_line():
    code, out, err, _ = invoke(["nmpc", "--steps", "2"])
    assert_one_line_error(code, err, "--sim 1..4")
    code, out, err, _ = invoke(["nmpc", "--sim", "1", "--xmax", "x1=2"])
    assert_one_line_error(code, err, "NAME=VALUE needs --vars")


# ------------------------------------------------------------------------ --finish: exact steering (issue 18, point 9)


def test_the_disguised_fields_are_the_pushforward_built_in_test_steering():
    from test_steering import _disguised

    from verify.parsing import parse_field, parse_vars

    system, _ = _disguised()
    coords = parse_vars("z1,z2,z3,z4")
    typed = [parse_field(DISGUISED[k], coords, 1) for k in (3, 5)]
    on = dict(zip(system.coords, coords))
    assert all(sp.expand(a - b.xreplace(on)) == 0 for A, B in zip(typed, system.fields) for a, b in zip(A, B))


def _finish_run(tmp_path, argv):
    out = tmp_path / "finish.json"
    code, stdout, err, _ = invoke(["nmpc"] + argv + ["--json", str(out)])
    assert code == 0, err
    return json.loads(out.read_text()), stdout


def test_the_car_with_finish_ends_at_the_origin_within_1e9(tmp_path):
    # the command (the chained form constructed), with fewer first-step starts and steps
    data, stdout = _finish_run(
        tmp_path, CAR + ["--x0", "0,0.5,0,0", "--xmax", "phi=1.2", "--finish", "--multistart", "4", "--steps", "8"]
    )
    f = data["finish"]
    assert f["transform"]["source"] == "constructed" and f["from_step"] == len(data["u"])
    assert np.linalg.norm(data["x"][-1]) < f["radius"] == 0.01  # handed over within the radius
    assert np.linalg.norm(f["final"]) <= 1e-9 and f["final_error"] <= 1e-9
    assert f["x"][0] == data["x"][-1] and len(f["moves"]) == 4
    assert f["replay"]["max_abs_difference"] <= 1e-9 and data["replay"]["max_abs_difference"] <= 1e-9
    assert f["max_violation"] == 0 and f["max_abs_x_by_state"]["phi"] <= 1.2
    assert "finish: from step" in stdout


def test_the_disguised_chained_system_with_finish_ends_at_the_origin_within_1e9(tmp_path):
    data, _ = _finish_run(
        tmp_path, DISGUISED + UNDISGUISE + ["--x0", "0,0,0,0.5", "--finish", "--steps", "8", "--multistart", "4"]
    )
    f = data["finish"]
    assert f["transform"]["source"] == "given"
    assert np.linalg.norm(f["final"]) <= 1e-9 and f["replay"]["max_abs_difference"] <= 1e-9
    assert np.allclose(f["u_first"], f["moves"])  # (v, w) = (u1, u2) for this transformation


def test_the_disguised_chained_system_finishes_with_the_transformation_it_constructs(tmp_path):
    # no --transform: the construction finds one regular at the origin (issue 18, point 4), and steers with it
    data, _ = _finish_run(tmp_path, DISGUISED + ["--x0", "0,0,0,0.5", "--finish", "--steps", "8", "--multistart", "4"])
    f = data["finish"]
    assert f["transform"]["source"] == "constructed"
    assert np.linalg.norm(f["final"]) <= 1e-9 and f["replay"]["max_abs_difference"] <= 1e-9


def test_finish_says_when_the_loop_never_comes_within_the_radius(tmp_path):
    data, stdout = _finish_run(
        tmp_path,
        DISGUISED + UNDISGUISE + ["--x0", "0,0,0,0.5", "--finish", "1e-30", "--steps", "2", "--multistart", "2"],
    )
    assert data["finish"]["from_step"] is None and "moves" not in data["finish"]
    assert len(data["u"]) == 2 and "no exact steering" in stdout


def test_finish_refuses_a_model_without_a_chained_form():
    code, out, err, _ = invoke(
        ["nmpc", "--vars", "x,y,z", "--field", "1,0,0", "--field", "0,1,0", "--x0", "0,0,0", "--finish", "--steps", "2"]
    )
    assert_one_line_error(code, err, "no transformation to chained form for your model")
