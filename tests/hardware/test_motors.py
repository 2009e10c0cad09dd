"""The motor drivers against an emulated servo bridge and a Simplified Serial Sabertooth on pseudo-terminals.

Packetized Serial (``sabertooth``) has its own file, test_sabertooth.py.
"""

from __future__ import annotations

import time

import pytest

from rowpilot.hardware.emulators import SabertoothSimpleDevice, ServoBridgeDevice
from rowpilot.hardware.motors import SabertoothSimple, ServoBridge
from rowpilot.hardware.ports import PortError
from rowpilot.core.wire import servo_bridge as sb

from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock


def test_servo_bridge_waits_for_the_ready_line_after_the_reset(devices):
    device = ServoBridgeDevice(boot_time=0.4)  # opening the port "resets" the board
    devices(device)
    bridge = ServoBridge(device.path)
    t0 = time.monotonic()
    bridge.open()
    assert time.monotonic() - t0 >= 0.35  # it waited for the sketch
    bridge.command(70, 110)
    assert wait_until(lambda: (device.left, device.right) == (70, 110))
    bridge.stop()
    assert wait_until(lambda: device.events[-1].why == "stop")
    bridge.close()
    # Nothing was lost to the bootloader: every line the bridge read was valid.
    assert device.parser.errors == [] and [c for _, c in device.lines][:2] == [sb.Command(90, 90, stop=True), sb.Command(70, 110)]


def test_servo_bridge_asks_a_board_that_did_not_reset(devices):
    device = ServoBridgeDevice(resets=False)
    devices(device)
    bridge = ServoBridge(device.path, ready_timeout=0.3)
    t0 = time.monotonic()
    bridge.open()  # no banner: after the wait it sends the hello, which the sketch answers
    assert 0.3 <= time.monotonic() - t0 < 1.0
    assert bytes(device.pty.received).startswith(sb.HELLO)
    bridge.close()


def test_servo_bridge_that_never_answers_is_a_clear_error(devices):
    device = ServoBridgeDevice(answers=False)
    devices(device)
    bridge = ServoBridge(device.path, ready_timeout=0.3)
    t0 = time.monotonic()
    with pytest.raises(PortError, match="no ready line"):
        bridge.open()
    assert 0.7 < time.monotonic() - t0 < 2.0  # the wait, then one hello
    assert sb.HELLO in bytes(device.pty.received)


def test_keepalive_holds_the_command_and_silence_trips_the_firmware_watchdog(devices):
    device = ServoBridgeDevice()
    devices(device)
    bridge = ServoBridge(device.path)
    bridge.open()
    bridge.command(71, 71)
    for _ in range(80):  # 0.8 s of ticks that never change the command
        bridge.service()
        time.sleep(0.01)
    assert not any(e.why == "watchdog" for e in device.events)
    assert sum(1 for _, c in device.lines if (c.left, c.right) == (71, 71)) >= 6  # ~ every 100 ms
    assert wait_until(lambda: device.events[-1].why == "watchdog", timeout=2)
    last_line = device.lines[-1][0]
    assert 0.5 <= device.events[-1].t - last_line < 0.6
    assert (device.left, device.right) == (90, 90)
    bridge.close()


def test_bridge_error_lines_are_counted(devices, caplog):
    device = ServoBridgeDevice()
    devices(device)
    bridge = ServoBridge(device.path)
    bridge.open()
    bridge.link.device.write(b"M,070,070*00\n")  # line noise on the way to the bridge
    assert wait_until(lambda: (bridge.service(), bridge.errors)[1] == 1)
    assert "dropped a line" in caplog.text
    bridge.close()


