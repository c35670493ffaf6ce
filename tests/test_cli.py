"""The command line: the main run's table and JSON, the growth tool, and every bad-input path."""

import json
import subprocess
import sys

import pytest

from verify.cli import main


def run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_main_run_writes_the_json_keys(tmp_path, capsys):
    path = tmp_path / "r.json"
    code, out, _ = run(["--n", "4", "--only", "D2,E1", "--json", str(path), "-q"], capsys)
    assert code == 0
    data = json.loads(path.read_text())
    assert data["n"] == 4 and data["seed"] == 0
    keys = {"id", "ref", "statement", "reading", "status", "correction", "method", "sizes", "evidence", "seconds"}
    assert [c["id"] for c in data["claims"]] == ["D2", "E1"]
    assert all(keys <= set(c) for c in data["claims"])
    assert "2 claims for n = 4" in out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--n", "1"], "--n must be >= 2"),
        (["--n", "five"], "--n must be an integer"),
        (["--n", "2.5"], "--n must be an integer"),
        (["--only", "NOPE"], "unknown claim id"),
        (["frobnicate"], "unknown command"),
        (
            ["growth", "--vars", "x,y,theta", "--field", "cos(theta),sin(theta)", "--field", "0,0,1"],
            "2 component(s) but --vars names 3",
        ),
        (["growth", "--vars", "x,y", "--field", "1,(x", "--field", "0,1"], "cannot parse"),
        (["growth", "--vars", "x,y", "--field", "1,z", "--field", "0,1"], "unknown symbol 'z'"),
        (["growth", "--vars", "x,y", "--field", "1,foo(x)", "--field", "0,1"], "foo"),
        (
            ["growth", "--vars", "x,y", "--field", "1,x", "--field", "0,1", "--at", "q=1"],
            "'q' is not one of the variables",
        ),
        (
            ["growth", "--vars", "x,y,phi", "--field", "1,0,tan(phi)", "--field", "0,0,1", "--at", "phi=pi/2"],
            "undefined at the point",
        ),
        (["growth", "--vars", "x,x", "--field", "1,0", "--field", "0,1"], "repeated variable"),
        (["growth", "--vars", "x,y", "--field", "1,0"], None),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv, message, capsys):
    code, _, err = run(argv, capsys)
    if message is None:  # a single field is fine: rank condition fails, exit 0
        assert code == 0
        return
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and message in lines[0]
    assert "Traceback" not in err


def test_growth_of_the_unicycle_generic_and_at_a_point(tmp_path, capsys):
    path = tmp_path / "g.json"
    base = ["growth", "--vars", "x,y,theta", "--field", "cos(theta),sin(theta),0", "--field", "0,0,1"]
    code, out, _ = run(base + ["--json", str(path)], capsys)
    data = json.loads(path.read_text())
    assert code == 0 and data["growth"] == [2, 3] and data["degree"] == 2 and data["larc"] is True
    assert data["point"] == "generic"
    code, out, _ = run(base + ["--at", "theta=0", "--json", str(path)], capsys)
    data = json.loads(path.read_text())
    # a coordinate left out of --at is 0 (issue 18.7), and the JSON gives every coordinate
    assert data["point"] == {"x": "0", "y": "0", "theta": "0"} and data["growth"] == [2, 3] and data["regular"] is True


def test_growth_reports_a_failing_rank_condition(tmp_path, capsys):
    path = tmp_path / "g.json"
    code, _, _ = run(["growth", "--vars", "x,y,z", "--field", "1,0,0", "--field", "0,1,0", "--json", str(path)], capsys)
    data = json.loads(path.read_text())
    assert code == 0 and data["larc"] is False and data["degree"] is None and data["growth"] == [2]


def test_growth_of_the_two_trailer_system_at_the_perpendicular_configuration(tmp_path, capsys):
    path = tmp_path / "g.json"
    argv = [
        "growth",
        "--vars",
        "x,y,a,b,c",
        "--field",
        "cos(a),sin(a),0,sin(a-b),cos(a-b)*sin(b-c)",
        "--field",
        "0,0,1,0,0",
        "--at",
        "x=0,y=0,a=0,b=pi/2,c=pi",
        "--json",
        str(path),
    ]
    code, out, _ = run(argv, capsys)
    data = json.loads(path.read_text())
    assert code == 0 and data["dims"] == [2, 3, 4, 4, 5] and data["degree"] == 5 and data["regular"] is False


def test_python_dash_m_verify_runs_as_a_program():
    proc = subprocess.run([sys.executable, "-m", "verify", "--n", "0"], capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr


def test_a_claim_that_says_nothing_at_this_n_is_skipped_not_unresolved(tmp_path, capsys):
    path = tmp_path / "r.json"
    code, out, _ = run(["--n", "3", "--only", "D2,A.31", "-q", "--json", str(path)], capsys)
    data = json.loads(path.read_text())
    assert code == 0
    assert [c["id"] for c in data["claims"]] == ["D2"]
    assert [s["id"] for s in data["skipped"]] == ["A.31"]
    assert "not applicable for n = 3: A.31" in out
