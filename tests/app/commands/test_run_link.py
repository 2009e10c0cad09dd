"""Stop first, then close: a failing port on a tty (by its path and by a by-id style symlink), socket://, rfc2217:// and loop://.

pyserial's ``socket://`` close sleeps 0.3 s, an RPLIDAR's close writes STOP
and drains, a tty drains unsent bytes on close. Before issue 7 the LIDAR's
failed port was closed before the stop was written (a socket:// LIDAR whose
peer closed stopped the motors after 314 ms). Now the stop is on the motor
wire first and the close happens in the reconnect thread. Each test drives,
makes a port fail for real, and checks what the emulated controller saw and
when against when the close was called. (pyserial's rfc2217:// close joins
its reader thread and sleeps 0.3 s too.)
"""

from __future__ import annotations

import threading
import time

import pytest
import serial

from rowpilot.app.cli import main
from rowpilot.hardware.emulators import AsciiLidarDevice, SabertoothDevice, SpinningScan
from rowpilot.hardware.lidar import AsciiLidar
from rowpilot.hardware.motors import Sabertooth
from rowpilot.hardware.safety import SafeSink
from rowpilot.hardware.socket_device import serve_on_socket
from rowpilot.core.wire import sabertooth as st

from tests.support.devices import wall
from tests.support.runs import STOP_BOUND_S, demo_tree
from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock


def watch_close(link) -> list[float]:
    """Record when ``link`` closes a device (the real close still runs)."""
    closes: list[float] = []
    close = link._close

    def recording(device) -> None:
        closes.append(time.monotonic())
        close(device)

    link._close = recording
    return closes


def stopped_at(device: SabertoothDevice, after: float) -> float | None:
    """When the outputs went to zero after driving at ``after``.

    The emulator thread stamps a poll with the time the poll began, so a stop
    written just after ``after`` can carry a stamp a millisecond before it.
    """
    drive = [i for i, e in enumerate(device.events) if e.t < after and (e.m1, e.m2) == (28, 28)]
    if not drive:
        return None
    times = [e.t for e in device.events[drive[-1] + 1 :] if e.m1 == e.m2 == 0]
    return times[0] if times else None


@pytest.mark.filterwarnings("ignore::DeprecationWarning:serial.rfc2217")  # pyserial 3.5's own setDaemon()
@pytest.mark.parametrize("scheme", ["tty", "tty-symlink", "socket", "rfc2217"])
def test_a_failed_lidar_port_stops_the_motors_before_it_is_closed(tmp_path, devices, scheme):
    lidar_device = AsciiLidarDevice(SpinningScan(wall, rate=3600), link=tmp_path / "lidar" if scheme == "tty-symlink" else None)
    if scheme in ("socket", "rfc2217"):
        serve_on_socket(lidar_device, rfc2217=scheme == "rfc2217")
    motor_device = SabertoothDevice()
    devices(lidar_device, motor_device)
    lidar, motors = AsciiLidar(lidar_device.path), Sabertooth(motor_device.path)
    motors.open()
    lidar.open()
    safe = SafeSink(motors)
    lidar.on_health.append(safe.health_callback("LIDAR port"))
    closes = watch_close(lidar.link)
    safe.command(70, 70)
    assert wait_until(lambda: motor_device.speed == {1: 28, 2: 28})
    assert wait_until(lambda: lidar.read() != b"")

    failed = time.monotonic()
    if scheme in ("socket", "rfc2217"):
        lidar_device.pty.hang_up()  # the peer closes the connection
    else:
        lidar_device.unplug()
    durations = []
    while lidar.link.up:  # the control loop's reads, timed
        t = time.monotonic()
        lidar.read()
        durations.append(time.monotonic() - t)
        assert time.monotonic() - failed < 1, "the failure was never noticed"
        time.sleep(0.002)
    noticed = time.monotonic()
    assert max(durations) < 0.05  # no read blocked on a close (a socket's takes 0.3 s)
    assert motors.last_write <= noticed  # the stop was written in the read that failed
    assert wait_until(lambda: closes, timeout=2)
    assert motors.last_write < closes[0]  # and before the close began
    assert wait_until(lambda: stopped_at(motor_device, failed) is not None, timeout=1)
    stop = stopped_at(motor_device, failed)
    assert stop - failed < STOP_BOUND_S 
    if scheme in ("socket", "rfc2217"):
        assert closes[0] - stop < 0.3 + 0.05  # the close ran in the background, after the stop
    lidar.close()
    motors.close()


def test_a_failed_motor_port_gets_the_stop_itself_before_it_is_closed(devices):
    # A write error on the motor port (e.g. a write timeout): the port may still reach the controller,
    # so the farewell stop is written on it, then it is closed. The socket shows the order on the device side.
    device = serve_on_socket(SabertoothDevice())
    devices(device)
    motors = Sabertooth(device.path)
    motors.link.backoff = (5, 5)  # no reconnect during the test
    motors.open()
    motors.command(70, 70)
    assert wait_until(lambda: device.speed == {1: 28, 2: 28})
    lost = time.monotonic()
    motors.link.lost(serial.SerialTimeoutException("Write timeout"))
    assert time.monotonic() - lost < 0.05  # the control thread is not kept for the socket's 0.3 s close
    assert wait_until(lambda: device.pty.host_closed_at is not None, timeout=2)
    stop = stopped_at(device, lost)
    assert stop is not None and stop < device.pty.host_closed_at  # the stop frames arrived before the host's FIN
    assert bytes(device.pty.received).endswith(st.stop_frames(128))
    motors.close()


def test_a_loop_url_port_gets_its_farewell_stop_before_the_close():
    # loop:// echoes what is written: read it back at the moment of the close.
    motors = Sabertooth("loop://")
    motors.link.backoff = (5, 5)
    motors.open()
    port = motors.link.device
    motors.command(70, 70)
    port.read(4096)  # the connect sequence and the command
    seen: list[bytes] = []
    close = motors.link._close
    motors.link._close = lambda p: (seen.append(p.read(4096)), close(p))
    motors.link.lost(serial.SerialException("device reports readiness to read but returned no data"))
    assert wait_until(lambda: seen, timeout=2)
    assert seen == [st.stop_frames(128)]
    assert not port.is_open
    motors.close()


def test_socket_lidar_whose_peer_closes_stops_the_run_at_once_and_resumes_after_a_full_turn(tmp_path, devices, caplog):
    # Issue 7's table: a socket:// LIDAR whose peer closed stopped the motors after 314 ms.
    lidar = serve_on_socket(AsciiLidarDevice(SpinningScan(wall, rate=3600)))
    motors = SabertoothDevice()
    devices(lidar, motors)
    marks: dict[str, float] = {}

    def hang_up() -> None:
        marks["close"] = time.monotonic()
        lidar.pty.hang_up()

    threading.Timer(1.0, hang_up).start()
    rc = main(["run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"sabertooth:{motors.path}", "--duration", "2.5"])
    assert rc == 0
    assert "lost" in caplog.text and "reconnected" in caplog.text
    drive_before = [e for e in motors.events if e.t < marks["close"] and (e.m1, e.m2) == (28, 28)]
    assert drive_before
    stop = stopped_at(motors, marks["close"])
    assert stop is not None and stop - marks["close"] < STOP_BOUND_S
    assert lidar.pty.connections == 2  # it reconnected to the same URL
    resumed = [e.t for e in motors.events if e.t > stop and (e.m1, e.m2) == (28, 28)]
    assert resumed and resumed[0] - stop > 0.09  # after the reconnect and a fresh full turn (0.1 s at 3600 angles/s)
