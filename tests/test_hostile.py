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
from hypothesis import HealthCheck, given, settings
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
        f"exec(\"{touch}\")",
        f"eval(\"{touch}\")",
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


@pytest.mark.parametrize("names", ["__class__,y", "x.y,z", "sin,y", "ｘ,y", "lambda,y", "x,,y", "", "x,x", "_a,b",
                                   ",".join(f"v{k}" for k in range(41))])
def test_a_hostile_variable_list_is_refused(names):
    code, _, err, _ = invoke(["growth", "--vars", names, "--field", "1,0", "--field", "0,1"])
    assert_one_line_error(code, err)


def test_the_safe_parser_builds_the_expected_expressions():
    x, y, theta = parse_vars("x,y,theta")
    v = (x, y, theta)
    assert parse_expression("cos(theta)**2 + 0.5*x", v) == sp.cos(theta) ** 2 + x / 2
    assert parse_expression("x**(1/2) - 2**x + -x**-2", v) == sp.sqrt(x) - 2 ** x - x ** -2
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
    x, = parse_vars("x")
    assert parse_expression("sin(x)**2 + 3/4", (x,)) == sp.sin(x) ** 2 + sp.Rational(3, 4)


# --------------------------------------------------------------------------- output paths

_COMMANDS = {
    "main": ["--n", "3", "--only", "D2", "-q"],
    "growth": ["growth", "--vars", "x,y", "--field", "1,0", "--field", "0,x"],
    "horizon": ["horizon", "--n", "3", "-q"],
    "nmpc": ["nmpc", "--sim", "1", "--steps", "2"],
}


@pytest.mark.parametrize("command", _COMMANDS)
@pytest.mark.parametrize("path, message", [
    ("/nonexistent-folder/x.json", "does not exist"),
    ("DIR", "is a directory"),
    ("DIR/", "is a directory"),
    ("/proc/x.json", "/proc"),
    ("", "empty path"),
    ("/dev/null", "/dev"),
])
def test_a_bad_json_path_is_one_line_before_any_work(command, path, message, tmp_path):
    path = path.replace("DIR", str(tmp_path))
    code, out, err, seconds = invoke(_COMMANDS[command] + ["--json", path])
    assert_one_line_error(code, err, message)
    assert out == "" and seconds < 2.0


@pytest.mark.parametrize("path, message", [
    ("/nonexistent-folder/a.png", "does not exist"),
    ("DIR", "is a directory"),
    ("DIR/fig", "unknown figure suffix"),
    ("DIR/fig.bmp", "unknown figure suffix"),
    ("DIR/fig.png/", "is a directory"),
    ("-", "standard output"),
    ("", "empty path"),
])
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

@pytest.mark.parametrize("argv, message", [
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
    (["growth", "--vars", "x,y", "--field", "1,0", "--field", "0,y*x**1000000", "--at", "x=1,y=0"], "exponent 1000000"),
    (["growth", "--vars", "x,y", "--field", "1,0", "--field", "0,x", "--max-length", "100000"], "--max-length must be <="),
])
def test_a_long_computation_is_refused_up_front(argv, message):
    code, out, err, seconds = invoke(argv)
    assert_one_line_error(code, err, message)
    assert seconds < 5.0


def test_growth_of_a_six_variable_tangent_product_is_stopped_at_its_budget():
    tangents = "tan(a)*tan(b)*tan(c)*tan(d)*tan(e)*tan(f)"
    argv = ["growth", "--vars", "a,b,c,d,e,f", "-q", "--budget", "2",
            "--field", f"{tangents},tan(b)*tan(c),tan(c)*tan(d),tan(d)*tan(e),tan(e)*tan(f),tan(f)*tan(a)",
            "--field", "0,0,0,0,0,1"]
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
    total = lambda n, nc=None: sum(plan(Context(n=n, nc_max=nc, budget=1e12), ids, budget=1e12).values())
    assert total(5) < total(9) < total(20)
    assert total(3, 10) < total(3, 16)

def test_n2_with_nc_max_4_skips_the_appendix_identities_that_need_n_at_least_3():
    code, out, err, _ = invoke(["--n", "2", "--nc-max", "4", "-q", "--only", "A.24,A.25,A.27,A.32,A.31"])
    assert code == 0, out
    assert "not applicable for n = 2: A.24, A.25, A.27, A.32" in out
    assert "max() arg" not in out


# --------------------------------------------------------------------------- numbers

