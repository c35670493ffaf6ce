"""What a user types means one thing (issue 18, points 7 and 8): a point, a function, a message.

- ``--at``: a coordinate left out is 0 in every command (``growth``, ``chained``, ``horizon --vars``);
  the output and the JSON give every coordinate's value.
- ``sqrt`` (and the other non-rational functions) where the engine can: ``nmpc --vars`` and
  ``horizon --vars`` numerically, ``growth`` refuses in one line, ``chained`` calls it undecided;
  ``sqrt(x**2)``, which sympy makes ``Abs(x)``, is refused when parsed.
- no message shows an internal representation (sympy's domains, rings, Dummies, chart symbols).
- one field on n >= 2 coordinates: a one-line warning that the rank condition cannot hold.
"""

from __future__ import annotations

import json

import pytest
import sympy as sp
from test_hostile import assert_one_line_error, invoke

from verify.errors import UsageError
from verify.messages import not_rational, one_input_warning, plain
from verify.parsing import parse_vars, resolve_point
from verify.safe_expr import parse_expression

UNICYCLE = ["--vars", "x,y,theta", "--field", "cos(theta),sin(theta),0", "--field", "0,0,1"]
#: A system whose fields depend on the coordinate left out of the point (x): its value matters.
COUPLED = ["--vars", "x,y,z", "--field", "1,0,0", "--field", "0,1,x**2"]

#: Words only an internal representation contains.
INTERNAL = (
    "function field",
    "Polynomial ring",
    "lex order",
    "PolyElement",
    "FracElement",
    "DomainMatrix",
    "Dummy",
    "expected an expression",
    "QQ[",
    "ZZ[",
    "t_theta",
    "t_x",
    "Abs(",
    "Traceback",
)


def _json(argv, tmp_path, code=(0, 1)):
    path = tmp_path / "out.json"
    got, out, err, _ = invoke(argv + ["--json", str(path)])
    assert got in code, err
    return json.loads(path.read_text()), out, err


# --------------------------------------------------------------------------------------- one meaning of a point


def test_resolve_point_gives_every_coordinate_in_order_zero_when_left_out():
    x, y, th = parse_vars("x,y,theta")
    assert resolve_point("theta=pi/2", (x, y, th)) == {x: 0, y: 0, th: sp.pi / 2}
    assert list(resolve_point("theta=1,x=2", (x, y, th))) == [x, y, th]
    assert resolve_point(None, (x, y, th)) == {x: 0, y: 0, th: 0}
    with pytest.raises(UsageError, match="not one of the variables"):
        resolve_point("q=1", (x, y, th))


def test_a_point_means_the_same_in_growth_chained_and_horizon(tmp_path):
    at = ["--at", "theta=pi/2"]
    growth, out_g, _ = _json(["growth", "-q"] + UNICYCLE + at, tmp_path)
    chained, out_c, _ = _json(["chained"] + UNICYCLE + at, tmp_path)
    horizon, out_h, _ = _json(["horizon", "-q", "--nc-max", "1"] + UNICYCLE + at, tmp_path)
    full = {"x": "0", "y": "0", "theta": "pi/2"}
    assert growth["point"] == full and chained["point"] == full
    assert horizon["point"] == [full[c] for c in horizon["vars"]]
    for out in (out_g, out_c, out_h):  # the output prints the full point
        assert "x=0, y=0, theta=pi/2" in out


def test_a_coordinate_left_out_is_zero_not_random(tmp_path):
    # the fields depend on x: left out, it is 0 (the same as x=0 given), never a random value
    left_out, out, _ = _json(["growth", "-q"] + COUPLED + ["--at", "y=1"], tmp_path)
    given, _, _ = _json(["growth", "-q"] + COUPLED + ["--at", "x=0,y=1,z=0"], tmp_path)
    assert left_out["point"] == {"x": "0", "y": "1", "z": "0"} == given["point"]
    assert left_out["dims"] == given["dims"] and left_out["regular"] is given["regular"] is False  # x = 0: singular
    assert not any("random" in note for note in left_out["notes"]) and "random" not in out
    chained, _, _ = _json(["chained"] + UNICYCLE + ["--at", "y=1"], tmp_path)
    assert chained["point"] == {"x": "0", "y": "1", "theta": "0"}
    assert not any("random" in note for note in chained["notes"])


# --------------------------------------------------------------------------------------- functions: sqrt, Abs


@pytest.mark.parametrize("text", ["sqrt(x**2)", "2*sqrt(4*x**2)", "(x**2)**0.5", "sqrt(x**2)/x", "(x**6)**(1/2)"])
def test_an_absolute_value_made_by_sympy_is_refused_when_parsed(text):
    (x,) = parse_vars("x")
    with pytest.raises(UsageError, match="absolute value") as info:
        parse_expression(text, (x,))
    assert "Abs" not in str(info.value)


@pytest.mark.parametrize("text", ["sqrt(x**2 + 1)", "(x**4)**(1/2)", "sqrt(2)*x"])
def test_a_smooth_sqrt_is_accepted(text):
    (x,) = parse_vars("x")
    assert not parse_expression(text, (x,)).has(sp.Abs)


@pytest.mark.parametrize("command", ["growth", "chained", "horizon", "nmpc"])
def test_every_command_refuses_sqrt_of_a_square_in_one_line(command):
    argv = [command, "--vars", "x,y,z", "--field", "1,0,sqrt(y**2)", "--field", "0,1,x"]
    argv += {"nmpc": ["--x0", "0,0.5,0", "--steps", "1"], "horizon": ["-q"], "growth": ["-q"]}.get(command, [])
    code, out, err, _ = invoke(argv)
    assert_one_line_error(code, err, "absolute value")


