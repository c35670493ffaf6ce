"""Hostile input (issue 14): no expression runs code, bad paths and numbers are one line with exit 2 before any
work, every long computation is estimated and refused (or stopped) within its budget, and random argument
vectors never give a traceback."""

import contextlib
import io
import json
import os
import subprocess
import sys
import time

import pytest
import sympy as sp
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from verify.budget import BudgetExceeded, Deadline
from verify.cli import main
from verify.errors import UsageError
from verify.paths import check_output
from verify.safe_expr import parse_expression, parse_vars


def invoke(argv):
    """Run ``python -m verify ARGV`` in process: (exit code, stdout, stderr, seconds)."""
    out, err = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue(), time.perf_counter() - start


def assert_one_line_error(code, err, contains=None):
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), err
    assert "Traceback" not in err
    if contains is not None:
        assert contains in lines[0], lines[0]


# --------------------------------------------------------------------------- injection payloads


def _payloads(sentinel):
    touch = f"__import__('os').system('touch {sentinel}')"
    return [
        f"1+0*sin.eval.__func__.__globals__['__builtins__']['__import__']('os').system('touch {sentinel}')",
        f"0*Integer.__new__.__globals__['__builtins__']['__import__']('os').system('touch {sentinel}')",
        touch,
        f"getattr(sin, '__globals__')['__builtins__']['__import__']('os').system('touch {sentinel}')",
        f"(lambda: {touch})()",
        f"[{touch}][0]",
        "[1][0]",
        "x[0]",
        "().__class__.__bases__[0].__subclasses__()",
        "'{}'.format(1)",
        "'{0.__class__}'.format(x)",
        f"f'{{{touch}}}'",
        '"a"*10',
        "b'a'",
        f'exec("{touch}")',
        f'eval("{touch}")',
        f"open('{sentinel}', 'w')",
        "Symbol('x')",
        "Integer(1)",
        "ｓin(x)",
        "ｓin.__class__",
        "ｘ",
        "x\u2212y",
        "sin(x)(1)",
        "sin(x=1)",
        "sin(*[x])",
        "x if 1 else 0",
        "x == 1",
        "x and 1",
        "not x",
        "(y := 1)",
        "[i for i in (1,)]",
        "{1: 2}",
        "(x, y)",
        "x // 2",
        "x % 2",
        "x @ x",
        "~x",
        "x << 1",
        "1j*x",
        "True*x",
        "None",
        "...",
        "__builtins__",
        "_x",
        "x.real",
        "sin.__name__",
        "x\x00",
        "9**9**9*x",
        "x**1000000",
        "(x**64)**64",
        "2**(2**64)",
        "10**10**10",
        "1e309*x",
        "1/0",
        "0**-1",
        "tan(pi/2)",
        "(" * 60 + "x" + ")" * 60,
        "x+" * 1500 + "x",
        "9" * 200,
    ]


@pytest.mark.parametrize("index", range(len(_payloads("S"))))
def test_an_injection_payload_in_a_field_is_refused_and_runs_nothing(index, tmp_path):
    sentinel = tmp_path / "ran"
    payload = _payloads(sentinel)[index]
    code, out, err, _ = invoke(["growth", "--vars", "x,y", "--field", f"1,{payload}", "--field", "0,1"])
    assert_one_line_error(code, err)
    assert not sentinel.exists()


@pytest.mark.parametrize("index", range(0, len(_payloads("S")), 3))
def test_an_injection_payload_in_a_point_is_refused_and_runs_nothing(index, tmp_path):
    sentinel = tmp_path / "ran"
    payload = _payloads(sentinel)[index]
    code, out, err, _ = invoke(["growth", "--vars", "x,y", "--field", "1,0", "--field", "0,x", "--at", f"x={payload}"])
    assert_one_line_error(code, err)
    assert not sentinel.exists()


@pytest.mark.parametrize(
    "names",
    [
        "__class__,y",
        "x.y,z",
        "sin,y",
        "ｘ,y",
        "lambda,y",
        "x,,y",
        "",
        "x,x",
        "_a,b",
        ",".join(f"v{k}" for k in range(41)),
    ],
)
def test_a_hostile_variable_list_is_refused(names):
    code, _, err, _ = invoke(["growth", "--vars", names, "--field", "1,0", "--field", "0,1"])
    assert_one_line_error(code, err)


def test_the_safe_parser_builds_the_expected_expressions():
    x, y, theta = parse_vars("x,y,theta")
    v = (x, y, theta)
    assert parse_expression("cos(theta)**2 + 0.5*x", v) == sp.cos(theta) ** 2 + x / 2
    assert parse_expression("x**(1/2) - 2**x + -x**-2", v) == sp.sqrt(x) - 2**x - x**-2
    assert parse_expression("pi*E + sqrt(2)", v) == sp.pi * sp.E + sp.sqrt(2)
    assert parse_expression("(x+1)**64", v) == (x + 1) ** 64
    assert parse_expression("1e-3*y", v) == sp.Rational(1, 1000) * y
    with pytest.raises(UsageError, match="unknown symbol 'z'"):
        parse_expression("z", v)


def test_the_safe_parser_never_calls_eval_or_parse_expr(monkeypatch):
    import builtins

    import sympy.parsing.sympy_parser as sympy_parser

    def forbidden(*args, **kwargs):
        raise AssertionError("eval/parse_expr/sympify of text called")

    monkeypatch.setattr(builtins, "eval", forbidden)
    monkeypatch.setattr(sympy_parser, "parse_expr", forbidden)
    (x,) = parse_vars("x")
    assert parse_expression("sin(x)**2 + 3/4", (x,)) == sp.sin(x) ** 2 + sp.Rational(3, 4)


