"""``python -m verify sweep``: the rows do not depend on the engine, the workers or the order of the jobs.

The Dask clusters here are real (worker processes on 127.0.0.1, closed by context managers); the
sweeps are tiny (sim 1, a few states, few steps) so that the whole file runs in well under a minute.
"""

import json
import logging
import sys

import pytest

from liealg.nmpc.sweep import job_seed, make_jobs, random_states, run_job, steps_to_reach
from verify.cli import main

TINY = ["--sim", "1", "--nc", "3,5", "--x0-random", "2", "--seed", "0", "--steps", "4"]


def run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def sweep_json(argv, tmp_path, capsys, name="s.json"):
    path = tmp_path / name
    code, out, err = run(["sweep", *argv, "--json", str(path), "-q"], capsys)
    assert code == 0, err
    return json.loads(path.read_text()), out, err


@pytest.fixture(scope="module")
def serial_rows(tmp_path_factory):
    path = tmp_path_factory.mktemp("serial") / "s.json"
    assert main(["sweep", *TINY, "--engine", "serial", "--json", str(path), "-q"]) == 0
    return json.loads(path.read_text())["rows"]


# ---- the pure job ----------------------------------------------------------------------------
def test_a_jobs_seed_depends_on_its_coordinates_not_on_its_place_in_the_sweep():
    states = random_states(3, 5, seed=1)
    forward = {(j["x0"], j["nc"]): j["seed"] for j in make_jobs(1, states, nc=(3, 5))}
    backward = {(j["x0"], j["nc"]): j["seed"] for j in make_jobs(1, states[::-1], nc=(5, 3))}
    assert forward == backward and len(set(forward.values())) == 6
    assert job_seed(0, states[0], 3, 5.0, None, None) != job_seed(1, states[0], 3, 5.0, None, None)


def test_a_sub_sweep_gives_the_same_rows_as_the_full_sweep(serial_rows):
    """Coordinate seeding: running one state alone reproduces its rows of the whole sweep."""
    states = random_states(2, 5, seed=0)
    alone = [run_job(j)[0] for j in make_jobs(1, states[1:], nc=(3, 5), steps=4)]
    full = [r for r in serial_rows if r["state"] == 1]
    drop = ("index", "state")
    assert [{k: v for k, v in r.items() if k not in drop} for r in alone] == [
        {k: v for k, v in r.items() if k not in drop} for r in full
    ]


def test_random_states_are_seeded_and_in_the_box():
    a, b = random_states(20, 5, seed=3, scale=0.5), random_states(20, 5, seed=3, scale=0.5)
    assert a == b and a != random_states(20, 5, seed=4, scale=0.5)
    assert all(abs(v) <= 0.5 for x in a for v in x)


def test_steps_to_reach_is_where_the_residual_stays_below():
    assert steps_to_reach([2.0, 1e-4, 1.0, 1e-4, 1e-5], 1e-3) == 3
    assert steps_to_reach([2.0, 1e-4], 1e-3) == 1 and steps_to_reach([2.0, 1e-2], 1e-3) is None
    assert steps_to_reach([0.0], 1e-3) == 0


# ---- engines: serial, embedded LocalCluster, an existing scheduler --------------------------------
def test_the_serial_table_has_the_documented_keys(serial_rows, tmp_path, capsys):
    data, out, _ = sweep_json([*TINY, "--engine", "serial"], tmp_path, capsys)
    assert data["engine"] == "serial" and data["workers"] == 1 and data["rows"] == serial_rows
    assert {"engine", "workers", "rows", "grid", "seed", "steps", "seconds", "timing"} <= set(data)
    assert [(r["state"], r["nc"]) for r in data["rows"]] == [(0, 3), (0, 5), (1, 3), (1, 5)]
    for r in data["rows"]:
        assert {"nc", "x0", "alpha", "u_max", "x_max", "steps_to_reach", "residual", "failures", "seed"} <= set(r)
        assert len(r["x0"]) == 5 and len(r["residual"]) == 5 and "seconds" not in r
    assert data["grid"]["states"]["random"] == {"count": 2, "seed": 0, "distribution": "uniform", "box": [-1.0, 1.0]}
    assert "4 closed loops (2 initial states x Nc 3,5)" in out


def test_a_two_worker_local_cluster_gives_the_serial_rows(serial_rows, tmp_path, capsys):
    pytest.importorskip("distributed")
    data, _, _ = sweep_json([*TINY, "--workers", "2"], tmp_path, capsys)
    from verify.sweep import code_fingerprint

    assert data["engine"] == "dask" and data["workers"] == 2 and data["scheduler"] is None
    assert data["rows"] == serial_rows
    assert data["code"] == code_fingerprint()  # the workers ran this checkout's code (checked on each worker)
    assert len({t["worker"] for t in data["timing"]}) >= 1 and all(
        t["worker"].startswith("tcp://127.0.0.1:") for t in data["timing"]
    )