def test_growth_refuses_sqrt_in_one_line_naming_what_takes_it():
    code, out, err, _ = invoke(["growth", "-q", "--vars", "x,y,z", "--field", "1,0,sqrt(1+x**2)", "--field", "0,1,x"])
    assert_one_line_error(code, err, "--field 1, component 3: sqrt(x**2 + 1) is not rational over QQ")
    assert "nmpc --vars" in err and not any(w in err for w in INTERNAL)


def test_chained_calls_sqrt_fields_undecided_in_plain_words(tmp_path):
    data, out, err = _json(
        ["chained", "--vars", "x,y,z", "--field", "1,0,sqrt(1+x**2)", "--field", "0,1,x"], tmp_path, code=(1,)
    )
    assert data["convertible"] is None and "sqrt(x**2 + 1) is not rational" in data["reason"]
    assert not any(w in out + err + data["reason"] for w in INTERNAL)


def test_horizon_takes_sqrt_without_exact_ranks_and_its_notes_are_plain(tmp_path):
    # sqrt in a quadrature: enclosed flows (ball arithmetic), no filtration (its notes say so, plainly)
    data, out, err = _json(
        ["horizon", "-q", "--nc-max", "1", "--vars", "x,y,z", "--field", "1,0,sqrt(1+x**2)", "--field", "0,1,x"],
        tmp_path,
    )
    assert data["flows"]["kind"] in ("validated", "numerical") and data["rows"][0]["jacobian_rank"] == 2
    assert not any(w in out + err + " ".join(data["notes"]) for w in INTERNAL)


def test_nmpc_takes_sqrt(tmp_path):
    data, out, err = _json(
        [
            "nmpc",
            "--vars",
            "x,y,z",
            "--field",
            "1,0,sqrt(1+x**2)",
            "--field",
            "0,1,x",
            "--x0",
            "0,0.5,0",
            "--steps",
            "2",
            "--multistart",
            "2",
        ],
        tmp_path,
        code=(0,),
    )
    assert data["replay"]["max_abs_difference"] <= 1e-9


# --------------------------------------------------------------------------------------- messages


def test_plain_drops_internal_representations_and_names_fields_as_typed():
    raw = (
        "field Z2, component 1: exp(x) is not rational over QQ (expected an expression convertible to a rational "
        "function in Rational function field in x, y over QQ with lex order, got exp(x))"
    )
    assert plain(raw) == "--field 2, component 1: exp(x) is not rational over QQ"
    assert plain("at _Dummy_123 (x = 1)") == "at (internal) (x = 1)"
    assert plain("first line\nsecond line") == "first line"
    assert "nmpc --vars" in not_rational(raw, "growth")


@pytest.mark.parametrize(
    "argv, expected",
    [
        (["growth", "-q"] + UNICYCLE + ["--at", "theta=1/5"], "theta = 1/5 has the half-angle tangent tan(1/10)"),
        (["growth", "-q", "--vars", "x,y", "--field", "1,exp(x)", "--field", "0,1"], "exp(x) is not rational"),
        (["growth", "-q", "--vars", "x,y", "--field", "1,log(1+x**2)", "--field", "0,1"], "is not rational"),
        (["growth", "-q", "--vars", "x,y", "--field", "1,sin(x*y)", "--field", "0,1"], "--field 1"),
        (
            [
                "nmpc",
                "--vars",
                "x,y,z",
                "--field",
                "1,0,0",
                "--field",
                "0,1,0",
                "--x0",
                "0,1,0",
                "--finish",
                "--steps",
                "1",
            ],
            "no transformation to chained form",
        ),
    ],
)
def test_no_error_message_shows_an_internal_representation(argv, expected):
    code, out, err, _ = invoke(argv)
    assert_one_line_error(code, err, expected)
    assert not any(w in err for w in INTERNAL), err


# --------------------------------------------------------------------------------------- one field


def test_the_one_field_warning_names_the_dimension():
    assert "cannot hold" in one_input_warning(1, 2) and one_input_warning(1, 1) is None
    assert one_input_warning(3, 3) is None


@pytest.mark.parametrize(
    "command, extra",
    [
        ("growth", ["-q"]),
        ("horizon", ["-q", "--nc-max", "1"]),
        ("nmpc", ["--x0", "0,0.5,0", "--steps", "1", "--multistart", "1"]),
    ],
)
def test_one_field_gets_one_warning_line_on_stderr(command, extra):
    code, out, err, _ = invoke([command, "--vars", "x,y,theta", "--field", "cos(theta),sin(theta),0"] + extra)
    assert code in (0, 1), err
    warnings = [line for line in err.splitlines() if line.startswith("warning:")]
    assert warnings == [
        "warning: one field on 3 coordinates: the rank condition cannot hold (its brackets with "
        "itself vanish, so every g_k = span{Z1} has dimension <= 1 < 3)"
    ]
    assert "warning" not in out
    code, out, err, _ = invoke(
        [command, "--vars", "x,y,theta", "--field", "cos(theta),sin(theta),0", "--field", "0,0,1"] + extra
    )
    assert "warning:" not in err


def test_a_coordinate_named_u1_is_not_an_input_of_the_chained_form(tmp_path):
    # the constructed feedback names its inputs u_1, u_2 when a coordinate is called u1 (no clash, no refusal)
    path = tmp_path / "c.json"
    code, out, err, _ = invoke(
        ["chained", "--vars", "x,y,u1", "--field", "1,0,y", "--field", "0,1,0", "--json", str(path)]
    )
    data = json.loads(path.read_text())
    assert code == 0, err
    assert data["convertible"] is True and data["transform"]["exact"] is True
    assert data["transform"]["input_symbols"] == ["u_1", "u_2"]
