"""``rowpilot replay``: the tree a capture names (issue 23), and captures streamed from pipes, FIFOs, stdin (issue 18)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from rowpilot.trees import TREES_DIR

BIN = Path(sys.executable).parent


def rowpilot(*args: str, stdin: bytes | None = None, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / "rowpilot"), *map(str, args)], input=stdin, capture_output=True, timeout=300, cwd=cwd)


@pytest.fixture
def trees(tmp_path: Path) -> Path:
    folder = tmp_path / "trees"
    shutil.copytree(TREES_DIR, folder)
    return folder


@pytest.mark.slow
def test_a_sim_capture_replays_with_the_tree_it_names_and_gives_the_sims_trace(tmp_path: Path) -> None:
    capture, trace, again = tmp_path / "C.jsonl", tmp_path / "T0.jsonl", tmp_path / "T.jsonl"
    r = rowpilot("sim", "--duration", "20", "--record", capture, "--trace", trace, "--quiet")
    assert r.returncode == 0, r.stderr
    first = json.loads(capture.read_text().splitlines()[0])
    assert first["tree"] == str((TREES_DIR / "field_mission.yaml").resolve()) and len(first["tree_sha256"]) == 64
    r = rowpilot("replay", capture, "--trace", again)  # no --tree
    assert r.returncode == 0, r.stderr
    assert again.read_bytes() == trace.read_bytes()
    assert f"replay: with the tree the capture was recorded with, {first['tree']}" in r.stderr.decode()
    # With mission.yaml (what replay used to take), another trace: the default matters.
    r = rowpilot("replay", capture, "--tree", TREES_DIR / "mission.yaml", "--trace", again)
    assert r.returncode == 0 and again.read_bytes() != trace.read_bytes()
    assert "replaying with" in r.stderr.decode() and "as asked" in r.stderr.decode()


def test_a_tree_changed_since_the_recording_is_warned_of_and_a_missing_one_is_one_line(tmp_path: Path, trees: Path) -> None:
    capture = tmp_path / "C.jsonl"
    tree = trees / "mission.yaml"
    assert rowpilot("sim", "--tree", tree, "--duration", "2", "--record", capture, "--quiet").returncode == 0
    r = rowpilot("replay", capture)
    assert r.returncode == 0 and "warning" not in r.stderr.decode()
    (trees / "picking.yaml").write_text((trees / "picking.yaml").read_text() + "\n# edited\n")  # a subtree counts
    r = rowpilot("replay", capture)
    assert r.returncode == 0
    assert f"replay: warning: {tree} has changed since the recording" in r.stderr.decode()
    shutil.rmtree(trees)
    r = rowpilot("replay", capture)
    assert r.returncode == 2
    assert r.stderr.decode().strip() == f"rowpilot: {capture}: recorded with the tree {tree}, which is not here; give --tree TREE"


def test_a_capture_naming_no_tree_replays_with_mission_yaml(tmp_path: Path) -> None:
    capture = Path(__file__).resolve().parents[2] / "data" / "conformance" / "mock.capture.jsonl"
    trace, given = tmp_path / "T.jsonl", tmp_path / "T-given.jsonl"
    r = rowpilot("replay", capture, "--trace", trace)
    assert r.returncode == 0 and "replay:" not in r.stderr.decode()
    assert rowpilot("replay", capture, "--tree", TREES_DIR / "mission.yaml", "--trace", given).returncode == 0
    assert trace.read_bytes() == given.read_bytes() and trace.read_bytes().count(b"\n") > 100


def test_bad_tree_keys_on_a_capture_line_are_its_file_line_col(tmp_path: Path) -> None:
    capture = tmp_path / "C.jsonl"
    capture.write_text('{"lidar": "", "flags": []}\n{"tree": "/x.yaml", "tree_sha256": "abc", "rowpilot": "0.1.0", "lidar": ""}\n')
    r = rowpilot("replay", capture)
    assert r.returncode == 2
    col = 1 + capture.read_text().splitlines()[1].index('"tree_sha256"')
    assert r.stderr.decode().strip() == f"{capture}:2:{col}: 'tree_sha256' must be 64 hexadecimal digits"


@pytest.mark.slow
@pytest.mark.wallclock
def test_replay_of_a_fifo_written_live_gives_the_trace_of_the_file(tmp_path: Path) -> None:
    fifo, file = tmp_path / "live.fifo", tmp_path / "C.jsonl"
    os.mkfifo(fifo)
    args = ("sim", "--duration", "15", "--seed", "3", "--quiet")
    writer = subprocess.Popen([str(BIN / "rowpilot"), *args, "--record", str(fifo)], stderr=subprocess.PIPE)
    live = rowpilot("replay", fifo, "--trace", tmp_path / "T-fifo.jsonl")  # reads as the simulator writes
    assert writer.wait(timeout=120) == 0 and live.returncode == 0, live.stderr
    assert rowpilot(*args, "--record", file).returncode == 0
    r = rowpilot("replay", file, "--trace", tmp_path / "T-file.jsonl")
    assert r.returncode == 0
    fifo_trace = (tmp_path / "T-fifo.jsonl").read_bytes()
    assert fifo_trace == (tmp_path / "T-file.jsonl").read_bytes() and fifo_trace.count(b"\n") == 1500
    assert live.stderr.decode().splitlines()[-1] == r.stderr.decode().splitlines()[-1]  # the same summary


def test_standard_input_replays_in_one_pass_and_a_bad_line_stops_it_after_the_ticks_before(tmp_path: Path) -> None:
    capture, trace = tmp_path / "C.jsonl", tmp_path / "T.jsonl"
    assert rowpilot("sim", "--tree", TREES_DIR / "mission.yaml", "--duration", "1", "--record", capture, "--quiet").returncode == 0
    lines = capture.read_bytes().splitlines(keepends=True)
    r = rowpilot("replay", "-", "--trace", trace, stdin=b"".join(lines))
    assert r.returncode == 0 and trace.read_bytes().count(b"\n") == len(lines)
    whole = trace.read_bytes()
    bad = b"".join(lines[:40]) + b'{"lidar": 7, "flags": []}\n' + b"".join(lines[40:])
    r = rowpilot("replay", "-", "--trace", trace, stdin=bad)
    assert r.returncode == 2
    assert r.stderr.decode().strip().splitlines()[-1] == "<stdin>:41:2: 'lidar' must be a string, not a number"
    assert trace.read_bytes() == b"".join(whole.splitlines(keepends=True)[:40])  # the ticks before it, replayed
    # A regular file is checked first: the same bad line, and no trace at all.
    capture.write_bytes(bad)
    trace.unlink()
    r = rowpilot("replay", capture, "--trace", trace)
    assert r.returncode == 2 and not trace.exists()


@pytest.mark.wallclock
def test_a_pipe_of_a_capture_being_written_replays_as_it_comes(tmp_path: Path) -> None:
    capture = tmp_path / "C.jsonl"
    assert rowpilot("sim", "--tree", TREES_DIR / "mission.yaml", "--duration", "1", "--record", capture, "--quiet").returncode == 0
    lines = capture.read_bytes().splitlines(keepends=True)
    proc = subprocess.Popen([str(BIN / "rowpilot"), "replay", "-", "--trace", "-"], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.extend(iter(proc.stdout.readline, b"")))
    reader.start()
    assert proc.stdin is not None
    proc.stdin.write(b"".join(lines[:50]))
    proc.stdin.flush()
    deadline = time.monotonic() + 30
    while len(got) < 50 - 1 and time.monotonic() < deadline:  # ticked before the pipe ends
        time.sleep(0.05)
    assert len(got) >= 49
    proc.stdin.write(b"".join(lines[50:]))
    proc.stdin.close()
    assert proc.wait(timeout=60) == 0
    reader.join()
    assert len(got) == len(lines)
