"""Sweeps on Dask: the same rows on 1 worker, 2 workers and a real cluster; resume after a kill; failures reported."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.app.sweep.engine import batches
from rowpilot.app.sweep.results import WALL_COLUMNS, Journal, read_csv
from rowpilot.app.sweep.spec import load_spec

from tests.support.ports import free_port

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

# 16 short runs: 2 fields x 2 flag schedules x 2 values x 2 seeds, 3 simulated s each.
SPEC = """
fields: [fields/*.yaml]
trees: [trees/mission.yaml]
seeds: [0, 1]
duration: 3
flags: [field, [basketFull@1]]
overrides:
  GoalHandler.side_goal: [430, 470]
"""
BIN = Path(sys.executable).parent


def comparable(out: Path) -> list[dict[str, str]]:
    return [{k: v for k, v in row.items() if k not in WALL_COLUMNS} for row in read_csv(out / "runs.csv")]


def test_batches_keep_order_and_group_only_short_runs(write_spec):
    runs = load_spec(write_spec(SPEC)).runs
    # 3 s runs are short (about 0.1 s each), but every worker keeps at least 4 tasks to balance.
    assert [len(b) for b in batches(runs, workers=2)] == [2] * 8
    assert [len(b) for b in batches(runs, workers=1)] == [4] * 4
    assert [len(b) for b in batches(runs, workers=1, size=5)] == [5, 5, 5, 1]
    assert [r for b in batches(runs, workers=1, size=3) for r in b] == runs
    long = load_spec(write_spec(SPEC.replace("duration: 3", "duration: 60"))).runs
    assert [len(b) for b in batches(long, workers=1)] == [1] * 16


@pytest.mark.slow
def test_two_workers_give_the_rows_of_one(write_spec, study: Path, monkeypatch, capsys):
    write_spec(SPEC)
    monkeypatch.chdir(study)
    assert main(["sweep", "spec.yaml", "--workers", "1", "--out", "one", "--dashboard", "none"]) == 0
    assert main(["sweep", "spec.yaml", "--workers", "2", "--out", "two", "--dashboard", "none", "--plot"]) == 0
    err = capsys.readouterr().err
    assert "2 workers on a LocalCluster" in err and "16/16 runs, 0 failed" in err
    one, two = comparable(study / "one"), comparable(study / "two")
    assert len(one) == 16 and one == two
    assert len({r["aisles_completed"] for r in one} | {r["final_pose.x"] for r in one}) > 2  # real, varied runs
    workers = {r["worker"] for r in read_csv(study / "two" / "runs.csv")}
    assert len(workers) == 2
    assert (study / "two" / "summary.png").exists() and (study / "two" / "runs.parquet").exists()
    assert (study / "two" / "summary.md").read_text().count("| fields/") == 8  # 2 fields x 2 schedules x 2 values


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in reversed(procs):
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)
    for p in reversed(procs):
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=5)


@pytest.mark.slow
@pytest.mark.timeout(180)
def test_a_dask_scheduler_and_two_workers_give_the_same_rows(write_spec, study: Path, tmp_path: Path, monkeypatch):
    write_spec(SPEC)
    monkeypatch.chdir(study)
    assert main(["sweep", "spec.yaml", "--workers", "1", "--out", "local", "--dashboard", "none"]) == 0
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    elsewhere = tmp_path / "workers"  # the workers do not run where the spec's files are
    elsewhere.mkdir()
    logs = open(tmp_path / "cluster.log", "w")
    common = dict(cwd=elsewhere, stdout=logs, stderr=subprocess.STDOUT, start_new_session=True)
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], **common)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen([str(BIN / "dask"), "worker", address, "--nthreads", "1", "--nworkers", "1",
                                           "--host", "127.0.0.1", "--no-dashboard", "--death-timeout", "30"], **common))
        assert main(["sweep", "spec.yaml", "--scheduler", address, "--workers", "2", "--out", "cluster"]) == 0
    finally:
        _stop(procs)
        logs.close()
    assert comparable(study / "cluster") == comparable(study / "local")
    workers = {r["worker"] for r in read_csv(study / "cluster" / "runs.csv")}
    assert len(workers) == 2 and all(w.startswith("tcp://127.0.0.1:") for w in workers)


@pytest.mark.slow
@pytest.mark.timeout(180)
def test_resume_after_a_kill_runs_only_what_is_missing(write_spec, study: Path, monkeypatch, capsys):
    write_spec(SPEC.replace("duration: 3", "duration: 8") + "batch: 1\n")
    journal = study / "out" / "runs.jsonl"
    proc = subprocess.Popen([str(BIN / "rowpilot"), "sweep", "spec.yaml", "--workers", "1", "--out", "out",
                             "--dashboard", "none"], cwd=study, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and len(Journal(journal).read()) < 3:
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its cluster, as a crash or an OOM kill would
        proc.wait(timeout=10)
    before = Journal(journal).read()
    assert 3 <= len(before) < 16, "killed mid-sweep"
    assert not (study / "out" / "runs.csv").exists()
    monkeypatch.chdir(study)
    assert main(["sweep", "spec.yaml", "--workers", "1", "--out", "out", "--dashboard", "none"]) == 2
    assert "--resume" in capsys.readouterr().err
    assert main(["sweep", "spec.yaml", "--workers", "2", "--out", "out", "--resume", "--dashboard", "none"]) == 0
    err = capsys.readouterr().err
    assert f"16 runs, {len(before)} already in out, {16 - len(before)} to run" in err
    after = [line for line in journal.read_text().splitlines() if line.strip()]
    keys = [line.split('"key": "')[1][:16] for line in after if '"key": "' in line]
    assert len(set(keys)) == len(keys) == 16, "no run ran twice"
    rows = read_csv(study / "out" / "runs.csv")
    assert [r["key"] for r in rows] == [r.key for r in load_spec(study / "spec.yaml").runs]
    assert {r["key"]: r["final_pose.x"] for r in rows if r["key"] in before} == {
        k: str(v["final_pose.x"]) for k, v in before.items()}
    # Everything done: --resume only writes the files again.
    assert main(["sweep", "spec.yaml", "--out", "out", "--resume"]) == 0
    assert "0 to run" in capsys.readouterr().err


@pytest.mark.slow
def test_a_failing_run_is_reported_and_the_sweep_goes_on(write_spec, study: Path, monkeypatch, capsys):
    write_spec(SPEC.replace("GoalHandler.side_goal: [430, 470]", "MotorsOut.sink: [motors, nowhere]")
               .replace("seeds: [0, 1]", "seeds: [0]").replace("flags: [field, [basketFull@1]]\n", ""))
    monkeypatch.chdir(study)
    assert main(["sweep", "spec.yaml", "--workers", "2", "--out", "out", "--dashboard", "none"]) == 1
    err = capsys.readouterr().err
    assert "2 of 4 runs failed:" in err
    assert "rowpilot sim fields/default.yaml --tree trees/mission.yaml --seed 0 --duration 3 --rate 100 " \
           "[MotorsOut.sink='nowhere']: TreeSetupError: the tree cannot start here: MotorsOut: no motor sink bound as 'nowhere'" in err
    rows = read_csv(study / "out" / "runs.csv")
    assert [bool(r["error"]) for r in rows] == [False, True, False, True]
    assert all(r["aisles_completed"] for r in rows if not r["error"])
    assert "1 (1 failed)" in (study / "out" / "summary.md").read_text()


class _Workers:
    """What check_workers asks of a client: the scheduler's worker list and client.run's answers."""

    def __init__(self, answers):
        self.answers = answers

    def scheduler_info(self):
        return {"workers": dict.fromkeys(self.answers)}

    def run(self, fn, on_error):
        assert on_error == "return"
        return self.answers


def test_workers_without_rowpilot_or_with_another_version_are_refused():
    from rowpilot import __version__
    from rowpilot.app.commands import UsageError
    from rowpilot.app.sweep.engine import check_workers
    from rowpilot.app.sweep.tasks import worker_info

    good = worker_info()
    assert check_workers(_Workers({"tcp://a:1": good})) == {"tcp://a:1": good}
    with pytest.raises(UsageError, match=r"worker tcp://b:2 cannot run rowpilot \(ModuleNotFoundError: No module named "
                                         r"'rowpilot'\); install the project on every worker"):
        check_workers(_Workers({"tcp://a:1": good, "tcp://b:2": ModuleNotFoundError("No module named 'rowpilot'")}))
    with pytest.raises(UsageError, match=f"worker tcp://b:2 runs rowpilot 0.0.1, this is {__version__}"):
        check_workers(_Workers({"tcp://b:2": dict(good, rowpilot="0.0.1")}))


@pytest.mark.slow
def test_the_local_workers_run_with_the_quiet_settings():
    from rowpilot.app.sweep.engine import QUIET, client_for

    def settings():
        import dask

        return {k: dask.config.get(k) for k in QUIET}

    with client_for(None, 1, dashboard=None) as client:
        [got] = client.run(settings).values()
    assert got == QUIET