def test_sabertooth_simple_bytes_on_the_wire_and_its_warning(devices, caplog):
    device = SabertoothSimpleDevice()
    devices(device)
    motors = SabertoothSimple(device.path, baud=38400, left_motor=2)
    motors.open()
    assert [r.getMessage() for r in caplog.records if "no watchdog" in r.getMessage()] == [SabertoothSimple.WARNING]
    assert "\n" not in SabertoothSimple.WARNING
    motors.command(70, 95)  # left on motor 2: forward 14; right (motor 1) 95 is inside the deadband
    motors.stop()
    motors.close()
    assert wait_until(lambda: len(device.bytes) >= 5)
    assert [b for _, b in device.bytes][:4] == [0, 192 + 14, 64, 0]
    assert device.speed == {1: 0, 2: 0}


def test_sabertooth_simple_refuses_a_baud_it_does_not_have():
    with pytest.raises(PortError, match="baud 115200"):
        SabertoothSimple("/dev/null", baud=115200)


def test_unplugged_motor_port_is_survived_and_the_first_frame_after_reconnect_is_stop(tmp_path, devices, caplog):
    device = ServoBridgeDevice(link=tmp_path / "motors")
    devices(device)
    bridge = ServoBridge(device.path)
    bridge.link.backoff = (0.05, 0.2)
    bridge.open()
    bridge.command(70, 70)
    assert wait_until(lambda: device.left == 70)
    device.unplug()
    assert wait_until(lambda: (bridge.service(), not bridge.link.up)[1], timeout=1)  # the keepalive write fails
    assert "lost" in caplog.text
    bridge.command(60, 60)  # the tree keeps deciding; nothing raises
    device.plug()
    received_before = len(device.pty.received)
    assert wait_until(lambda: (bridge.service(), bridge.link.up)[1], timeout=3)
    assert wait_until(lambda: (bridge.service(), device.left == 60)[1], timeout=2)  # the keepalive resumes it
    after = bytes(device.pty.received[received_before:])
    assert after.startswith(sb.STOP)
    bridge.close()


def test_after_a_host_stall_past_the_watchdog_the_first_line_is_the_stop(devices):
    device = ServoBridgeDevice()
    devices(device)
    bridge = ServoBridge(device.path)
    bridge.open()
    bridge.command(71, 71)
    time.sleep(0.7)  # the host stalled: the bridge's watchdog stopped the servos
    assert wait_until(lambda: device.events[-1].why == "watchdog")
    before = len(device.lines)
    bridge.service()
    assert wait_until(lambda: len(device.lines) > before)
    assert device.lines[before][1] == sb.Command(90, 90, stop=True)  # not the 71/71 decided before the stall
    t0 = time.monotonic()
    while time.monotonic() - t0 < 0.2:
        bridge.service()
        time.sleep(0.02)
    assert (device.left, device.right) == (71, 71)  # the tree's command at the next keepalive
    bridge.close()


def test_a_bridge_that_restarts_gets_the_command_again_at_once(devices):
    device = ServoBridgeDevice()
    devices(device)
    # A keepalive of 0.4 s (inside the sketch's watchdog) tells "at once" from "at the next keepalive" by more than
    # a loaded machine's scheduling delay; at the default 100 ms, a 109 ms answer failed CI once.
    bridge = ServoBridge(device.path, keepalive=0.4)
    bridge.open()
    bridge.command(72, 72)
    assert wait_until(lambda: (device.left, device.right) == (72, 72))
    written = len(device.lines)
    bridge.command(72, 72)  # just written: the next keepalive is 400 ms away
    # The device records that line on its own thread: wait for it, or the resend could be taken for it
    # and the keepalive after it for the resend (a 409 ms "resend" failed CI once).
    assert wait_until(lambda: len(device.lines) > written)
    before = len(device.lines)
    t0 = time.monotonic()
    with device.lock:
        device.pty.write(sb.READY_LINE)  # a brown-out: the sketch starts again and says so
    assert wait_until(lambda: (bridge.service(), len(device.lines) > before)[1], timeout=1)
    assert device.lines[before][1] == sb.Command(72, 72)
    assert device.lines[before][0] - t0 < 0.2  # at once, not at the next keepalive
    bridge.close()
