"""When the host dies, the motor controller stops on its own: SIGKILL, a hung host, a pulled cable.

``rowpilot run`` runs as a subprocess against emulated controllers in this
process; the test kills it (or freezes it with SIGSTOP, or unplugs the motor
port) and watches the emulated motor outputs. The bound (issue 7): the wheels
stop within 0.6 s. Nothing of rowpilot runs after a SIGKILL, so what stops
them is the controller's own watchdog: the servo bridge's 500 ms, the
Sabertooth's serial timeout that rowpilot set to 500 ms at connect.
Simplified Serial has none, which the last tests show.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.hardware.emulators import AsciiLidarDevice, Emulator, SabertoothDevice, SabertoothSimpleDevice, ServoBridgeDevice, SpinningScan
from rowpilot.core.wire import sabertooth as st

from tests.support.devices import wall
from tests.support.runs import at, demo_tree
from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

HOST_DEATH_BOUND_S = 0.6


def controller(kind: str, link: Path | None = None) -> Emulator:
    return {"servo-bridge": ServoBridgeDevice, "sabertooth": SabertoothDevice, "sabertooth-simple": SabertoothSimpleDevice}[kind](link)


def driving(device: Emulator) -> bool:
    """The Demo's full forward (servo 70 on both treads) is on the emulated outputs."""
    if isinstance(device, ServoBridgeDevice):
        return (device.left, device.right) == (70, 70)
    if isinstance(device, SabertoothSimpleDevice):
        return device.speed == {1: 14, 2: 14}
    return device.speed == {1: 28, 2: 28}


def stopped_at(device: Emulator, after: float) -> float | None:
    """When the outputs first went to zero after ``after``, by the emulator's clock."""
    if isinstance(device, ServoBridgeDevice):
        times = [e.t for e in device.events if e.t >= after and (e.left, e.right) == (90, 90)]
    else:
        times = [e.t for e in device.events if e.t >= after and e.m1 == e.m2 == 0]
    return times[0] if times else None


def start_run(tmp_path: Path, lidar: Emulator, kind: str, motors: Emulator) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "rowpilot", "run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"{kind}:{motors.path}"]
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    if not wait_until(lambda: driving(motors) or proc.poll() is not None, timeout=20) or proc.poll() is not None:
        proc.kill()
        pytest.fail(f"the run never drove: {proc.stderr.read()}")
    time.sleep(0.3)  # a while at speed, keepalives flowing
    assert driving(motors)
    return proc


@pytest.mark.parametrize("kind", ["servo-bridge", "sabertooth"])
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGSTOP], ids=["SIGKILL", "SIGSTOP"])
def test_the_wheels_stop_within_600_ms_of_the_host_dying_or_hanging(tmp_path, devices, kind, sig):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = controller(kind)
    devices(lidar, motors)
    proc = start_run(tmp_path, lidar, kind, motors)
    try:
        killed = time.monotonic()
        os.kill(proc.pid, sig)
        assert wait_until(lambda: stopped_at(motors, killed) is not None, timeout=2), f"{kind}: still driving 2 s after {sig.name}"
        latency = stopped_at(motors, killed) - killed
        after = [(round(e.t - killed, 4), e.why) for e in motors.events if e.t >= killed - 0.05]
        assert latency <= HOST_DEATH_BOUND_S, after
        # The controller's own watchdog did it: nothing came from the host after the signal.
        if isinstance(motors, ServoBridgeDevice):
            assert [e.why for e in motors.events if e.t >= killed][0] == "watchdog", after
        else:
            assert [e.why for e in motors.events if e.t >= killed][0] == "timeout", after
            assert motors.timeout == st.DEFAULT_TIMEOUT_S
    finally:
        proc.kill()
        proc.wait(timeout=10)


def test_sabertooth_simple_keeps_driving_after_sigkill_and_warned_at_start(tmp_path, devices):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = controller("sabertooth-simple")
    devices(lidar, motors)
    proc = start_run(tmp_path, lidar, "sabertooth-simple", motors)
    proc.kill()
    proc.wait(timeout=10)
    time.sleep(1.0)
    assert driving(motors)  # Simplified Serial has no watchdog: this is why it is not the default
    assert "no watchdog" in proc.stderr.read()


def test_sabertooth_port_unplugged_while_driving_stops_on_the_controllers_timeout(tmp_path, devices, caplog):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = SabertoothDevice(link=tmp_path / "motors")
    devices(lidar, motors)
    marks: dict[str, float] = {}

    def unplug() -> None:
        marks["unplug"] = time.monotonic()
        motors.unplug()

    def plug() -> None:
        motors.plug()
        marks["plug"] = time.monotonic()
        marks["received"] = len(motors.pty.received)

    at(1.0, unplug)
    at(1.65, plug)  # past the 500 ms timeout, and before the reconnect attempt 0.7 s after the loss (backoff 0.1, 0.2, 0.4 s)
    rc = main(["run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"sabertooth:{motors.path}", "--duration", "3.5"])
    assert rc == 0 and "lost" in caplog.text and "reconnected" in caplog.text
    stop = stopped_at(motors, marks["unplug"])
    assert stop is not None and stop - marks["unplug"] <= st.DEFAULT_TIMEOUT_S + 0.02
    assert [e for e in motors.events if marks["unplug"] <= e.t < marks["plug"]][0].why == "timeout"
    # Still stopped until the host is back, and the new connection starts with autobaud, the timeout, the stop.
    assert not [e for e in motors.events if stop < e.t < marks["plug"] and (e.m1 or e.m2)]
    after = bytes(motors.pty.received[marks["received"]:])
    assert after.startswith(bytes((st.AUTOBAUD,)) + st.timeout_frame(128, 0.5) + st.stop_frames(128))
    assert [e for e in motors.events if e.t > marks["plug"] and (e.m1, e.m2) == (28, 28)]  # driving again


def test_sabertooth_simple_unplugged_keeps_its_last_speed(tmp_path, devices):
    # The row of issue 7's table this driver still has: only Packetized Serial has a timeout.
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = SabertoothSimpleDevice(link=tmp_path / "motors")
    devices(lidar, motors)
    speeds: list[dict[int, int]] = []
    at(1.0, motors.unplug)
    at(2.0, lambda: speeds.append(dict(motors.speed)))
    assert main(["run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"sabertooth-simple:{motors.path}", "--duration", "2.2"]) == 0
    assert speeds == [{1: 14, 2: 14}]  # a second after the cable was pulled