# --------------------------------------------------------------------------- output paths

_COMMANDS = {
    "main": ["--n", "3", "--only", "D2", "-q"],
    "growth": ["growth", "--vars", "x,y", "--field", "1,0", "--field", "0,x"],
    "horizon": ["horizon", "--n", "3", "-q"],
    "nmpc": ["nmpc", "--sim", "1", "--steps", "2"],
}


@pytest.mark.parametrize("command", _COMMANDS)
@pytest.mark.parametrize(
    "path, message",
    [
        ("/nonexistent-folder/x.json", "does not exist"),
        ("DIR", "is a directory"),
        ("DIR/", "is a directory"),
        ("/proc/x.json", "/proc"),
        ("", "empty path"),
        ("/dev/null", "/dev"),
    ],
)
def test_a_bad_json_path_is_one_line_before_any_work(command, path, message, tmp_path):
    path = path.replace("DIR", str(tmp_path))
    code, out, err, seconds = invoke(_COMMANDS[command] + ["--json", path])
    assert_one_line_error(code, err, message)
    assert out == "" and seconds < 2.0


@pytest.mark.parametrize(
    "path, message",
    [
        ("/nonexistent-folder/a.png", "does not exist"),
        ("DIR", "is a directory"),
        ("DIR/fig", "unknown figure suffix"),
        ("DIR/fig.bmp", "unknown figure suffix"),
        ("DIR/fig.png/", "is a directory"),
        ("-", "standard output"),
        ("", "empty path"),
    ],
)
def test_a_bad_plot_path_is_one_line_before_any_work(path, message, tmp_path):
    path = path.replace("DIR", str(tmp_path))
    code, out, err, seconds = invoke(_COMMANDS["nmpc"] + ["--plot", path])
    assert_one_line_error(code, err, message)
    assert seconds < 2.0


def test_the_plot_is_written_under_the_reported_name(tmp_path):
    path = tmp_path / "fig.svg"
    code, out, err, _ = invoke(["nmpc", "--sim", "1", "--steps", "2", "--plot", str(path)])
    assert code == 0 and path.is_file() and f"figure written to {path}" in out
    assert sorted(os.listdir(tmp_path)) == ["fig.svg"]


def test_check_output_accepts_a_new_file_and_stdout(tmp_path):
    assert check_output(str(tmp_path / "new.json"), "--json") == str(tmp_path / "new.json")
    assert check_output("-", "--json") == "-"
    assert check_output(None, "--json") is None


@pytest.mark.parametrize("command", _COMMANDS)
def test_json_to_stdout_is_only_json(command):
    code, out, err, _ = invoke(_COMMANDS[command] + ["--json", "-"])
    assert code in (0, 1), err
    json.loads(out)  # the whole of stdout is one JSON document; the table went to stderr
    assert "Traceback" not in err


# --------------------------------------------------------------------------- budgets and sizes


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--n", "20"], "over the budget of 600 s"),
        (["--n", "1000000"], "exceeds the budget"),
        (["--n", "3", "--nc-max", "1000"], "--nc-max must be <= 200"),
        (["--budget", "nan"], "--budget must be a finite number"),
        (["--budget", "inf"], "--budget must be a finite number"),
        (["--budget", "0"], "--budget must be a finite number of seconds > 0"),
        (["--n", "5", "--budget", "1"], "over the budget of 1 s"),
        (["--seed", "-1"], "--seed must be >= 0"),
        (["--seed", "1e3"], "--seed must be an integer"),
        (["horizon", "--n", "300"], "exceeds the budget"),
        (["horizon", "--n", "3", "--nc-max", "400"], "--nc-max must be <= 200"),
        (["horizon", "--n", "3", "--nc-max", "60"], "--nc-max 22"),
        (["horizon", "--budget", "nan"], "--budget must be a finite number"),
        (["nmpc", "--sim", "1", "--steps", "10000000"], "exceeds the budget of 120 s"),
        (["nmpc", "--sim", "1", "--steps", "10000000000"], "--steps must be <="),
        (["nmpc", "--sim", "1", "--nc", "30", "--np", "30"], "exceeds the budget"),
        (["nmpc", "--sim", "1", "--budget=-inf"], "--budget must be a finite number"),
        (["growth", "--vars", "x,y", "--field", "1,0", "--field", "0,x", "--budget", "nan"], "finite"),
        (["growth", "--vars", "x,y", "--field", "1,0", "--field", "0,9**9**9*x"], "exponent 387420489"),
        (
            ["growth", "--vars", "x,y", "--field", "1,0", "--field", "0,y*x**1000000", "--at", "x=1,y=0"],
            "exponent 1000000",
        ),
        (
            ["growth", "--vars", "x,y", "--field", "1,0", "--field", "0,x", "--max-length", "100000"],
            "--max-length must be <=",
        ),
    ],
)
def test_a_long_computation_is_refused_up_front(argv, message):
    code, out, err, seconds = invoke(argv)
    assert_one_line_error(code, err, message)
    assert seconds < 5.0


