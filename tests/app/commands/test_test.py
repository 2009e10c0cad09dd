"""``rowpilot test``: scenarios side by side (processes, or a Dask cluster), one line each, exit 1 on a failure."""

from __future__ import annotations

import re
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rowpilot.app.cli import main

REPO = Path(__file__).resolve().parents[3]
BIN = Path(sys.executable).parent
ORIGINAL = REPO / "scenarios" / "original"


def outcomes(out: str) -> dict[str, str]:
    return {m.group(2): m.group(1) for m in re.finditer(r"^(PASS|FAIL|ERROR)\s+(\S+)", out, re.M)}


def test_the_original_scenarios_pass_alone_or_side_by_side(capsys) -> None:
    assert main(["test", str(ORIGINAL), "-j", "1"]) == 0
    one = capsys.readouterr().out
    assert main(["test", str(ORIGINAL), "-j", "2"]) == 0
    two = capsys.readouterr().out
    assert outcomes(one) == outcomes(two) and len(outcomes(one)) == 3 and set(outcomes(one).values()) == {"PASS"}
    assert "3 scenarios: 3 passed, 0 failed" in two and "(2 processes)" in two


def test_the_shipped_slow_scenarios_are_the_long_simulations() -> None:
    from rowpilot.app.testing.scenario import find_scenarios, load_scenario

    slow = {p.name for p in find_scenarios([REPO / "scenarios"]) if load_scenario(p)[0].slow}
    assert slow == {"whole_field.scenario.yaml", "crate_in_headland.scenario.yaml"}


def test_a_failure_exits_1_and_says_where(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.scenario.yaml"
    shutil.copy(ORIGINAL / "arm_busy.scenario.yaml", bad)
    text = bad.read_text().replace("../../", f"{REPO}/").replace("expect: module == Idle and motors stopped",
                                                                  "expect: module == GoHome")
    bad.write_text(text)
    assert main(["test", str(bad), str(ORIGINAL / "picking.scenario.yaml"), "-j", "2"]) == 1
    out = capsys.readouterr().out
    assert outcomes(out) == {str(bad): "FAIL", str(ORIGINAL / "picking.scenario.yaml"): "PASS"}
    assert "2 scenarios: 1 passed, 1 failed" in out and f"{bad}:" in out and "/module = Idle" in out


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
@pytest.mark.timeout(240)
def test_a_dask_cluster_runs_them_from_bundles(tmp_path: Path, capsys) -> None:
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    elsewhere = tmp_path / "workers"  # the workers do not run where the files are
    elsewhere.mkdir()
    logs = open(tmp_path / "cluster.log", "w")
    common = dict(cwd=elsewhere, stdout=logs, stderr=subprocess.STDOUT, start_new_session=True)
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], **common)]
    try:
        procs.append(subprocess.Popen([str(BIN / "dask"), "worker", address, "--nthreads", "1", "--nworkers", "1",
                                       "--host", "127.0.0.1", "--no-dashboard", "--death-timeout", "30"], **common))
        assert main(["test", str(ORIGINAL), "--scheduler", address, "--coverage"]) == 0
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        logs.close()
    out = capsys.readouterr().out
    assert set(outcomes(out).values()) == {"PASS"} and len(outcomes(out)) == 3
    assert f"on {address}" in out and "coverage of trees/mission.yaml" in out
    assert main(["test", str(ORIGINAL), "-j", "1", "--coverage"]) == 0
    local = capsys.readouterr().out
    assert out.split("coverage of")[1] == local.split("coverage of")[1]  # the same counts came back
