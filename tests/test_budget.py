"""Budgets: every check whose cost grows with n estimates it up front and refuses work over the budget."""

from __future__ import annotations

import time

import pytest

import paper_checks
from paper_checks.claim import ESTIMATES, Context, TooLarge, plan

LONG_CHECKS = sorted(ESTIMATES)


def test_every_long_check_has_an_estimate():
    expected = {"D2", "P1-necessary", "P1-sufficient"} | {c for c in paper_checks.REGISTRY if c.startswith("A.")}
    expected |= {"P-closed-form", "detE-factored", "detF-factored"}
    assert expected <= set(ESTIMATES)


@pytest.mark.parametrize("claim_id", LONG_CHECKS)
def test_a_tiny_budget_refuses_the_check_before_any_work(claim_id):
    ctx = Context(n=12, budget=1e-3)
    start = time.perf_counter()
    claim = paper_checks.run_check(claim_id, ctx)
    assert time.perf_counter() - start < 2.0
    assert claim.status == "unresolved"
    assert claim.evidence["summary"].startswith("refused: ") and "budget" in claim.evidence["summary"]
    assert claim.evidence["refused_for_budget"] is True


@pytest.mark.parametrize("claim_id", LONG_CHECKS)
def test_estimates_grow_with_n(claim_id):
    est = [ESTIMATES[claim_id](Context(n=n)) for n in (6, 12, 20)]
    assert 0 < est[0] <= est[1] <= est[2]


def test_the_run_plan_fits_n_12_and_refuses_n_20():
    ids = list(paper_checks.REGISTRY)
    assert sum(plan(Context(n=12), ids).values()) < Context(n=12).budget
    with pytest.raises(TooLarge, match="over the budget"):
        plan(Context(n=20), ids)


def test_main_run_refuses_n_20_up_front_in_one_line(capsys):
    from verify.cli import main

    start = time.perf_counter()
    assert main(["--n", "20", "-q"]) == 2
    assert time.perf_counter() - start < 30
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "over the budget" in err


def test_horizon_estimate_admits_n_16_and_refuses_huge_n():
    from liealg.chained.reachability import estimate_seconds

    assert estimate_seconds(16) < 60
    assert estimate_seconds(40) > 120


# --------------------------------------------------------------------------- one wall clock per command (issue 18.1)

import json
import os
import signal
import subprocess
import sys
import textwrap

import verify.budget as budget
from verify.budget import TIMER_CAP, BudgetExceeded, Deadline

#: Seconds allowed past a budget: the supervisor's grace (1 s + 2%), the interpreter's start and exit on a
#: loaded 2-core machine.
MARGIN = 4.0

THREE_TRAILERS = [
    "--vars",
    "x,y,theta0,theta1,theta2,theta3",
    "--field",
    "cos(theta0),sin(theta0),0,sin(theta0-theta1),cos(theta0-theta1)*sin(theta1-theta2),"
    "cos(theta0-theta1)*cos(theta1-theta2)*sin(theta2-theta3)",
    "--field",
    "0,0,1,0,0,0",
]


def verify_program(argv, timeout=60, env=None):
    """``python -m verify ARGV`` in a fresh process: (exit code, stdout, stderr, wall seconds)."""
    start = time.monotonic()
    proc = subprocess.run(
        [sys.executable, "-m", "verify", *argv], capture_output=True, text=True, timeout=timeout, env=env
    )
    return proc.returncode, proc.stdout, proc.stderr, time.monotonic() - start


def assert_stopped(code, err, seconds, budget_seconds, what):
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {what}: stopped after "), err
    assert f"over the budget of {budget_seconds:.1f} s (raise it with --budget)" in lines[0]
    assert seconds <= budget_seconds + MARGIN, seconds


def test_a_deadline_accepts_any_finite_budget_and_caps_the_os_timer():
    before = signal.getsignal(signal.SIGALRM)
    with Deadline(1e10, "huge"):
        armed = signal.getitimer(signal.ITIMER_REAL)[0]
        assert 0 < armed <= TIMER_CAP
    assert signal.getitimer(signal.ITIMER_REAL)[0] == 0  # disarmed on exit
    assert signal.getsignal(signal.SIGALRM) == before and not budget._STACK


def test_nested_deadlines_stop_at_the_earliest_and_report_it():
    outer = Deadline(0.3, "outer")
    inner = Deadline(60, "inner")
    start = time.monotonic()
    with pytest.raises(BudgetExceeded, match="outer: stopped after"):
        with outer, inner:
            while True:
                sum(range(1000))
    assert time.monotonic() - start < 3
    assert inner.expired and inner.stopped_by is outer and inner.message().startswith("outer: stopped after")