def test_growth_of_a_six_variable_tangent_product_is_stopped_at_its_budget():
    tangents = "tan(a)*tan(b)*tan(c)*tan(d)*tan(e)*tan(f)"
    argv = [
        "growth",
        "--vars",
        "a,b,c,d,e,f",
        "-q",
        "--budget",
        "2",
        "--field",
        f"{tangents},tan(b)*tan(c),tan(c)*tan(d),tan(d)*tan(e),tan(e)*tan(f),tan(f)*tan(a)",
        "--field",
        "0,0,0,0,0,1",
    ]
    code, out, err, seconds = invoke(argv)
    assert_one_line_error(code, err, "over the budget of 2.0 s (raise it with --budget)")
    assert seconds < 6.0


def test_a_deadline_stops_pure_python_work_even_through_broad_excepts():
    start = time.perf_counter()
    deadline = Deadline(0.2, "spin")
    with pytest.raises(BudgetExceeded, match="spin: stopped after"):
        with deadline:
            while True:
                try:
                    sum(range(10000))
                except Exception:  # a broad except swallows the first alarm, not the next ones
                    pass
    assert deadline.expired and time.perf_counter() - start < 3.0


def test_checks_over_the_budget_are_refused_alone_and_the_run_finishes(capsys):
    # --n 3 --nc-max 100: the identities extended to Nc = 100 are each far over the budget; they are
    # refused before any work (unresolved, with the reason), and the rest of the run is decided
    import time

    from verify.cli import main

    start = time.perf_counter()
    assert main(["--n", "3", "--nc-max", "100", "-q", "--only", "A.17,A.22-sum,D2"]) == 1
    assert time.perf_counter() - start < 60
    out = capsys.readouterr().out
    assert "refused: " in out and "over the budget" in out.replace("exceeds the budget", "over the budget")
    assert "D2 " in out and "holds" in out


def test_the_main_run_plan_grows_with_n_and_nc_max():
    import paper_checks
    from paper_checks.claim import Context, plan

    ids = list(paper_checks.REGISTRY)

    def total(n, nc=None):
        return sum(plan(Context(n=n, nc_max=nc, budget=1e12), ids, budget=1e12).values())

    assert total(5) < total(9) < total(20)
    assert total(3, 10) < total(3, 16)


def test_n2_with_nc_max_4_skips_the_appendix_identities_that_need_n_at_least_3():
    code, out, err, _ = invoke(["--n", "2", "--nc-max", "4", "-q", "--only", "A.24,A.25,A.27,A.32,A.31"])
    assert code == 0, out
    assert "not applicable for n = 2: A.24, A.25, A.27, A.32" in out
    assert "max() arg" not in out


# --------------------------------------------------------------------------- numbers


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--x0", "nan,0,0,0,0"], "finite"),
        (["--x0", "inf,0,0,0,0"], "finite"),
        (["--x0", "1e308,0,0,0,0"], "within"),
        (["--x0", "1,2"], "--x0 has 2 numbers but n = 5"),
        (["--x0", "1,,2"], "expected comma-separated numbers"),
        (["--alpha", "inf"], "finite"),
        (["--alpha", "0.5"], "--alpha must be >= 1"),
        (["--umax", "nan"], "finite"),
        (["--umax", "0"], "--umax must be > 0"),
        (["--xmax", "nan"], "finite"),
        (["--xmax", "-1"], "--xmax must be > 0"),
        (["--np", "1000"], "--np must be <= 200"),
        (["--np", "150"], "alpha^(Np-1)"),
        (["--np", "3"], "exceeds the prediction horizon"),
        (["--nc", "0"], "--nc must be >= 1"),
        (["--steps", "0"], "--steps must be >= 1"),
        (["--multistart", "-1"], "--multistart must be >= 0"),
        (["--seed", "-5"], "--seed must be >= 0"),
        (["--finish", "nan"], "finite"),
        (["--n", "1000"], "--n must be <= 30"),
    ],
)
def test_a_bad_number_for_nmpc_is_one_line(extra, message):
    code, out, err, _ = invoke(["nmpc", "--sim", "1", "--steps", "2"] + extra)
    assert_one_line_error(code, err, message)


# --------------------------------------------------------------------------- property tests

_HOSTILE_NUMBERS = ["nan", "inf", "-inf", "1e308", "-1", "0", "1e-320", "abc", "", "1_0", "9" * 50, "0x10", "2.5"]


def _number_text(low, high):
    return st.one_of(st.integers(low, high).map(str), st.sampled_from(_HOSTILE_NUMBERS))


def _assert_contract(argv, budget_slack=4.0):
    code, out, err, seconds = invoke(argv)
    event(f"exit {code}")  # --hypothesis-show-statistics: how many examples ran, how many were refused
    assert code in (0, 1, 2), (argv, code, err)
    assert "Traceback" not in err and "Traceback" not in out, (argv, err)
    if code == 2:
        lines = [line for line in err.strip().splitlines() if not line.startswith("  … ")]
        assert len(lines) == 1 and lines[0].startswith("error:"), (argv, err)
    budget = next((float(b) for a, b in zip(argv, argv[1:]) if a == "--budget"), None)
    if budget is not None and budget == budget and 0 < budget < 1e6:
        assert seconds < budget + budget_slack, (argv, seconds)
    return code


_PROPERTY = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])

_TOKENS = [
    "x",
    "y",
    "1",
    "2",
    "0.5",
    "+",
    "-",
    "*",
    "/",
    "**",
    "(",
    ")",
    "sin(",
    "cos(",
    "tan(",
    "exp(",
    "sqrt(",
    "pi",
    "E",
    ",",
    ".",
    "__class__",
    "[0]",
    "'a'",
    "lambda:",
    "ｓ",
    "9**9",
    "64",
    "65",
    "=",
    " ",
]