def test_a_sweep_on_a_scheduler_given_by_address_gives_the_serial_rows(serial_rows, tmp_path, capsys):
    LocalCluster = pytest.importorskip("distributed").LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:
        data, out, _ = sweep_json([*TINY, "--scheduler", cluster.scheduler_address], tmp_path, capsys)
        batched, _, _ = sweep_json(
            [*TINY, "--scheduler", cluster.scheduler_address, "--batch", "3"], tmp_path, capsys, name="b.json"
        )
    assert data["engine"] == "dask" and data["workers"] == 2 and data["scheduler"] == cluster.scheduler_address
    assert data["rows"] == serial_rows and batched["rows"] == serial_rows and batched["batch"] == 3
    assert f"scheduler {cluster.scheduler_address}" in out


def test_a_threaded_worker_runs_one_job_at_a_time_and_gives_the_serial_rows(serial_rows, tmp_path, capsys):
    LocalCluster = pytest.importorskip("distributed").LocalCluster

    with LocalCluster(
        n_workers=1,
        threads_per_worker=3,
        processes=False,
        protocol="tcp",
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:
        path = tmp_path / "t.json"
        code, _, err = run(["sweep", *TINY, "--scheduler", cluster.scheduler_address, "--json", str(path)], capsys)
    assert code == 0 and json.loads(path.read_text())["rows"] == serial_rows
    assert "each runs one closed loop at a time" in err


def test_workers_that_import_other_code_are_refused():
    from verify.errors import UsageError
    from verify.sweep import check_workers, code_fingerprint

    class Client:
        def run(self, function):
            return {"tcp://127.0.0.1:1": {"liealg": "/elsewhere/liealg", "sha256": "0" * 16}}

    with pytest.raises(UsageError, match="runs other code .*PYTHONPATH="):
        check_workers(Client(), code_fingerprint())


# ---- output ----------------------------------------------------------------------------------------
def test_the_progress_bar_is_on_stderr_and_quiet_silences_it(tmp_path, capsys):
    argv = ["sweep", "--sim", "1", "--nc", "5", "--steps", "2", "--engine", "serial"]
    code, out, err = run(argv, capsys)
    assert code == 0 and "1/1 closed loops" in err and "closed loops" in out
    code, out, err = run(argv + ["-q"], capsys)
    assert code == 0 and err == ""


def test_json_to_stdout_leaves_stdout_to_the_json(capsys):
    code, out, err = run(["sweep", "--sim", "1", "--steps", "2", "--engine", "serial", "--json", "-", "-q"], capsys)
    data = json.loads(out)
    assert code == 0 and data["engine"] == "serial" and [r["nc"] for r in data["rows"]] == [5]
    assert "closed loops" in err  # the summary went to stderr


def test_parquet_is_written_or_its_absence_said_in_one_line(tmp_path, capsys):
    path = tmp_path / "s.json"
    code, out, err = run(["sweep", "--sim", "1", "--steps", "2", "--engine", "serial", "--json", str(path)], capsys)
    assert code == 0
    try:
        import pandas  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError:
        notes = [line for line in err.splitlines() if line.startswith("note:")]
        assert len(notes) == 1 and "pandas and pyarrow are not installed" in notes[0]
        assert not (tmp_path / "s.parquet").exists()
    else:
        import pandas as pd

        assert pd.read_parquet(tmp_path / "s.parquet")["nc"].tolist() == [5]


def test_the_figure_maps_a_grid_of_states(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    png = tmp_path / "g.png"
    data, out, _ = sweep_json(
        [
            "--sim",
            "1",
            "--nc",
            "3,5",
            "--x0-grid",
            "x4=-1:1:2,x5=0.5:1:2",
            "--steps",
            "3",
            "--engine",
            "serial",
            "--plot",
            str(png),
        ],
        tmp_path,
        capsys,
    )
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"figure written to {png}" in out
    assert [r["x0"][3:] for r in data["rows"][::2]] == [[-1.0, 0.5], [-1.0, 1.0], [1.0, 0.5], [1.0, 1.0]]
    assert data["grid"]["states"]["grid"]["axes"] == {"x4": [-1.0, 1.0], "x5": [0.5, 1.0]}


# ---- bad input --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "argv, message",
    [
        (["--sim", "5"], "invalid choice"),
        (["--sim", "1", "--nc", "3,,5"], "--nc: expected a comma-separated list"),
        (["--sim", "1", "--nc", "3.5"], "--nc: '3.5' is not an integer"),
        (["--sim", "1", "--nc", "0"], "--nc: values must be >= 1"),
        (["--sim", "1", "--nc", "3,3"], "--nc: repeated value"),
        (["--sim", "1", "--nc", "11"], "exceeds the prediction horizon"),
        (["--sim", "1", "--alpha", "nan"], "--alpha must be a finite number, got 'nan'"),
        (["--sim", "1", "--alpha", "0.5"], "--alpha: values must be >= 1"),
        (["--sim", "1", "--umax", "inf"], "--umax must be a finite number, got 'inf'"),
        (["--sim", "1", "--umax", "0"], "--umax: values must be > 0"),
        (["--sim", "1", "--x0-random", "0"], "--x0-random must be >= 1"),
        (["--sim", "1", "--x0-scale", "-1"], "--x0-scale must be positive"),
        (["--sim", "1", "--x0", "0,0,1"], "--x0: a state has 3 numbers but n = 5"),
        (["--sim", "1", "--x0", "0,0,0,0,1;0,0,0,0,1"], "appears twice"),
        (["--sim", "3", "--x0", "0,0,0,0,5"], "outside the state bounds"),
        (["--sim", "1", "--x0-grid", "x9=-1:1:3"], "coordinate x9 does not exist"),
        (["--sim", "1", "--x0-grid", "x1=1:-1:3"], "needs LO < HI"),
        (["--sim", "1", "--x0-grid", "y1=0:1:3"], "not a coordinate name"),
        (["--sim", "1", "--steps", "0"], "--steps must be >= 1"),
        (["--sim", "1", "--workers", "0"], "--workers must be >= 1"),
        (["--sim", "1", "--batch", "0"], "--batch must be >= 1"),
        (["--sim", "1", "--engine", "serial", "--workers", "2"], "--engine serial runs in this process"),
        (["--sim", "1", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "an existing one (--scheduler)"),
        (["--sim", "1", "--budget", "0"], "--budget must be a finite number of seconds > 0"),
        (["--sim", "1", "--budget", "inf"], "--budget must be a finite number, got 'inf'"),
        (["--sim", "1", "--budget", "1e-400"], "underflows"),
        (["--sim", "1", "--x0-random", "1000", "--nc", "3,4,5", "--budget", "60"], "> --budget 60"),
        (["--sim", "1", "--x0-random", "100000", "--engine", "serial"], "(100000 closed loops x 20 steps"),
        # issue 20: validated like nmpc, before anything is built
        (["--sim", "1", "--x0-random", "100000000", "--engine", "serial"], "--x0-random must be <= 100000"),
        (["--sim", "1", "--x0-grid", "x4=-1:1:1000000000"], "more than the limit of 100000"),
        (["--sim", "1", "--x0-grid", "x4=-1:1:1000,x5=-1:1:1000"], "asks for 1e+06 closed loops"),
        (["--sim", "1", "--x0-grid", "x4=-1:1:99999999999999999999"], "is not an integer"),
        (["--sim", "1", "--nc", "60", "--np", "60", "--engine", "serial", "--budget", "10"], "> --budget 10"),
        (["--sim", "1", "--np", "1000"], "--np must be <= 200"),
        (["--sim", "1", "--np", "150"], "alpha^(Np-1)"),
        (["--sim", "1", "--seed", "-1"], "--seed must be >= 0"),
        (["--sim", "1", "--x0-scale", "1e308", "--x0-random", "2"], "--x0-scale must be <= 1e+06"),
        (["--sim", "1", "--n", "200", "--x0-random", "2"], "--n must be <= 30"),
        (["--sim", "1", "--x0", "1e308,0,0,0,0"], "outside [-1e+06, 1e+06]"),
        (["--sim", "1", "--x0", "1e-400,0,0,0,1"], "underflows"),
        (["--sim", "1", "--alpha", "1e308"], "--alpha: values must be <= 1e+06"),
        (["--sim", "1", "--alpha", "1e6", "--np", "30"], "alpha^(Np-1)"),
        (["--sim", "1", "--reach", "1e308"], "--reach must be <= 1e+06"),
        (["--sim", "1", "--multistart", "100"], "--multistart must be <= 64"),
        (["--sim", "1", "--x0-grid", "x4=-1e308:1:3"], "outside [-1e+06, 1e+06]"),
        (["--sim", "1", "--x0-grid", "x٤=-1:1:3"], "not a coordinate name"),
        (["--sim", "1", "--scheduler", ""], "--scheduler: empty address"),
        (["--sim", "1", "--json", "SAME", "--plot", "SAME.png", "--parquet", "SAME.png"], "name the same file"),
        (["--sim", "1", "--json", "/no/such/dir/s.json"], "the folder '/no/such/dir' does not exist"),
        (["--sim", "1", "--parquet", "-"], "--parquet: give a file name"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv, message, capsys):
    code, _, err = run(["sweep", *argv], capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and message in lines[0], err
    assert "Traceback" not in err


def test_without_dask_the_dask_engine_says_which_extra_to_install(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    code, _, err = run(["sweep", "--sim", "1", "--steps", "2"], capsys)
    assert code == 2 and err.count("\n") == 1 and "chained-nmpc[sweep]" in err


def test_an_unreachable_scheduler_is_one_line_and_exit_2(capsys):
    pytest.importorskip("distributed")
    code, _, err = run(
        ["sweep", "--sim", "1", "--steps", "2", "--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "1"], capsys
    )
    assert code == 2 and err.count("\n") == 1 and "cannot connect" in err