def test_an_inner_deadline_gives_the_timer_back_to_the_outer_one():
    outer = Deadline(0.6, "outer")
    with pytest.raises(BudgetExceeded, match="outer"):
        with outer:
            with Deadline(30, "inner"):
                pass
            while True:
                sum(range(1000))
    assert outer.expired


def test_a_deadline_counts_from_the_start_it_is_given():
    with pytest.raises(BudgetExceeded):
        with Deadline(0.5, "late", start=time.monotonic() - 0.45):
            time.sleep(2)


def test_cleanup_is_not_interrupted_by_an_expired_deadline():
    done = []
    with pytest.raises(BudgetExceeded):
        with Deadline(0.1, "x"):
            try:
                time.sleep(1)
            finally:
                with budget.cleanup():
                    time.sleep(0.6)  # several 0.25 s re-alarms pass here without a stop
                    done.append(True)
    assert done == [True]


@pytest.mark.parametrize(
    "argv",
    [
        ["horizon", "--n", "3", "-q"],
        ["nmpc", "--sim", "1", "--steps", "2"],
        ["--n", "3", "--only", "D2", "-q"],
        ["growth", "--vars", "x,y", "--field", "1,0", "--field", "0,x"],
        ["chained", "--vars", "x1,x2,x3", "--field", "1,0,x2", "--field", "0,1,0", "--no-construct"],
        ["sweep", "--sim", "1", "--steps", "1", "--multistart", "0", "--engine", "serial", "-q"],
    ],
)
def test_a_budget_of_1e10_seconds_runs(argv, capsys):
    from verify.cli import main

    assert main(argv + ["--budget", "1e10"]) == 0
    assert "error" not in capsys.readouterr().err


# Each own-system command stops at its budget, whatever it is doing, with one line and exit 2 (a fresh
# `python -m verify`: the clock counts from the start of the process).


def test_growth_stops_at_its_budget():
    tangents = "tan(a)*tan(b)*tan(c)*tan(d)*tan(e)*tan(f)"
    code, out, err, seconds = verify_program(
        [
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
    )
    assert_stopped(code, err, seconds, 2, "growth")


def test_chained_of_three_trailers_stops_at_its_budget():
    code, out, err, seconds = verify_program(["chained", *THREE_TRAILERS, "--budget", "2"])
    assert_stopped(code, err, seconds, 2, "chained")


def _in_process(argv, capsys):
    """``verify.cli.main`` in this process (its soft wall clock), timed: ``(code, stderr, seconds)``."""
    from verify.cli import main

    start = time.monotonic()
    code = main(argv)
    return code, capsys.readouterr().err, time.monotonic() - start


def test_horizon_of_your_system_stops_at_its_budget_inside_a_witness_search(monkeypatch, capsys):
    # every flow evaluation of the search made slow (0.2 s): the searches alone outlast the budget by far
    import liealg.profile.casadi_flow as pf

    slow = pf.CasadiFlow.evaluate

    def evaluate(self, U):
        time.sleep(0.2)
        return slow(self, U)

    monkeypatch.setattr(pf.CasadiFlow, "evaluate", evaluate)
    targets = [f"--target={t}" for t in ("5,5,5", "3,-2,7", "9,1,1", "1,9,-9")]
    code, err, seconds = _in_process(
        [
            "horizon",
            "--vars",
            "x,y,z",
            "--field",
            "1+z**2,0,y",
            "--field",
            "0,1,x",
            "--nc-max",
            "1",
            "--budget",
            "6",
            "-q",
            *targets,
        ],
        capsys,
    )
    assert_stopped(code, err, seconds, 6, "horizon")


def test_nmpc_on_your_model_counts_the_model_construction_in_its_budget(monkeypatch, capsys):
    # a model whose construction takes 30 s: the budget of 3 s, counted from the start, stops it there
    import liealg.flows.field_model as fm

    build = fm.FieldModel.__init__

    def slow_init(self, *args, **kwargs):
        time.sleep(30)
        build(self, *args, **kwargs)

    monkeypatch.setattr(fm.FieldModel, "__init__", slow_init)
    code, err, seconds = _in_process(
        [
            "nmpc",
            "--vars",
            "x,y,theta",
            "--field",
            "cos(theta),sin(theta),0",
            "--field",
            "0,0,1",
            "--x0",
            "0,0.5,0",
            "--steps",
            "1",
            "--budget",
            "3",
        ],
        capsys,
    )
    assert_stopped(code, err, seconds, 3, "nmpc")


def test_the_main_run_ends_at_its_budget(tmp_path, monkeypatch, capsys):
    # a check made to run for 30 s under a budget of 3: it is stopped when the budget ends and reported
    # unresolved (exit 1), the check after it not started; the run ends within the budget
    import paper_checks.claim as claim_module

    run = claim_module.REGISTRY["S4"]

    def slow(ctx, _run=run):
        time.sleep(30)
        return _run(ctx)

    slow.__doc__, slow.ref = run.__doc__, getattr(run, "ref", "")
    monkeypatch.setitem(claim_module.REGISTRY, "S4", slow)
    path = tmp_path / "r.json"
    code, err, seconds = _in_process(["--only", "D2,S4,R4", "--budget", "3", "-q", "--json", str(path)], capsys)
    claims = {c["id"]: c for c in json.loads(path.read_text())["claims"]}
    assert code == 1 and seconds <= 3 + MARGIN, err
    assert claims["D2"]["status"] != "unresolved" and claims["S4"]["status"] == "unresolved"
    assert "ran out" in claims["S4"]["evidence"]["summary"] and claims["R4"]["status"] == "unresolved"


def test_a_sweep_waiting_for_a_scheduler_that_never_answers_stops_at_its_budget():
    import socket

    pytest.importorskip("distributed")
    with socket.socket() as server:  # accepts connections, never speaks: Dask's handshake would wait forever
        server.bind(("127.0.0.1", 0))
        server.listen(8)
        address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
        code, out, err, seconds = verify_program(
            [
                "sweep",
                "--sim",
                "1",
                "--steps",
                "2",
                "--scheduler",
                address,
                "--connect-timeout",
                "1e308",
                "--budget",
                "4",
            ]
        )
    assert_stopped(code, err, seconds, 4, "sweep")


# The hard stop: work the SIGALRM deadline cannot interrupt (one long call into C) is killed by the supervisor
# of `python -m verify`, with the processes it started.

_STUCK = textwrap.dedent("""
    import subprocess, sys, time
    import flint
    {setup}
    from verify.supervisor import program

    def stuck(*args, **kwargs):
        child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
        print(child.pid, flush=True)
        flint.fmpz(3) ** (10 ** 10)          # one call into C, minutes long: no bytecode for SIGALRM to stop

    {install}
    sys.exit(program(sys.argv[1:]))
""")


def _stuck_program(setup, install, argv):
    code = _STUCK.format(setup=setup, install=install)
    start = time.monotonic()
    proc = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=60)
    return proc, time.monotonic() - start