@_PROPERTY
@given(
    fields=st.lists(st.lists(st.sampled_from(_TOKENS), max_size=12).map("".join), min_size=1, max_size=3),
    at=st.none() | st.lists(st.sampled_from(_TOKENS), max_size=6).map(lambda t: "x=" + "".join(t)),
    budget=st.sampled_from(["2", "nan", "-1", "0.5"]),
)
def test_random_growth_arguments_keep_the_contract(fields, at, budget):
    argv = ["growth", "--vars", "x,y", "-q", "--budget", budget]
    for f in fields:
        argv += ["--field", f]
    if at is not None:
        argv += ["--at", at]
    _assert_contract(argv)


@_PROPERTY
@given(
    sim=st.sampled_from(["1", "2", "3", "4", "5", "x"]),
    options=st.dictionaries(
        st.sampled_from(
            [
                "--nc",
                "--np",
                "--alpha",
                "--umax",
                "--xmax",
                "--steps",
                "--multistart",
                "--seed",
                "--finish",
                "--x0",
                "--n",
            ]
        ),
        st.one_of(_number_text(-3, 12), st.lists(_number_text(-5, 5), min_size=1, max_size=6).map(",".join)),
        max_size=4,
    ),
    budget=st.sampled_from(["3", "nan", "0.01"]),
)
def test_random_nmpc_arguments_keep_the_contract(sim, options, budget):
    argv = ["nmpc", "--sim", sim, "--budget", budget]
    options.setdefault("--steps", "2")
    for key, value in options.items():
        argv += [key, value]
    _assert_contract(argv)


@_PROPERTY
@given(
    n=_number_text(-1, 6), nc_max=st.none() | _number_text(-1, 9), budget=st.sampled_from(["3", "nan", "1e-6", "inf"])
)
def test_random_horizon_arguments_keep_the_contract(n, nc_max, budget):
    argv = ["horizon", "-q", "--n", n, "--budget", budget]
    if nc_max is not None:
        argv += ["--nc-max", nc_max]
    _assert_contract(argv)


@_PROPERTY
@given(
    n=_number_text(-1, 40),
    nc_max=st.none() | _number_text(0, 40),
    only=st.sampled_from(["D2", "A.16", "A.17,A.18", "P1-sufficient", "NOPE", "A.24,A.25", ""]),
    budget=st.sampled_from(["3", "nan", "0", "1e-9", "-inf"]),
    seed=_number_text(-2, 2**64),
)
def test_random_main_run_arguments_keep_the_contract(n, nc_max, only, budget, seed):
    argv = ["-q", "--n", n, "--only", only, "--budget", budget, "--seed", seed]
    if nc_max is not None:
        argv += ["--nc-max", nc_max]
    _assert_contract(argv)


# --------------------------------------------------------------------------- end to end


@pytest.mark.parametrize(
    "argv",
    [
        [
            "growth",
            "--vars",
            "x,y",
            "--field",
            "1+0*sin.eval.__func__.__globals__['__builtins__']['__import__']('os').system('touch SENTINEL'),0",
            "--field",
            "0,1",
        ],
        ["--n", "20"],
        ["nmpc", "--sim", "1", "--x0", "nan,0,0,0,0"],
    ],
)
def test_the_program_answers_hostile_input_in_one_line(argv, tmp_path):
    sentinel = tmp_path / "ran"
    argv = [a.replace("SENTINEL", str(sentinel)) for a in argv]
    proc = subprocess.run([sys.executable, "-m", "verify", *argv], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert proc.stderr.startswith("error:") and "Traceback" not in proc.stderr
    assert not sentinel.exists()


def test_a_main_run_check_still_running_at_the_end_of_the_budget_is_stopped_and_unresolved(monkeypatch, tmp_path):
    from paper_checks.claim import REGISTRY

    def spin(ctx):
        while True:
            try:
                sum(range(1000))
            except Exception:
                pass

    monkeypatch.setitem(REGISTRY, "SPIN", spin)
    path = tmp_path / "r.json"
    code, out, err, seconds = invoke(["--only", "SPIN", "--budget", "1", "-q", "--json", str(path)])
    claim = json.loads(path.read_text())["claims"][0]
    assert (
        code == 1
        and claim["status"] == "unresolved"
        and "the run's budget of 1 s ran out" in claim["evidence"]["summary"]
    )
    assert seconds < 4.0


@settings(max_examples=100, deadline=None)
@given(text=st.text(max_size=80))
def test_the_safe_parser_on_any_text_returns_an_expression_or_a_usage_error(text):
    x, y = parse_vars("x,y")
    try:
        expr = parse_expression(text, (x, y))
    except UsageError as exc:
        assert "\n" not in str(exc)
        return
    assert isinstance(expr, sp.Expr) and expr.free_symbols <= {x, y}


_GRAMMAR = st.recursive(
    st.sampled_from(["x", "y", "1", "0", "2.5", "pi", "E", "1e300", "65", "__x", "sin", "'s'"]),
    lambda inner: st.one_of(
        st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "**", ".", "[", "//", "=="]), inner).map(
            lambda t: f"({t[0]}{t[1]}{t[2]}" + ("]" if t[1] == "[" else "") + ")"
        ),
        st.tuples(st.sampled_from(["sin", "exp", "tan", "sqrt", "log", "getattr", "lambda:", "-"]), inner).map(
            lambda t: f"{t[0]}({t[1]})"
        ),
    ),
    max_leaves=12,
)