@pytest.mark.parametrize("extra, message", [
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
])
def test_a_bad_number_for_nmpc_is_one_line(extra, message):
    code, out, err, _ = invoke(["nmpc", "--sim", "1", "--steps", "2"] + extra)
    assert_one_line_error(code, err, message)


# --------------------------------------------------------------------------- property tests

_HOSTILE_NUMBERS = ["nan", "inf", "-inf", "1e308", "-1", "0", "1e-320", "abc", "", "1_0", "9" * 50, "0x10", "2.5"]


def _number_text(low, high):
    return st.one_of(st.integers(low, high).map(str), st.sampled_from(_HOSTILE_NUMBERS))


def _assert_contract(argv, budget_slack=4.0):
    code, out, err, seconds = invoke(argv)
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

_TOKENS = ["x", "y", "1", "2", "0.5", "+", "-", "*", "/", "**", "(", ")", "sin(", "cos(", "tan(", "exp(", "sqrt(",
           "pi", "E", ",", ".", "__class__", "[0]", "'a'", "lambda:", "ｓ", "9**9", "64", "65", "=", " "]


@_PROPERTY
@given(fields=st.lists(st.lists(st.sampled_from(_TOKENS), max_size=12).map("".join), min_size=1, max_size=3),
       at=st.none() | st.lists(st.sampled_from(_TOKENS), max_size=6).map(lambda t: "x=" + "".join(t)),
       budget=st.sampled_from(["2", "nan", "-1", "0.5"]))
def test_random_growth_arguments_keep_the_contract(fields, at, budget):
    argv = ["growth", "--vars", "x,y", "-q", "--budget", budget]
    for f in fields:
        argv += ["--field", f]
    if at is not None:
        argv += ["--at", at]
    _assert_contract(argv)


@_PROPERTY
@given(sim=st.sampled_from(["1", "2", "3", "4", "5", "x"]),
       options=st.dictionaries(
           st.sampled_from(["--nc", "--np", "--alpha", "--umax", "--xmax", "--steps", "--multistart", "--seed",
                            "--finish", "--x0", "--n"]),
           st.one_of(_number_text(-3, 12), st.lists(_number_text(-5, 5), min_size=1, max_size=6).map(",".join)),
           max_size=4),
       budget=st.sampled_from(["3", "nan", "0.01"]))
def test_random_nmpc_arguments_keep_the_contract(sim, options, budget):
    argv = ["nmpc", "--sim", sim, "--budget", budget]
    options.setdefault("--steps", "2")
    for key, value in options.items():
        argv += [key, value]
    _assert_contract(argv)


@_PROPERTY
@given(n=_number_text(-1, 6), nc_max=st.none() | _number_text(-1, 9), budget=st.sampled_from(["3", "nan", "1e-6", "inf"]))
def test_random_horizon_arguments_keep_the_contract(n, nc_max, budget):
    argv = ["horizon", "-q", "--n", n, "--budget", budget]
    if nc_max is not None:
        argv += ["--nc-max", nc_max]
    _assert_contract(argv)


@_PROPERTY
@given(n=_number_text(-1, 40), nc_max=st.none() | _number_text(0, 40),
       only=st.sampled_from(["D2", "A.16", "A.17,A.18", "P1-sufficient", "NOPE", "A.24,A.25", ""]),
       budget=st.sampled_from(["3", "nan", "0", "1e-9", "-inf"]), seed=_number_text(-2, 2 ** 64))
def test_random_main_run_arguments_keep_the_contract(n, nc_max, only, budget, seed):
    argv = ["-q", "--n", n, "--only", only, "--budget", budget, "--seed", seed]
    if nc_max is not None:
        argv += ["--nc-max", nc_max]
    _assert_contract(argv)


# --------------------------------------------------------------------------- end to end

@pytest.mark.parametrize("argv", [
    ["growth", "--vars", "x,y", "--field",
     "1+0*sin.eval.__func__.__globals__['__builtins__']['__import__']('os').system('touch SENTINEL'),0",
     "--field", "0,1"],
    ["--n", "20"],
    ["nmpc", "--sim", "1", "--x0", "nan,0,0,0,0"],
])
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
    assert code == 1 and claim["status"] == "unresolved" and "the run's budget of 1 s ran out" in claim["evidence"]["summary"]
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
            lambda t: f"({t[0]}{t[1]}{t[2]}" + ("]" if t[1] == "[" else "") + ")"),
        st.tuples(st.sampled_from(["sin", "exp", "tan", "sqrt", "log", "getattr", "lambda:", "-"]), inner).map(
            lambda t: f"{t[0]}({t[1]})"),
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
