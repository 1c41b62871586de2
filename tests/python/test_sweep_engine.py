"""The sweep engine on Dask (python/ringtire/sweep/engine.py): a real scheduler and two workers on
127.0.0.1, each in its own process, give the same table as the default LocalCluster run (factors
and metrics bit for bit); a worker killed (SIGKILL) in the middle leaves every run present once
with the same values; an interrupted sweep completes with --resume running only the missing
runs; a run the FMU refuses is a row with status error and its message."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ringtire.sweep import engine, load
from ringtire_fmu import FMU_PATH

CAR_FMU = FMU_PATH.with_name("QuarterCar.fmu")
VENV_BIN = Path(sys.executable).parent
RUNS = 64


@pytest.fixture(autouse=True)
def _artefacts(cli_path):
    for path in (FMU_PATH, CAR_FMU):
        if not path.is_file():
            pytest.fail(f"{path} is missing: build the FMUs with ./scripts/build-fmu", pytrace=False)


def spec_file(tmp_path: Path, name: str, body: str, car: bool = True) -> Path:
    """A spec naming the built FMUs (the car's too unless `car` is false), then `body`."""
    path = tmp_path / name
    path.write_text(f'[fmus]\ntyre = "{FMU_PATH}"\n' + (f'car = "{CAR_FMU}"\n' if car else "") + body)
    return path


def write_spec(tmp_path: Path, loads=(2000.0, 2200.0, 2452.5, 2700.0), duration: float = 0.05) -> Path:
    heights = [0.002 * (k + 1) for k in range(RUNS // (2 * len(loads)))]
    path = spec_file(tmp_path, "study.toml", f"""

[scenario]
duration = {duration}
step = 1e-4

[road]
kind = "bump"
bump_start = 0.5
bump_length = 0.2

[factors]
"tyre.load" = {list(loads)}
"road.bump_height" = {heights}
"tyre.Omega" = [80.0, 100.0]

[metrics]
peak = ["hubFz", "bodyAcc"]
rms = ["hubZ"]
wk_rms = ["bodyAcc"]
wheel_load_coefficient = true
lift_off_time = true
""")
    return path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop(processes) -> None:
    for p in processes:
        if p.poll() is None:
            p.terminate()
    for p in processes:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def wait_for(condition, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            pytest.fail(f"timed out after {timeout} s waiting for {what}", pytrace=False)
        time.sleep(0.05)


def parts(out: Path) -> int:
    return len(list(out.glob("part-*.parquet")))


def test_a_scheduler_and_two_workers_give_the_local_table_even_when_one_is_killed(tmp_path):
    spec_path = write_spec(tmp_path)
    spec = load(spec_path)
    assert len(spec.runs()) == RUNS
    local = tmp_path / "local"
    summary = engine.sweep(spec, local, workers=2, report=lambda line: None)
    assert summary["ran"] == RUNS and summary["failed"] == 0, summary
    expected = engine.read_results(local)
    assert expected.column("run").to_pylist() == list(range(RUNS))

    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = tmp_path / "dask.log"
    processes = []
    with open(log, "w") as out:
        try:
            processes.append(subprocess.Popen(
                [str(VENV_BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                stdout=out, stderr=subprocess.STDOUT))
            workers = [subprocess.Popen(
                [str(VENV_BIN / "dask"), "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                 "--name", f"w{k}"], stdout=out, stderr=subprocess.STDOUT) for k in range(2)]
            processes += workers
            from dask.distributed import Client

            with Client(address, timeout="60s") as client:
                client.wait_for_workers(2, timeout=60)
            remote = tmp_path / "remote"
            cli = subprocess.Popen([str(VENV_BIN / "ringtire-sweep"), "run", str(spec_path), "--out", str(remote),
                                    "--scheduler", address, "--chunk", "2"], stdout=out, stderr=subprocess.STDOUT)
            processes.append(cli)
            wait_for(lambda: parts(remote) >= 4 or cli.poll() is not None, 120, "the first chunks")
            assert cli.poll() is None, f"the sweep ended before a worker could be killed (exit {cli.returncode})"
            os.kill(workers[0].pid, signal.SIGKILL)
            workers[0].wait(timeout=10)
            assert cli.wait(timeout=300) == 0, log.read_text()[-3000:]
        finally:
            stop(processes)
    table = engine.read_results(remote)
    assert table.column("run").to_pylist() == list(range(RUNS))  # every run once
    assert sum(1 for _ in remote.glob("part-*.parquet")) == RUNS // 2  # no chunk written twice
    assert engine.table_values(table) == engine.table_values(expected)  # factors, metrics, status bit for bit
    pids = {w.split(":")[1] for w in table.column("worker").to_pylist()}
    assert str(workers[1].pid) in pids, pids  # the surviving worker ran runs, the other one too
    assert set(table.column("status").to_pylist()) == {"ok"}


def test_an_interrupted_sweep_completes_with_resume_running_only_the_missing_runs(tmp_path):
    # 0.5 s per run: the sweep is interrupted at its third chunk of 32, measured 5.0 s before
    # its last one.
    # The sweep gets SIGINT as from Ctrl-C: with its default disposition, whatever this process
    # inherited (a background job of a non-interactive shell, as `nohup ... &` and some CI
    # runners start the suite, has SIGINT ignored, and an ignored signal stays ignored in a
    # child: Python then installs no KeyboardInterrupt handler, and the sweep ran to its end).
    spec_path = write_spec(tmp_path, duration=0.5)
    out = tmp_path / "results"
    cli = subprocess.Popen([str(VENV_BIN / "ringtire-sweep"), "run", str(spec_path), "--out", str(out),
                            "--workers", "2", "--chunk", "2"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        wait_for(lambda: parts(out) >= 3 or cli.poll() is not None, 120, "the first chunks")
        assert cli.poll() is None, "the sweep ended before it could be interrupted"
        os.kill(cli.pid, signal.SIGINT)  # the client stops; its LocalCluster goes with it
        cli.wait(timeout=60)
    finally:
        if cli.poll() is None:
            os.killpg(cli.pid, signal.SIGKILL)
            cli.wait()
    before = engine.done_runs(out)
    assert 0 < len(before) < RUNS, len(before)
    spec = load(spec_path)
    with pytest.raises(FileExistsError, match="--resume"):
        engine.sweep(spec, out, workers=2, report=lambda line: None)
    summary = engine.sweep(spec, out, resume=True, workers=2, chunk=2, report=lambda line: None)
    assert summary["ran"] == RUNS - len(before) and summary["already_done"] == len(before), summary
    table = engine.read_results(out)
    assert table.column("run").to_pylist() == list(range(RUNS))
    assert set(table.column("status").to_pylist()) == {"ok"}
    # The folder's results came from that spec: another one (a longer duration) is refused.
    changed = load(write_spec(tmp_path, duration=1.0))
    with pytest.raises(FileExistsError, match="another spec than"):
        engine.sweep(changed, out, resume=True, workers=1, report=lambda line: None)


def test_a_run_the_fmu_refuses_is_an_error_row_and_the_others_run(tmp_path):
    spec = load(write_spec(tmp_path, loads=(2452.5, 1e6)))
    out = tmp_path / "results"
    summary = engine.sweep(spec, out, workers=1, report=lambda line: None)
    table = engine.read_results(out).to_pylist()
    assert summary["failed"] == RUNS // 2 and len(table) == RUNS
    for row in table:
        if row["factor.tyre.load"] == 1e6:
            assert row["status"] == "error" and "stationary state not found" in row["message"], row
            assert row["peak.hubFz"] != row["peak.hubFz"]  # NaN
        else:
            assert row["status"] == "ok" and row["message"] == "", row
            assert row["peak.hubFz"] > 2452.5 and row["wheel_load_coefficient"] > 0.0  # the bump loads the tyre


def test_a_run_past_its_time_budget_is_stopped_between_steps_as_a_timeout_row(tmp_path):
    path = spec_file(tmp_path, "budget.toml", """
[scenario]
duration = 5.0
time_budget = 0.2
[factors]
"tyre.Omega" = [80.0, 100.0]
[metrics]
peak = ["hubFz"]
""")
    out = tmp_path / "results"
    summary = engine.sweep(load(path), out, workers=1, report=lambda line: None)
    rows = engine.read_results(out).to_pylist()
    assert summary["failed"] == 2 and [r["status"] for r in rows] == ["timeout", "timeout"], rows
    for r in rows:
        stopped = float(r["message"].split("stopped at t = ")[1].split(" s")[0])
        assert 0.0 <= stopped < 5.0 and "past its time budget" in r["message"], r["message"]
        assert r["peak.hubFz"] != r["peak.hubFz"]  # NaN: no metric of a run that did not finish


def test_the_time_series_dataset_holds_each_run_and_agrees_with_its_metrics(tmp_path):
    import numpy as np
    import pyarrow.dataset as ds

    path = spec_file(tmp_path, "series.toml", """
[scenario]
duration = 0.05
[road]
bump_start = 0.5
[factors]
"road.bump_height" = [0.005, 0.01, 0.02]
[metrics]
peak = ["hubFz"]
rms = ["bodyAcc"]
""")
    out = tmp_path / "results"
    engine.sweep(load(path), out, workers=1, chunk=2, report=lambda line: None, series=True)
    rows = engine.read_results(out).to_pylist()
    series = ds.dataset(out / "series", format="parquet").to_table().to_pydict()
    run = np.array(series["run"])
    assert sorted(set(run.tolist())) == [0, 1, 2]
    for r in rows:
        mine = run == r["run"]
        t, fz, acc = (np.array(series[c])[mine] for c in ("time", "hubFz", "bodyAcc"))
        assert np.array_equal(t, 1e-4 * np.arange(501))  # k h, 0.05 s at 1e-4 s
        assert np.max(np.abs(fz)) == r["peak.hubFz"] and np.sqrt(np.mean(acc ** 2)) == r["rms.bodyAcc"]


def test_reused_instances_and_restored_stationary_states_give_the_same_table(tmp_path):
    """One worker, one chunk of 2 tyre loads x 4 bump heights: the runs after the first of each
    load restore its state after initialisation (6 of 8), and the table equals the one of
    instances created anew for every run, bit for bit."""
    path = spec_file(tmp_path, "reuse.toml", """
[scenario]
duration = 0.05
[road]
bump_start = 0.5
[factors]
"tyre.load" = [2452.5, 2600.0]
"road.bump_height" = [0.005, 0.01, 0.015, 0.02]
[metrics]
peak = ["hubFz", "bodyAcc"]
wk_rms = ["bodyAcc"]
""")
    spec = load(path)
    fresh, reused = tmp_path / "fresh", tmp_path / "reused"
    engine.sweep(spec, fresh, workers=1, chunk=8, reuse=False, report=lambda line: None)
    engine.sweep(spec, reused, workers=1, chunk=8, reuse=True, report=lambda line: None)
    a, b = engine.read_results(fresh), engine.read_results(reused)
    assert b.column("restored").to_pylist() == [False, True, True, True] * 2
    assert a.column("restored").to_pylist() == [False] * 8
    assert engine.table_values(a) == engine.table_values(b)
    assert set(b.column("status").to_pylist()) == {"ok"}


def test_ringtire_alone_holds_its_axle_and_feels_only_the_road(tmp_path):
    """No car FMU: RingTire with its wheel centre held. On the flat road (bump height 0) hubFz is
    the load throughout (to 1e-9) and the wheel-load coefficient vanishes; over bumps the peak
    force grows with the bump's height."""
    path = spec_file(tmp_path, "alone.toml", """
[scenario]
duration = 0.05
[road]
bump_start = 0.5
[factors]
"road.bump_height" = [0.0, 0.002, 0.004, 0.008]
[metrics]
peak = ["hubFz", "contactForce"]
wheel_load_coefficient = true
""", car=False)
    out = tmp_path / "results"
    engine.sweep(load(path), out, workers=1, report=lambda line: None, series=True)
    rows = engine.read_results(out).to_pylist()
    assert [r["status"] for r in rows] == ["ok"] * 4, rows
    load_n = 2452.5  # RingTire's default load
    assert abs(rows[0]["peak.hubFz"] - load_n) <= 1e-9 * load_n and rows[0]["wheel_load_coefficient"] < 1e-9
    peaks = [r["peak.hubFz"] for r in rows]
    assert all(a < b for a, b in zip(peaks, peaks[1:])), peaks
    import numpy as np
    import pyarrow.dataset as ds

    series = ds.dataset(out / "series", format="parquet").to_table().to_pydict()
    run = np.array(series["run"])
    for r in rows:  # the coefficient against numpy on the stored series
        fz = np.array(series["hubFz"])[run == r["run"]]
        assert r["wheel_load_coefficient"] == np.std(fz) / load_n
        assert np.all(np.array(series["hubZ"])[run == r["run"]] == 0.0)