@settings(max_examples=100, deadline=None)
@given(text=_GRAMMAR)
def test_the_safe_parser_on_generated_expressions_is_fast_and_safe(text):
    x, y = parse_vars("x,y")
    start = time.perf_counter()
    try:
        expr = parse_expression(text, (x, y))
        assert isinstance(expr, sp.Expr) and not expr.has(sp.zoo, sp.nan, sp.I)
    except UsageError:
        pass
    assert time.perf_counter() - start < 2.0


# =========================================================================== round two (issue 20)

import math

from verify.paths import replacing

_UNICYCLE = ["--vars", "x,y,theta", "--field", "cos(theta),sin(theta),0", "--field", "0,0,1"]
_CAR = ["--vars", "x,y,theta,phi", "--field", "cos(theta),sin(theta),tan(phi),0", "--field", "0,0,0,1"]


def program(argv, env=None, timeout=120):
    """``python -m verify ARGV`` in a fresh process (its supervisor too): (exit code, stdout, stderr, seconds)."""
    start = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "verify", *argv], capture_output=True, timeout=timeout, env=env)
    return proc.returncode, proc.stdout, proc.stderr.decode("utf-8", "replace"), time.monotonic() - start


# --------------------------------------------------------------------------- output files


@pytest.mark.parametrize("command", ["growth", "nmpc"])
def test_a_json_path_that_is_a_symbolic_link_is_refused_and_its_target_left_alone(command, tmp_path):
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    target = outside / "keep.txt"
    target.write_text("keep")
    link = tmp_path / "out.json"
    link.symlink_to(target)
    code, out, err, seconds = invoke(_COMMANDS[command] + ["--json", str(link)])
    assert_one_line_error(code, err, "is a symbolic link")
    assert target.read_text() == "keep" and seconds < 2


def test_a_dangling_link_and_a_link_into_a_missing_folder_are_refused_before_any_work(tmp_path):
    dangling = tmp_path / "d.json"
    dangling.symlink_to(tmp_path / "not-yet.json")
    into_missing = tmp_path / "m.png"
    into_missing.symlink_to(tmp_path / "no" / "such" / "m.png")
    code, _, err, seconds = invoke(_COMMANDS["growth"] + ["--json", str(dangling)])
    assert_one_line_error(code, err, "is a symbolic link")
    assert not (tmp_path / "not-yet.json").exists()
    code, _, err, seconds = invoke(_COMMANDS["nmpc"] + ["--plot", str(into_missing)])
    assert_one_line_error(code, err, "is a symbolic link")
    assert seconds < 2


def test_a_folder_reached_through_a_link_is_fine(tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    (tmp_path / "via").symlink_to(real)
    code, _, err, _ = invoke(_COMMANDS["growth"] + ["--json", str(tmp_path / "via" / "g.json")])
    assert code == 0, err
    assert json.loads((real / "g.json").read_text())["growth"] == [2]


@pytest.mark.parametrize("json_path, plot_path", [("a.png", "a.png"), ("a.svg", "./a.svg"), ("sub/../a.pdf", "a.pdf")])
def test_one_file_for_json_and_plot_is_refused(json_path, plot_path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    code, _, err, seconds = invoke(_COMMANDS["nmpc"] + ["--json", json_path, "--plot", plot_path])
    assert_one_line_error(code, err, "name the same file")
    assert os.listdir(tmp_path) == ["sub"] and seconds < 2


def test_a_regular_file_under_dev_shm_is_fine():
    if not os.path.isdir("/dev/shm") or not os.access("/dev/shm", os.W_OK):
        pytest.skip("no writable /dev/shm")
    path = f"/dev/shm/verify-test-{os.getpid()}.json"
    try:
        code, _, err, _ = invoke(_COMMANDS["growth"] + ["--json", path])
        assert code == 0, err
        assert json.loads(open(path).read())["growth"] == [2]
    finally:
        if os.path.exists(path):
            os.unlink(path)


@pytest.mark.parametrize(
    "path, message", [("/dev/full", "not a regular file"), ("/sys/x.json", "/sys"), ("/proc/self/x.json", "/proc")]
)
def test_devices_and_kernel_folders_are_refused(path, message):
    code, _, err, _ = invoke(_COMMANDS["growth"] + ["--json", path])
    assert_one_line_error(code, err, message)


def test_an_interrupted_write_leaves_the_old_file_and_no_temporary_one(tmp_path):
    path = tmp_path / "r.json"
    path.write_text("old")
    with pytest.raises(KeyboardInterrupt):
        with replacing(str(path), "--json") as tmp:
            with open(tmp, "w") as handle:
                handle.write("half")
            raise KeyboardInterrupt
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["r.json"]


def test_a_failed_write_is_one_line_and_exit_2(monkeypatch, tmp_path):
    import errno

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "replace", full)
    code, _, err, _ = invoke(_COMMANDS["growth"] + ["--json", str(tmp_path / "g.json")])
    assert_one_line_error(code, err, "--json: cannot write")
    assert "No space left on device" in err and os.listdir(tmp_path) == []


def test_a_written_file_gets_the_usual_permissions(tmp_path):
    path = tmp_path / "g.json"
    assert invoke(_COMMANDS["growth"] + ["--json", str(path)])[0] == 0
    mask = os.umask(0)
    os.umask(mask)
    assert os.stat(path).st_mode & 0o777 == 0o666 & ~mask


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
def test_standard_output_on_a_full_disk_is_one_line_and_exit_2():
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            [sys.executable, "-m", "verify", "--list"], stdout=full, stderr=subprocess.PIPE, text=True, timeout=60
        )
    assert proc.returncode == 2 and proc.stderr == "error: cannot write the output: No space left on device\n"


