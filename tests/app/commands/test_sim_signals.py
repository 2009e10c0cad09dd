"""``rowpilot sim`` and signals: SIGTERM like SIGINT, Ctrl-C again and again, SIGKILL while writing."""

from __future__ import annotations

import json
import re
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.trees import MISSION  # replay's default tree: the sim must run the same one

from tests.support.ports import free_port

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock


def start_sim(tmp_path: Path) -> tuple[subprocess.Popen, Path, Path]:
    capture, trace = tmp_path / "sim.capture.jsonl", tmp_path / "sim.trace.jsonl"
    cmd = [sys.executable, "-m", "rowpilot", "sim", "--tree", str(MISSION), "--duration", "3000", "--record", str(capture),
           "--trace", str(trace)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    while not (capture.exists() and capture.stat().st_size > 0):  # imports done, ticking, first flush out
        assert time.monotonic() < deadline and proc.poll() is None, "the sim never wrote"
        time.sleep(0.01)
    return proc, capture, trace


def whole_lines(path: Path) -> list[dict]:
    data = path.read_bytes()
    assert data.endswith(b"\n"), f"{path.name} ends mid-line"
    return [json.loads(x) for x in data.splitlines()]


@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_sigint_and_sigterm_end_the_sim_alike_repeats_ignored(tmp_path, sig, code, word) -> None:
    proc, capture, trace = start_sim(tmp_path)
    try:
        proc.send_signal(sig)
        for _ in range(30):
            time.sleep(0.002)
            if proc.poll() is not None:
                break
            # The same signal again: a SIGINT sent 2 ms after a SIGTERM can reach a busy process's
            # handlers first (Python runs pending handlers in signal-number order), and then it *is* the first.
            proc.send_signal(sig)
        out, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == code, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    assert err.strip() == f"rowpilot sim: {word}; the capture and trace written so far end on a whole tick"
    recorded, traced = whole_lines(capture), whole_lines(trace)
    assert len(recorded) == len(traced) > 0  # closed at the same tick
    assert main(["replay", str(capture), "--trace", str(tmp_path / "replayed.jsonl")]) == 0
    assert (tmp_path / "replayed.jsonl").read_text() == trace.read_text()


def test_a_sigkill_leaves_whole_lines_flushed_at_least_every_100_ms(tmp_path) -> None:
    proc, capture, trace = start_sim(tmp_path)
    sizes: list[tuple[float, int, int]] = []
    try:
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            sizes.append((time.monotonic(), capture.stat().st_size, trace.stat().st_size))
            time.sleep(0.005)
        proc.kill()
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    for i in (1, 2):
        changes = [a[0] for a, b in zip(sizes, sizes[1:]) if a[i] != b[i]]
        gaps = [b - a for a, b in zip(changes, changes[1:])]
        assert len(changes) >= 6 and statistics.median(gaps) < 0.13 and max(gaps) < 0.3, f"flush gaps {gaps}"  # 100 ms; slack for a busy machine
    recorded, traced = whole_lines(capture), whole_lines(trace)
    assert recorded and traced
    assert main(["replay", str(capture), "--trace", str(tmp_path / "replayed.jsonl")]) == 0
    replayed = (tmp_path / "replayed.jsonl").read_text().splitlines()
    assert replayed[: len(traced)] == trace.read_text().splitlines()[: len(replayed)]


@pytest.mark.parametrize("extra", [[], ["--web", "PORT", "--speed", "20"]], ids=["headless", "web"])
def test_ctrl_c_prints_the_summary_of_what_ran(tmp_path, extra) -> None:
    extra = [str(free_port()) if a == "PORT" else a for a in extra]
    capture = tmp_path / "c.jsonl"
    cmd = [sys.executable, "-m", "rowpilot", "sim", "--duration", "3000", "--metrics", str(tmp_path / "m.json"),
           "--record", str(capture), *extra]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60  # the imports take seconds on a loaded machine: wait for ticks
        while time.monotonic() < deadline and proc.poll() is None and (
                not capture.exists() or capture.read_bytes().count(b"\n") < 10):
            time.sleep(0.1)
        time.sleep(0.5)  # some seconds simulated
        assert proc.poll() is None, proc.stderr.read()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert re.search(r"tree field_mission\.yaml, \d+ s \(interrupted of 3000 s\)", out), out
    assert "aisles completed" in out and "collisions" in out  # the summary itself
    assert json.loads((tmp_path / "m.json").read_text())["sim_time"] > 0
