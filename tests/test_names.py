"""No internal name can clash with a user's (issue 18, point 2).

The engine creates symbols of its own (inputs, times, sensitivities, ring generators, half-angle
tangents).  A user may call a coordinate anything the parser accepts, so these must be
:class:`sympy.Dummy` or otherwise disjoint from the user's names.  The check here is behavioural:

1. every own-system command (``growth``, ``horizon --vars``, ``nmpc --vars``, ``chained``) runs
   on small systems with neutral coordinate names (``a, b, c, d``) while ``sympy.Symbol.__new__``
   is instrumented (in this test only) to record the name of every plain ``Symbol`` created;
2. every recorded name that is not a user coordinate, and a fixed list of likely clashes, is then
   given to a coordinate of the same system (each name once to a coordinate the fields depend on,
   and others to the remaining coordinates), and the command must give the same numbers:
   growth vectors and dimensions, ranks and singular-value ratios of ``ds/du``, verdicts and
   witnesses, NMPC states and moves (and the replay by ``solve_ivp`` within 1e-9), the chained
   form's verdict and its transformation evaluated at a point.
"""

from __future__ import annotations

import json
import os
import re
import traceback

import pytest
import sympy as sp
from test_hostile import invoke  # the in-process runner of python -m verify

from verify.errors import UsageError
from verify.safe_expr import parse_expression, parse_vars

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: Names a user might well type that an engine could also use for itself (inputs, times, sensitivities,
#: ring generators, half-angle tangents, common subexpressions, names sympy or lambdify give a meaning).
LIKELY = (
    "u1",
    "u2",
    "u_1",
    "u_2",
    "u1_1",
    "u2_1",
    "u0",
    "s_0",
    "s_1",
    "t",
    "t_theta",
    "t_c",
    "t_0",
    "v",
    "w",
    "v1",
    "w1",
    "lambda_1",
    "tau",
    "x0",
    "x1",
    "z0_1",
    "h0",
    "c0",
    "I",
    "N",
    "S",
    "math",
)

#: The lead engineer's modules (chained form): their own names are made Dummy there (issue 18).
LEAD_FILES = {
    "liealg/lie/function_field.py",
    "liealg/lie/flags.py",
    "liealg/chained_form/equivalence.py",
    "liealg/chained_form/transform.py",
    "liealg/chained_form/feedback.py",
    "liealg/lie/charts.py",
}

#: The systems: coordinates, fields as templates over them, the coordinates the fields depend on
#: (every name is tried on one of those).
SYSTEMS = {
    # polynomial, triangular (exact flows)
    "poly5": (("a", "b", "c", "d", "e"), ("1,0,0,{c},0", "0,1,{a},{b},{d}"), (0, 1, 2, 3)),
    # trigonometric, triangular with closed forms (enclosed flows; a CasADi model)
    "trig6": (("a", "b", "c", "d", "e", "f"), ("cos({c}),sin({c}),0,0,{d},{e}", "0,0,1,{a},{b},0"), (0, 1, 2, 3, 4)),
    # not triangular (numerical flows)
    "cycle3": (("a", "b", "c"), ("cos({c}),sin({c}),0", "0,0,1+{a}**2"), (0, 2)),
    # the (2,5) chained form with a coupling (two fields, for chained)
    "chain5": (("a", "b", "c", "d", "e"), ("1,0,{b},{c},{d}", "0,1,0,0,{a}"), (0, 1, 2, 3)),
    # the unicycle (two fields, an angle): names go to a and b, the angle stays c, so that a name such as
    # t_c meets the half-angle tangent of c
    "unicycle": (("a", "b", "c"), ("cos({c}),sin({c}),0", "0,0,1"), (0, 1)),
}

#: A point given by position (exact), for ``--at`` and the evaluation of expressions.
POINT = ("1/3", "-1/2", "1/5", "2/7", "-3/4", "5/3")

#: Output keys that are timings (never compared).
TIMINGS = {"seconds", "solve_ms", "time"}


# --------------------------------------------------------------------------------------- machinery


def _argv(command: str, system: str, names: tuple, tmp: str) -> list:
    coords, templates, _ = SYSTEMS[system]
    values = dict(zip(coords, names))
    fields = [t.format(**values) for t in templates]
    argv = [command, "--vars", ",".join(names)]
    for f in fields:
        argv += ["--field", f]
    n = len(names)
    at = list(POINT[:n])
    angle = any("cos" in t for t in templates)  # then c (index 2) is an angle
    if angle:
        at[2] = "pi/2"  # exact in the half-angle chart
    if command == "growth":
        argv += ["-q", "--at", ",".join(f"{c}={v}" for c, v in zip(names, at))]
    elif command == "horizon":
        argv += ["-q", "--nc-max", "2" if system.startswith("poly") else "1"]  # every kind of flow, kept short
        if angle:
            argv += ["--at", f"{names[2]}={at[2]}"]
    elif command == "nmpc":
        argv += [
            "--x0",
            ",".join(["0", "0.5"] + ["0"] * (n - 2)),
            "--steps",
            "2",
            "--multistart",
            "2",
            "--nc",
            "2",
            "--np",
            "3",
        ]
    return argv + ["--json", tmp]


def _run(command: str, system: str, names: tuple, tmp_path) -> dict:
    path = str(tmp_path / f"{command}-{system}.json")
    if os.path.exists(path):
        os.remove(path)
    code, out, err, _ = invoke(_argv(command, system, names, path))
    assert code in (0, 1) and os.path.exists(path), (
        f"{command} on {system} with names {names}: exit {code}: {err.strip()[-300:]}"
    )
    with open(path) as fh:
        return json.load(fh)


def _renamer(mapping: dict):
    """Replace whole-word names in text, all at once (``mapping``: name -> neutral name)."""
    if not mapping:
        return lambda s: s
    pattern = re.compile(
        r"(?<![A-Za-z0-9_])(" + "|".join(map(re.escape, sorted(mapping, key=len, reverse=True))) + r")(?![A-Za-z0-9_])"
    )
    return lambda s: pattern.sub(lambda m: mapping[m.group(1)], s)


#: Output keys whose dictionaries are keyed by the user's names.
BY_NAME = {"point", "max_abs_x_by_state"}


def _normal(value, rename, by_name=False):
    """The JSON with timings dropped and the keys that are the user's names written back as the neutral ones."""
    if isinstance(value, dict):
        return {
            (rename(k) if by_name else k): _normal(v, rename, k in BY_NAME)
            for k, v in value.items()
            if k not in TIMINGS
        }
    if isinstance(value, list):
        return [_normal(v, rename) for v in value]
    return value


def _same(a, b, names, path="", rtol=1e-9, atol=1e-12):
    """Equal structure; floats equal to ``rtol``/``atol`` (sums may run in another term order with other
    names); strings equal once the names are written back one way or the other (``names``: the two
    renamers), which tells a name from the same letters in prose (``"an r x r minor"``)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), f"{path}: keys {sorted(a)} != {sorted(b)}"
        for k in a:
            _same(a[k], b[k], names, f"{path}.{k}", rtol, atol)
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{path}: {a} != {b}"
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, names, f"{path}[{i}]", rtol, atol)
    elif isinstance(a, float) or isinstance(b, float):
        assert isinstance(b, (int, float)) and abs(a - b) <= atol + rtol * max(abs(a), abs(b)), f"{path}: {a} != {b}"
    elif isinstance(a, str) and isinstance(b, str):
        back, forth = names
        a, b = _untimed(a), _untimed(b)  # a search's record says how long it took
        assert _untimed(back(b)) == a or _untimed(forth(a)) == b, f"{path}: {a!r} != {b!r}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def _untimed(text: str) -> str:
    """``text`` with its durations (``0.077 s``, ``12 ms``) blanked."""
    import re

    return re.sub(r"\d+(\.\d+)?(e[-+]?\d+)? m?s\b", "<time>", text)


def _valid(name: str) -> bool:
    try:
        parse_vars(name)
    except UsageError:
        return False
    return True


#: The package code of this checkout (not a virtual environment inside it, as README suggests: `.venv/`).
PACKAGE_DIRS = tuple(os.path.join(ROOT, name) + os.sep for name in ("liealg", "paper_checks", "verify"))


class _Recorder:
    """Records the name and the creating repository line of every plain ``sympy.Symbol`` made."""

    def __init__(self):
        self.sites: dict = {}

    def __call__(self, original):
        def new(cls, name, **assumptions):
            if cls is sp.Symbol and name not in self.sites:
                frames = [f for f in traceback.extract_stack()[:-1] if f.filename.startswith(PACKAGE_DIRS)]
                where = frames[-1] if frames else None
                self.sites[name] = (os.path.relpath(where.filename, ROOT), where.lineno) if where else ("?", 0)
            return original(cls, name, **assumptions)

        return staticmethod(new)


#: (command, system) pairs run: every own-system command on systems of each kind of flow it has.
RUNS = [
    ("growth", "poly5"),
    ("growth", "trig6"),
    ("growth", "cycle3"),
    ("horizon", "poly5"),
    ("horizon", "trig6"),
    ("horizon", "cycle3"),
    ("nmpc", "poly5"),
    ("nmpc", "trig6"),
    ("chained", "chain5"),
    ("chained", "unicycle"),
]


@pytest.fixture(scope="module")
def neutral(tmp_path_factory):
    """The neutral runs, recorded: ``(results, names)`` with every name to try and its creation site."""
    tmp = tmp_path_factory.mktemp("neutral")
    import sympy.physics.units  # noqa: F401 -- sympy makes its unit symbols on this import, which simplify may trigger

    recorder = _Recorder()
    results = {}
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sp.Symbol, "__new__", recorder(sp.Symbol.__new__))
        for command, system in RUNS:
            results[command, system] = _run(command, system, SYSTEMS[system][0], tmp)
    return results, recorder.sites


def _candidates(sites) -> list:
    neutral_names = {c for coords, _, _ in SYSTEMS.values() for c in coords}
    return sorted({n for n in set(sites) | set(LIKELY) if n not in neutral_names and _valid(n)})


def _renamings(system: str, names: list):
    """Coordinate names for each run: every name once on a coordinate the fields depend on."""
    coords, _, used = SYSTEMS[system]
    others = [i for i in range(len(coords)) if i not in used]
    k = len(used)
    for j in range(0, len(names), k):
        chunk = names[j : j + k]
        chosen = list(coords)
        for i, name in zip(used, chunk):
            chosen[i] = name
        spare = [n for n in reversed(names) if n not in chunk]
        for i, name in zip(others, spare):
            chosen[i] = name
        yield tuple(chosen)


# --------------------------------------------------------------------------------------- the tests


def test_the_recorder_sees_every_symbol_the_engine_makes(neutral):
    results, sites = neutral
    # the user's coordinates are plain Symbols made by the parser: the recorder sees them, where they are made
    assert sites["a"][0] == os.path.join("verify", "safe_expr.py")
    assert all(key in results for key in RUNS)


def test_no_engine_module_outside_the_chained_form_makes_a_plain_symbol(neutral):
    # the library's models (liealg/models.py) are user-facing coordinates; the parser makes the user's
    _, sites = neutral
    allowed = {os.path.join("verify", "safe_expr.py"), os.path.join("liealg", "models.py")} | LEAD_FILES
    # sympy's count_ops (inside simplify) names operations with Symbols of its own: markers, never in an expression
    markers = {"ADD", "SUB", "MUL", "DIV", "NEG", "POW", "EXP", "SIN", "COS", "TAN", "LOG", "ATAN", "ABS"}
    made = {name: site for name, site in sites.items() if site[0] not in allowed and name not in markers}
    assert not made, f"plain Symbols made by the engine (use sympy.Dummy): {made}"


def _check_renamed(command, system, neutral, tmp_path, names):
    results, _ = neutral
    coords = SYSTEMS[system][0]
    numbers = _chained_numbers if command == "chained" else (lambda data, names: data)
    base = _normal(numbers(results[command, system], coords), lambda s: s)
    loose = command == "nmpc"  # an optimiser's iterates: sums in another term order differ in the last bits
    for chosen in _renamings(system, names):
        got = _run(command, system, chosen, tmp_path)
        if command == "nmpc":  # the states are the flow of the moves (an independent integrator)
            assert got["replay"]["max_abs_difference"] <= 1e-9, (chosen, got["replay"])
        back = _renamer({c: n for c, n in zip(chosen, coords) if c != n})
        forth = _renamer({n: c for c, n in zip(chosen, coords) if c != n})
        _same(
            base,
            _normal(numbers(got, chosen), back),
            (back, forth),
            path=f"{command} {system} {chosen}",
            atol=1e-7 if loose else 1e-12,
            rtol=1e-7 if loose else 1e-9,
        )


@pytest.mark.parametrize("command, system", [r for r in RUNS if r[0] != "chained"])
def test_a_coordinate_named_like_an_internal_symbol_gives_the_same_numbers(command, system, neutral, tmp_path):
    _check_renamed(command, system, neutral, tmp_path, _candidates(neutral[1]))


def _chained_numbers(data: dict, names: tuple) -> dict:
    """The chained form's verdicts, and its transformation as numbers at :data:`POINT` (u = (1/3, 2/7))."""
    coords = parse_vars(",".join(names))
    t = data["transform"]
    u1, u2 = sp.symbols(" ".join(t["input_symbols"]) if t else "u1 u2", real=True)
    at = {c: sp.Rational(v) for c, v in zip(coords, POINT)}
    at.update({u1: sp.Rational(1, 3), u2: sp.Rational(2, 7)})

    def value(text):
        # the output is the engine's own sympy text of expressions in the user's names and the inputs
        return float(sp.N(parse_expression(text, tuple(coords) + (u1, u2)).subs(at), 30))

    out = {
        "convertible": data["convertible"],
        "holds": [c["holds"] for c in data["conditions"]],
        "singular": sorted(data["singular"]),
        "transform": None,
    }
    if t is not None:
        out["transform"] = {
            "exact": t["exact"],
            "coordinates": [value(e) for e in t["coordinates"]],
            "inputs": [value(t["inputs"]["v"]), value(t["inputs"]["w"])],
            "det_jacobian": value(t["det_jacobian"]),
            "det_feedback": value(t["det_feedback"]),
        }
    return out


#: The chained form's input names: a coordinate so named makes the inputs u_1, u_2 (input_symbols).
CHAINED_PENDING = ("u1", "u2")


def test_the_chained_form_gives_the_same_numbers_with_internal_names(neutral, tmp_path):
    names = [n for n in _candidates(neutral[1]) if n not in CHAINED_PENDING]
    _check_renamed("chained", "chain5", neutral, tmp_path, names)


def test_the_chained_form_of_an_angle_system_gives_the_same_numbers_with_chart_names(neutral, tmp_path):
    # the half-angle chart's own names (t_<angle>, t_0, ...) beside the angle c
    names = [n for n in _candidates(neutral[1]) if n.startswith("t") and n not in CHAINED_PENDING]
    assert "t_c" in names
    _check_renamed("chained", "unicycle", neutral, tmp_path, names)


def test_the_chained_form_gives_the_same_numbers_with_its_input_names(neutral, tmp_path):
    _check_renamed("chained", "unicycle", neutral, tmp_path, list(CHAINED_PENDING))


def test_the_nmpc_replay_of_a_state_named_u_1_is_the_model(tmp_path):
    # the case of the issue: a state named u_1 was the input u_1 of the replay (states 1.05 apart)
    path = str(tmp_path / "u1.json")
    code, out, err, _ = invoke(
        [
            "nmpc",
            "--vars",
            "x,y,u_1",
            "--field",
            "cos(u_1),sin(u_1),0",
            "--field",
            "0,0,1",
            "--x0",
            "0,0.5,0",
            "--steps",
            "2",
            "--multistart",
            "2",
            "--json",
            path,
        ]
    )
    assert code == 0, err
    with open(path) as fh:
        assert json.load(fh)["replay"]["max_abs_difference"] <= 1e-9