# --------------------------------------------------------------------------- locales


@pytest.mark.parametrize(
    "argv",
    [
        ["chained", "--vars", "x1,x2,x3", "--field", "1,0,x2", "--field", "0,1,0", "--no-construct"],
        ["--n", "3", "--only", "D2,E1,A.16", "-v", "-q"],
    ],
)
def test_any_locale_gets_ascii_output_instead_of_a_crash(argv):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONIOENCODING", "LANG", "LC_CTYPE")}
    env.update(LC_ALL="C", PYTHONUTF8="0")
    code, out, err, _ = program(argv, env=env)
    assert code == 0, err
    out.decode("ascii")  # every byte ASCII
    assert "Traceback" not in err and "UnicodeEncodeError" not in err


def test_the_ascii_spelling_keeps_the_meaning():
    from verify.text import ascii_spelling

    assert (
        ascii_spelling("yes — derived flag ≤ 3, ‖x‖ ≥ 1e−3, θ₀ → φ², …")
        == "yes -- derived flag <= 3, ||x|| >= 1e-3, theta_0 -> phi^2, ..."
    )


# --------------------------------------------------------------------------- no silent acceptance


@pytest.mark.parametrize(
    "argv, message",
    [
        (["growth", "--vars", "x,y", "--field", "1e-400*x,1", "--field", "0,1"], "outside [1e-100"),
        (["growth", *_UNICYCLE, "--at", "theta=1e-400"], "outside [1e-100"),
        (["growth", *_UNICYCLE, "--at", "theta=1e400"], "not finite"),
        (["nmpc", "--sim", "1", "--x0", "1e-400,0,0,0,1"], "underflows"),
        (["nmpc", "--sim", "1", "--x0", "1e-320,0,0,0,1"], "underflows"),
        (["nmpc", "--sim", "1", "--umax", "1e-400"], "underflows"),
        (["nmpc", "--sim", "1", "--x0", "١,0,0,0,1"], "must be a number"),
        (["nmpc", "--sim", "1", "--steps", "١٢"], "must be an integer"),
        (["horizon", "--n", "3", "--budget", "1e-400"], "underflows"),
        (["--budget", "1e-400"], "underflows"),
        (["growth", *_UNICYCLE, "--at", ""], "--at: empty point"),
        (["growth", *_UNICYCLE, "--at", " "], "--at: empty point"),
        (["chained", *_UNICYCLE, "--at", ""], "--at: empty point"),
        (["horizon", *_UNICYCLE, "--at", ""], "--at: empty point"),
        (["growth", *_UNICYCLE, "--at", "theta=0,"], "expected name=value"),
        (["--only", ","], "--only: empty claim id"),
        (["--only", ""], "--only: empty claim id"),
        (["--only", "D2,"], "--only: empty claim id"),
        (["--list", "--budget", "0"], "--list prints the claim ids"),
        (["--list", "--only", "NOPE"], "it does not use --only"),
        (["--list", "--n", "7", "--seed", "3"], "it does not use --n, --seed"),
        (["--list", "-v"], "--verbose"),
        (["horizon", *_CAR, "--at", "phi=pi/2", "--nc-max", "2"], "undefined at the point"),
        (["growth", *_CAR, "--at", "phi=pi/2"], "undefined at the point"),
    ],
)
def test_nonsense_is_refused_in_one_line(argv, message):
    code, out, err, seconds = invoke(argv)
    assert_one_line_error(code, err, message)
    assert seconds < 5


def test_list_honours_json(tmp_path):
    code, out, err, _ = invoke(["--list", "--json", "-"])
    data = json.loads(out)
    from paper_checks.claim import REGISTRY

    assert code == 0 and [c["id"] for c in data["claims"]] == list(REGISTRY)
    assert all(set(c) == {"id", "statement"} for c in data["claims"])
    path = tmp_path / "l.json"
    code, out, _, _ = invoke(["--list", "--json", str(path), "-q"])
    assert code == 0 and out.split() == list(REGISTRY) and json.loads(path.read_text()) == data


# --------------------------------------------------------------------------- the Python API's doors


def test_a_driftless_system_never_runs_a_string(tmp_path):
    from liealg import DriftlessSystem

    x = sp.Symbol("x")
    sentinel = tmp_path / "ran"
    payload = f"__import__('os').system('touch {sentinel}')"
    for fields in ((["__import__('os').getpid()"],), ([payload],), (sp.Matrix([1]), [payload]), ([[payload]],)):
        with pytest.raises(TypeError, match=r"fields\[\d\]\[0\].* is a str: text is never parsed"):
            DriftlessSystem((x,), fields)
    with pytest.raises(TypeError, match="fields must be a sequence"):
        DriftlessSystem((x,), payload)
    with pytest.raises(TypeError, match="must be a number or a sympy expression"):
        DriftlessSystem((x,), ([object()],))
    with pytest.raises(TypeError, match="coords must be sympy Symbols"):
        DriftlessSystem(("x",), ([1],))
    assert not sentinel.exists()


def test_a_point_is_never_a_string(tmp_path):
    from liealg import filtration_at
    from liealg.models import car

    c = car()
    with pytest.raises(TypeError, match=r"point\[.*\] is a str"):
        filtration_at(c, {c.coords[0]: "__import__('os').getpid()"})


