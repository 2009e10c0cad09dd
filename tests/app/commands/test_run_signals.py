"""``rowpilot run`` and signals: Ctrl-C pressed again and again, and a SIGKILL while recording."""

from __future__ import annotations

import json
import signal
import statistics
import subprocess
import sys
import time

import pytest

from rowpilot.app.cli import main
from rowpilot.hardware.emulators import AsciiLidarDevice, ServoBridgeDevice, SpinningScan
from rowpilot.trees import TREES_DIR
from rowpilot.core.wire import servo_bridge as sb

from tests.support.devices import wall
from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

DEMO = TREES_DIR / "demo.yaml"


def start_run(lidar, motors, *extra: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "rowpilot", "run", str(DEMO), "--lidar", f"ascii:{lidar.path}",
           "--motors", f"servo-bridge:{motors.path}", *extra]
    return subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)


def driving(motors) -> bool:
    return any(e.why == "command" and e.left < 90 for e in motors.events)


def test_repeated_sigint_exits_130_with_the_stop_written_and_no_traceback(devices):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    proc = start_run(lidar, motors)
    try:
        assert wait_until(lambda: driving(motors), timeout=20), "the run never drove"
        for _ in range(30):  # an operator hammering Ctrl-C, through the stop and the close
            proc.send_signal(signal.SIGINT)
            time.sleep(0.002)
            if proc.poll() is not None:
                break
        assert proc.wait(timeout=10) == 130, proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
    err = proc.stderr.read()
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    assert wait_until(lambda: motors.events[-1].why == "stop")
    assert bytes(motors.pty.received).endswith(sb.STOP)


def test_a_sigkill_while_recording_leaves_whole_lines_flushed_every_100_ms(tmp_path, devices):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    capture = tmp_path / "run.capture.jsonl"
    proc = start_run(lidar, motors, "--record", str(capture))
    sizes: list[tuple[float, int]] = []
    try:
        assert wait_until(lambda: capture.exists() and capture.stat().st_size > 0, timeout=20)
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            sizes.append((time.monotonic(), capture.stat().st_size))
            time.sleep(0.005)
        proc.kill()
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    changes = [t for (t, n), (_, m) in zip(sizes, sizes[1:]) if n != m]
    gaps = [b - a for a, b in zip(changes, changes[1:])]
    assert len(changes) >= 6 and statistics.median(gaps) < 0.13 and max(gaps) < 0.3, f"flush gaps {gaps}"  # 100 ms; slack for a busy machine
    data = capture.read_bytes()
    assert data.endswith(b"\n")
    lines = [json.loads(x) for x in data.splitlines()]
    clocks = [x["clock"] for x in lines]
    assert clocks == sorted(clocks) and len(lines) > 25  # a second at 50 Hz, half of it on a loaded machine
    # Nothing was lost but the last flush period: the final size on disk is the last one seen or beyond it.
    assert len(data) >= sizes[-1][1]
    assert main(["replay", str(capture), "--tree", str(DEMO)]) == 0  # and it replays, no warning needed