def _gone(pid: int) -> bool:
    time.sleep(0.3)
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    with open(f"/proc/{pid}/stat") as handle:  # a zombie waiting for its reaper is gone too
        return handle.read().split(")")[-1].split()[0] == "Z"


def test_a_command_stuck_in_c_is_killed_at_its_budget_with_the_processes_it_started():
    proc, seconds = _stuck_program(
        "import liealg.lie.filtration as f",
        "f.generic_filtration = stuck",
        ["growth", "--vars", "x,y", "--field", "1,0", "--field", "0,x", "--budget", "1"],
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: growth: stopped after "), proc.stderr
    assert "over the budget of 1.0 s" in lines[0]
    assert seconds < 1 + MARGIN + 4  # + the imports before the clock starts in this script
    assert _gone(int(proc.stdout.split()[0]))  # the grandchild was in the command's process group


def test_a_main_run_check_stuck_in_c_is_killed_at_the_end_of_the_budget():
    proc, seconds = _stuck_program(
        "from paper_checks.claim import REGISTRY",
        "REGISTRY['STUCK'] = stuck",
        ["--only", "STUCK", "--budget", "1", "-q"],
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: python -m verify: stopped after "), proc.stderr
    assert _gone(int(proc.stdout.split()[0]))


def test_the_supervisor_passes_signals_and_exit_status_on():
    proc = subprocess.Popen(
        [sys.executable, "-m", "verify", *(["nmpc", *THREE_TRAILERS, "--x0", "0,0.5,0,0,0,0", "--budget", "60"])],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(2.5)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and err.strip().splitlines()[-1] == "error: interrupted", err
    code, out, err, _ = verify_program(["--n", "0"])
    assert code == 2 and err.count("\n") == 1


def test_the_readme_states_the_supervisors_grace():
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    assert "(1 s + 2% of it, at most 10 s" in " ".join(readme.split())
    assert budget.hard_grace(0) == 1.0 and budget.hard_grace(100) == 3.0 and budget.hard_grace(1e6) == 10.0