@pytest.mark.parametrize(
    "changes, error, message",
    [
        ({"Te": math.inf}, ValueError, "Te must be finite"),
        ({"Np": 10.5}, TypeError, "Np must be an integer"),
        ({"Nc": 2.5}, TypeError, "Nc must be an integer"),
        ({"max_iter": -1}, ValueError, "max_iter must be >= 1"),
        ({"tol": math.nan}, ValueError, "tol must be finite"),
        ({"Np": 10**9}, ValueError, "Np must be <= 10000"),
        ({"alpha": 1e308}, ValueError, "alpha"),
        ({"n": "5"}, TypeError, "n must be an integer, got str"),
        ({"seed": -1}, ValueError, "seed must be >= 0"),
        ({"multistart": 2.0}, TypeError, "multistart must be an integer"),
        ({"first_steering": "no"}, TypeError, "first_steering must be True or False"),
        ({"Te": "1"}, TypeError, "Te must be a real number"),
        ({"n": True}, TypeError, "n must be an integer, got bool"),
    ],
)
def test_nmpc_settings_check_their_arguments(changes, error, message):
    from liealg.nmpc import NMPCSettings

    with pytest.raises(error, match=message):
        NMPCSettings(**changes)


def test_simulate_refuses_a_nan_start_and_a_bad_step_count():
    from liealg.nmpc import paper_settings, simulate

    s = paper_settings(1)
    with pytest.raises(ValueError, match="x0 must be finite"):
        simulate(s, [math.nan, 0, 0, 0, 1], 2)
    for steps, error in ((-3, ValueError), (0, ValueError), (2.5, TypeError)):
        with pytest.raises(error, match="steps"):
            simulate(s, [0, 0, 0, 0, 1], steps)
    with pytest.raises(ValueError, match="y_ref"):
        simulate(s, [0, 0, 0, 0, 1], 2, y_ref=[0, 0])


def test_the_endpoint_map_checks_the_start():
    from liealg.chained.group import endpoint

    with pytest.raises(ValueError, match="x0 has 2 components but n = 3"):
        endpoint([0, 1], [1, 0], x0=[0, 0], n=3)
    with pytest.raises(ValueError, match="n >= 2"):
        endpoint([0, 1], [1, 0], x0=[0])
    with pytest.raises(TypeError, match="n must be an integer"):
        endpoint([0, 1], [1, 0], n=3.0)
    assert [int(c) for c in endpoint([0, 1], [1, 0], x0=[0, 0, 0], n=3)] == [1, 1, 1]


def test_horizon_table_and_the_filtration_check_their_arguments():
    from liealg import generic_filtration, horizon_table

    with pytest.raises(ValueError, match="nc_max must be >= 1"):
        horizon_table(3, nc_max=0)
    with pytest.raises(TypeError, match="n must be an integer"):
        horizon_table("3")
    with pytest.raises(TypeError, match="system must be a liealg.DriftlessSystem"):
        generic_filtration("x")
    with pytest.raises(ValueError, match="max_length must be >= 1"):
        from liealg.models import unicycle

        generic_filtration(unicycle(), max_length=0)


# --------------------------------------------------------------------------- property tests, per command

_HOSTILE_2 = _HOSTILE_NUMBERS + ["1e-400", "1e400", "١", ",", " ", "1e10", "-0", "+5", "1,2", "1;2", "x"]
# mostly budgets that let the command run (so that examples also run, not only get refused), some hostile
_TINY_BUDGETS = st.sampled_from(["2", "2", "2", "1.5", "1", "nan", "-1", "0", "1e-400", "inf", "1e-9"])
_QUICK = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _value(low, high, length=None):
    """Mostly plausible values in [low, high] (one, or ``length`` comma-separated), sometimes a hostile kind."""
    one = st.integers(low, high).map(str)
    plausible = one if length is None else st.lists(one, min_size=length, max_size=length).map(",".join)
    return st.one_of(
        plausible,
        plausible,
        plausible,
        plausible,
        st.sampled_from(_HOSTILE_2),
        st.lists(one, min_size=1, max_size=6).map(",".join),
    )


@_QUICK
@given(
    at=st.none() | st.sampled_from(["", "x1=0", "x1=1e-400", "x2=1/0", "x3=pi", "x1=0,x1=1", "q=1", "x1=٣"]),
    flags=st.one_of(
        st.just({}),
        st.just({"--transform": "x=x1,x2,x3", "--inputs": "v=u1,w=u2"}),
        st.dictionaries(
            st.sampled_from(["--seed", "--transform", "--inputs"]),
            st.sampled_from(["0", "-1", "x=x1,x2,x3", "v=u1,w=u2", "", "1e-400", "__import__('os')"]),
            max_size=2,
        ),
    ),
    budget=_TINY_BUDGETS,
    construct=st.booleans(),
)
def test_random_chained_arguments_keep_the_contract(at, flags, budget, construct):
    argv = ["chained", "--vars", "x1,x2,x3", "--field", "1,0,x2", "--field", "0,1,0", "--budget", budget]
    argv += [] if construct else ["--no-construct"]
    argv += ["--at", at] if at is not None else []
    for key, value in flags.items():
        argv += [key, value]
    _assert_contract(argv)


