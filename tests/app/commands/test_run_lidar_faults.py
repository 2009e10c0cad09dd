"""``rowpilot run`` with the shipped mission against LIDARs that fail the way real ones do (issue 7).

Each case drives a real run over pseudo-terminals: the LIDAR emulator sends a
sound scan of an aisle (the mission drives ``M,070,070``), then breaks; the
servo-bridge emulator timestamps every line it receives (polling every
millisecond). What is asserted is what the motor wire saw, and when:

- valid packets all at one angle (a stuck encoder), or covering only 0-179
  degrees: the stop within 0.6 s of the data going bad, and no drive after;
- random bytes on the line from the start, or after the sensor went stale:
  no drive frame ever (only the set-up's stop and rest, then the stop);
- SIGSTOP then SIGCONT: the stop, then driving only after a fresh turn read
  after the stall, never on the bytes that piled up during it.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
import time

import pytest

from rowpilot.app.cli import main
from rowpilot.hardware.emulators import AsciiLidarDevice, LineNoise, RplidarDevice, ServoBridgeDevice, SpinningScan
from rowpilot.trees import MISSION, TREES_DIR
from rowpilot.core.wire import servo_bridge as sb

from tests.support.devices import wall
from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

STOP_WITHIN_S = 0.6  # issue 7: a stuck angle, a half turn, a repeated packet
TURN_S = 0.1  # SpinningScan at 3600 angles/s
REST = {(90, 90), (95, 95)}  # MotorsOut's set-up writes the stop, then the original's rest at 95


def lidar_device(protocol: str, scan: SpinningScan):
    return AsciiLidarDevice(scan) if protocol == "ascii" else RplidarDevice(scan)


def run(protocol: str, lidar, motors: ServoBridgeDevice, seconds: float, tree=MISSION) -> int:
    return main(["run", str(tree), "--lidar", f"{protocol}:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--duration", str(seconds)])


def at(delay: float, action) -> threading.Timer:
    timer = threading.Timer(delay, action)
    timer.start()
    return timer


def drives(motors: ServoBridgeDevice, after: float = 0.0) -> list[float]:
    """Times of the lines that set the servos to anything but a stop or the rest."""
    return [t for t, c in motors.lines if not c.hello and not c.stop and (c.left, c.right) not in REST and t >= after]


def stops(motors: ServoBridgeDevice, after: float = 0.0) -> list[float]:
    return [t for t, c in motors.lines if c.stop and t >= after]


@pytest.mark.parametrize("protocol", ["ascii", "rplidar"])
@pytest.mark.parametrize("case, broken", [
    ("stuck encoder", lambda k: 90),
    ("half turn", lambda k: k % 180),
])
def test_valid_packets_that_do_not_turn_stop_within_0_6_s(devices, protocol, case, broken):
    scan = SpinningScan(wall, rate=3600)
    lidar, motors = lidar_device(protocol, scan), ServoBridgeDevice()
    devices(lidar, motors)
    mark: dict[str, float] = {}

    def breaks() -> None:
        offset = scan.sent
        scan.angle_of = lambda k: broken(k - offset)
        mark["bad"] = time.monotonic()

    at(1.0, breaks)
    assert run(protocol, lidar, motors, 3.0) == 0
    assert drives(motors, 0) and drives(motors, 0)[0] < mark["bad"], "the sound scan drove"
    stop = stops(motors, mark["bad"])[0]
    assert stop - mark["bad"] < STOP_WITHIN_S, f"{case}: stopped {stop - mark['bad']:.3f} s after the data went bad"
    assert not drives(motors, stop), f"{case}: drove again on a scan that does not turn"


@pytest.mark.parametrize("protocol, baud, seconds", [
    pytest.param("rplidar", 115200, 15.0, marks=pytest.mark.slow),  # the case: the old rule drove after 7-12 s
    ("rplidar", 256000, 6.0),  # the old rule drove after about 5 s
    ("rplidar", 9600, 3.0),
    ("ascii", 115200, 3.0),
])
def test_random_bytes_on_the_lidar_line_never_drive(devices, protocol, baud, seconds):
    scan = SpinningScan(wall, rate=3600)
    lidar, motors = lidar_device(protocol, scan), ServoBridgeDevice()
    lidar.noise = LineNoise(baud, seed=baud)  # after the handshake: the scan stream is noise
    devices(lidar, motors)
    assert run(protocol, lidar, motors, seconds) == 0
    assert lidar.pty.written > 0.5 * baud / 10 * seconds  # the noise was on the line
    assert drives(motors) == []
    assert {(c.left, c.right) for _, c in motors.lines if not c.hello and not c.stop} <= REST
    assert bytes(motors.pty.received).endswith(sb.STOP)


def test_an_rplidar_gone_stale_then_sending_random_bytes_never_drives_again(devices):
    # 6 s of garbage at 256000 baud: the old rule cleared the fault on it within 5 s.
    scan = SpinningScan(wall, rate=3600)
    lidar, motors = RplidarDevice(scan), ServoBridgeDevice()
    devices(lidar, motors)
    mark: dict[str, float] = {}

    def hush() -> None:
        lidar.silent = True
        mark["silent"] = time.monotonic()

    def noise() -> None:
        lidar.noise = LineNoise(256000, seed=1)
        lidar.silent = False
        mark["noise"] = time.monotonic()

    at(1.0, hush)
    at(1.8, noise)
    assert run("rplidar", lidar, motors, 8.0) == 0
    assert drives(motors, 0)[0] < mark["silent"]
    stop = stops(motors, mark["silent"])[0]
    assert stop - mark["silent"] < 0.5 + 0.1
    assert not drives(motors, stop), "the fault cleared on garbage"


def test_sigstop_then_sigcont_drives_only_after_a_fresh_turn_read_after_the_stall(tmp_path, devices):
    lidar, motors = AsciiLidarDevice(SpinningScan(wall, rate=3600)), ServoBridgeDevice()
    devices(lidar, motors)
    cmd = [sys.executable, "-m", "rowpilot", "run", str(MISSION), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--duration", "6"]
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    try:
        assert wait_until(lambda: drives(motors), timeout=15), "the run never drove"
        time.sleep(0.5)
        proc.send_signal(signal.SIGSTOP)
        stopped = time.monotonic()
        time.sleep(1.5)
        cont = time.monotonic()
        proc.send_signal(signal.SIGCONT)
        assert wait_until(lambda: drives(motors, cont), timeout=5), "never drove again after SIGCONT"
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=10) == 130
    finally:
        if proc.poll() is None:
            proc.kill()
    # While stopped, the bridge's own watchdog stopped the servos.
    assert [e for e in motors.events if e.why == "watchdog" and stopped < e.t < cont]
    after = [(t, c) for t, c in motors.lines if t >= cont]
    assert after and after[0][1].stop, f"the first line after SIGCONT was {after[0][1] if after else None}"
    resumed = drives(motors, cont)[0]
    # 90 % of a turn read after the stall (0.09 s at 3600 angles/s), never the 1.5 s old bytes.
    assert resumed - cont >= 0.9 * TURN_S
    assert "Traceback" not in proc.stderr.read()


def test_a_stall_inside_a_tick_writes_the_stop_not_the_command_computed_before_it(tmp_path, devices):
    # Nap sleeps 0.4 s between GoalHandler and MotorsOut: the command that follows was computed on old data.
    tree = tmp_path / "napping.yaml"
    text = (TREES_DIR / "mission.yaml").read_text().replace("subtree: ", f"subtree: {TREES_DIR}/")
    tree.write_text(text.replace("    - leaf: MotorsOut", "    - leaf: tests.support.leaves:Nap\n      at: 60\n      seconds: 0.4\n    - leaf: MotorsOut"))
    lidar, motors = AsciiLidarDevice(SpinningScan(wall, rate=3600)), ServoBridgeDevice()
    devices(lidar, motors)
    assert run("ascii", lidar, motors, 3.0, tree) == 0
    times = [t for t, _ in motors.lines]
    gap, woke = max((b - a, b) for a, b in zip(times, times[1:]))  # no line while the tick slept
    assert gap > 0.3
    first = [c for t, c in motors.lines if t >= woke][0]
    assert first.stop, f"after the stall the wire saw {first}"
    assert drives(motors, woke) and drives(motors, woke)[0] - woke >= 0.9 * TURN_S