@_QUICK
@given(
    fields=st.sampled_from(
        [["1,0,x", "0,1,0"], ["1,0,x", "0,1,0"], ["cos(z),sin(z),0", "0,0,1"], ["1,0,0"], ["x,y", "0,1,0"]]
    ),
    at=st.none() | st.none() | st.sampled_from(["", "z=pi/2", "x=1e-400", "y=2", "z=1e400", "z=tan(pi/2)"]),
    targets=st.lists(
        st.sampled_from(["0,0,1", "1,1,1", "0,0,1", "", "1e-400,0,0", "0,0", "nan,0,0", "1e308,0,0"]), max_size=2
    ),
    nc_max=st.none() | st.sampled_from(["1", "2", "2", "0", "-1", "1e-400", "x", "400"]),
    budget=_TINY_BUDGETS,
)
def test_random_horizon_system_arguments_keep_the_contract(fields, at, targets, nc_max, budget):
    argv = ["horizon", "-q", "--vars", "x,y,z", "--budget", budget]
    for f in fields:
        argv += ["--field", f]
    argv += ["--at", at] if at is not None else []
    argv += [f"--target={t}" for t in targets]
    argv += ["--nc-max", nc_max] if nc_max is not None else []
    _assert_contract(argv)


@_QUICK
@given(
    options=st.fixed_dictionaries(
        {},
        optional={
            "--nc": _value(1, 3),
            "--np": _value(3, 6),
            "--alpha": _value(1, 6),
            "--umax": _value(1, 4, 2),
            "--xmax": _value(2, 4),
            "--steps": _value(1, 3),
            "--multistart": _value(0, 2),
            "--seed": _value(0, 9),
            "--x0": _value(-1, 1, 3),
            "--target": _value(-1, 1, 3),
        },
    ),
    budget=_TINY_BUDGETS,
)
def test_random_nmpc_model_arguments_keep_the_contract(options, budget):
    argv = ["nmpc", "--vars", "x,y,z", "--field", "1,0,y", "--field", "0,1,0", "--budget", budget]
    options.setdefault("--x0", "0,0,1")
    options.setdefault("--nc", "2")
    options.setdefault("--steps", "2")
    for key, value in options.items():
        argv += [key, value]
    _assert_contract(argv)


@_QUICK
@given(
    options=st.fixed_dictionaries(
        {},
        optional={
            "--nc": _value(1, 5),
            "--np": _value(5, 10),
            "--alpha": _value(1, 6),
            "--umax": _value(1, 4),
            "--xmax": _value(2, 4),
            "--steps": _value(1, 2),
            "--multistart": _value(0, 2),
            "--seed": _value(0, 9),
            "--x0": st.sampled_from(["0,0,0,0,1", "0,0,0,0,1;0,0,0,1,0", "1e308,0,0,0,0", "0,0,1", "1e-400,0,0,0,1"]),
            "--x0-random": _value(1, 2),
            "--x0-scale": _value(1, 2),
            "--x0-grid": st.sampled_from(
                ["x4=-1:1:2", "x4=-1:1:1000000000", "x1=0:1e308:2", "x4=0:1:2,x5=0:1:2", "x9=0:1:2", "x4=1:0:2"]
            ),
            "--n": _value(2, 5),
            "--reach": _value(1, 2),
            "--batch": _value(1, 2),
        },
    ),
    budget=st.sampled_from(["3", "3", "3", "nan", "0", "1e-400", "inf", "-2"]),
)  # 2 s of it: the warm-up estimate
def test_random_sweep_arguments_keep_the_contract(options, budget):
    argv = ["sweep", "--sim", "1", "--engine", "serial", "-q", "--budget", budget]
    options.setdefault("--steps", "1")
    for key, value in options.items():
        argv += [key, value]
    _assert_contract(argv)


@_QUICK
@given(
    kind=st.sampled_from(["link", "dangling", "dir", "dev", "same", "missing", "plain", "empty", "nul"]),
    command=st.sampled_from(["growth", "nmpc", "main"]),
)
def test_random_output_paths_keep_the_contract(kind, command, tmp_path_factory):
    folder = tmp_path_factory.mktemp("out")
    target = folder / "target.txt"
    target.write_text("keep")
    paths = {
        "link": str(folder / "l.json"),
        "dangling": str(folder / "d.json"),
        "dir": str(folder),
        "dev": "/dev/null",
        "same": str(folder / "s.svg"),
        "missing": str(folder / "no" / "x.json"),
        "plain": str(folder / "p.json"),
        "empty": "",
        "nul": "a\x00b",
    }
    (folder / "l.json").symlink_to(target)
    (folder / "d.json").symlink_to(folder / "nowhere.json")
    argv = _COMMANDS[command] + ["--json", paths[kind]]
    if kind == "same":
        argv = _COMMANDS["nmpc"] + ["--json", paths[kind], "--plot", paths[kind]]
    code = _assert_contract(argv)
    assert (code == 0) == (kind == "plain")
    assert target.read_text() == "keep" and not (folder / "nowhere.json").exists()


# Through the supervisor: the hard wall clock, in a fresh process, on a few hostile command lines.
@pytest.mark.parametrize(
    "argv, budget",
    [
        (["sweep", "--sim", "1", "--scheduler", "tcp://127.0.0.1:1", "--connect-timeout", "1e308", "--budget", "3"], 3),
        (["horizon", "--n", "3", "--budget", "1e10", "-q"], None),
    ],
)
def test_the_program_keeps_the_contract_within_its_budget(argv, budget):
    code, out, err, seconds = program(argv)
    assert code in (0, 2) and "Traceback" not in err, err
    if code == 2:
        assert err.count("\n") == 1 and err.startswith("error:"), err
    if budget is not None:
        assert code == 2 and seconds <= budget + 4.0, (err, seconds)
