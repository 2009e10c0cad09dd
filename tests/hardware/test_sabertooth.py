"""The Packetized Serial Sabertooth driver against the byte-exact emulator on a pseudo-terminal.

What the controller sees and when: the connect sequence, the frames, the
keepalive cadence, the serial timeout as the controller applies it, noise.
"""

from __future__ import annotations

import time

import pytest
import serial

from rowpilot.hardware.emulators import SabertoothDevice
from rowpilot.hardware.motors import Sabertooth
from rowpilot.hardware.ports import PortError
from rowpilot.core.wire import sabertooth as st

from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

CONNECT = bytes((st.AUTOBAUD,)) + st.frame(128, st.SERIAL_TIMEOUT, 5) + st.stop_frames(128)


def motor_packets(device: SabertoothDevice) -> list[tuple[float, st.Packet]]:
    return [(t, p) for t, p in device.packets if p.command in (0, 1, 4, 5)]


def test_connect_sends_autobaud_then_the_timeout_then_the_stop_byte_for_byte(devices):
    device = SabertoothDevice()
    devices(device)
    motors = Sabertooth(device.path, left_motor=2)
    motors.open()
    assert wait_until(lambda: device.timeout == 0.5)
    motors.command(70, 95)  # left on motor 2: forward 28; right (motor 1) 95 is inside the deadband
    motors.command(110, 0)  # left backward 28, right full forward
    motors.stop()
    motors.close()
    expected = (
        CONNECT
        + st.stop_frames(128)  # open() writes the stop once more
        + st.frame(128, 4, 28) + st.frame(128, 0, 0)
        + st.frame(128, 5, 28) + st.frame(128, 0, 127)
        + st.stop_frames(128)  # stop()
        + st.stop_frames(128)  # close(): stop, then close
    )
    # Every byte written, before comparing: the emulator's reader may still be behind the close (40 bytes after CONNECT).
    assert wait_until(lambda: len(device.pty.received) >= len(expected))
    assert bytes(device.pty.received) == expected
    assert device.parser.before_autobaud == 0 and device.bad_checksum == 0
    # Each packet takes effect as it arrives (motor 2's frame first: it is the left tread).
    assert [(e.m1, e.m2) for e in device.events] == [(0, 28), (0, -28), (127, -28), (0, -28), (0, 0)]


def test_the_address_selects_the_controller(devices):
    ours, other = SabertoothDevice(address=131), SabertoothDevice(address=128)
    devices(ours, other)
    motors = Sabertooth(ours.path, address=131)
    motors.open()
    motors.command(0, 0)
    assert wait_until(lambda: ours.speed == {1: 127, 2: 127})
    assert bytes(ours.pty.received).startswith(bytes((st.AUTOBAUD,)) + st.frame(131, 14, 5))
    motors.close()
    assert wait_until(lambda: ours.speed == {1: 0, 2: 0})
    wire = bytes(ours.pty.received)
    # The same bytes on a line shared with a controller at 128: it ignores every packet.
    shared = serial.serial_for_url(other.path, baudrate=9600)
    shared.write(wire)
    shared.flush()
    assert wait_until(lambda: other.other_address == (len(wire) - 1) // 4)
    assert other.speed == {1: 0, 2: 0} and other.timeout == 0 and other.packets == []
    shared.close()


@pytest.mark.parametrize("kwargs, message", [({"address": 127}, "address must be 128-135"), ({"address": 136}, "address must be 128-135"),
                                             ({"timeout": 0.6}, "at most 0.5 s"), ({"timeout": 0}, "above 0"), ({"baud": 4800}, "baud 4800"),
                                             ({"left_motor": 3}, "left motor")])
def test_settings_the_controller_cannot_take_are_one_line_errors(kwargs, message):
    with pytest.raises(PortError, match=message):
        Sabertooth("/dev/null", **kwargs)


def test_keepalive_resends_the_command_every_100_ms_and_the_timeout_setting_every_second(devices):
    device = SabertoothDevice()
    devices(device)
    motors = Sabertooth(device.path)
    motors.open()
    motors.command(70, 70)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 2.2:  # ticks that never change the command, at 50 Hz
        motors.service()
        time.sleep(0.02)
    motors.close()
    assert wait_until(lambda: device.events and device.events[-1].m1 == 0)
    assert not any(e.why == "timeout" for e in device.events)
    drive = [t for t, p in motor_packets(device) if p == st.Packet(128, 0, 28)]
    gaps = [b - a for a, b in zip(drive, drive[1:])]
    assert len(drive) >= 18 and max(gaps) < 0.15 and min(gaps) > 0.08  # every 100 ms (+ one 20 ms tick)
    settings = [t for t, p in device.packets if p.command == st.SERIAL_TIMEOUT]
    assert len(settings) == 3  # at connect, then with the first keepalives after 1 s and 2 s
    assert all(0.99 < b - a < 1.15 for a, b in zip(settings, settings[1:]))


def test_after_a_host_stall_past_the_timeout_the_first_keepalive_is_the_stop(devices):
    # A host stopped or starved for longer than the controller's timeout: the controller stopped on its
    # own, and the keepalive of a command decided before the stall must not restart it.
    device = SabertoothDevice()
    devices(device)
    motors = Sabertooth(device.path)
    motors.open()
    motors.command(70, 70)
    for _ in range(10):
        motors.service()
        time.sleep(0.02)
    time.sleep(0.7)  # the stall
    assert wait_until(lambda: device.events[-1].why == "timeout")
    before = len(device.packets)
    resumed = time.monotonic()
    motors.service()
    assert wait_until(lambda: len(device.packets) > before)
    first = [p for _, p in device.packets[before:] if p.command != st.SERIAL_TIMEOUT][:2]
    assert first == [st.Packet(128, 0, 0), st.Packet(128, 4, 0)]
    while time.monotonic() - resumed < 0.25:  # the tree still says 70/70: the next keepalive carries it
        motors.service()
        time.sleep(0.02)
    drive = [t for t, p in device.packets[before:] if p == st.Packet(128, 0, 28)]
    assert drive and drive[0] - resumed >= 0.09
    motors.close()


def test_silence_trips_the_controllers_serial_timeout_and_a_new_command_restarts_it(devices):
    device = SabertoothDevice()
    devices(device)
    motors = Sabertooth(device.path)
    motors.open()
    motors.command(60, 60)
    assert wait_until(lambda: device.speed == {1: 42, 2: 42})
    last = device.packets[-1][0]
    assert wait_until(lambda: device.events[-1].why == "timeout", timeout=2)  # nobody calls service(): the host is silent
    assert 0.5 <= device.events[-1].t - last < 0.52
    assert device.speed == {1: 0, 2: 0}
    motors.command(60, 60)
    assert wait_until(lambda: device.speed == {1: 42, 2: 42})
    motors.close()


def test_a_controller_without_the_timeout_set_drives_on_when_the_host_is_silent(devices):
    # What the serial timeout is for: the emulator, like the controller, keeps the last speed when it is off.
    device = SabertoothDevice()
    devices(device)
    motors = Sabertooth(device.path)
    motors.open()
    motors.link.device.write(st.timeout_frame(128, 0) + st.motor_frame(128, 1, 40))
    assert wait_until(lambda: device.speed[1] == 40 and device.timeout == 0)
    time.sleep(0.8)
    assert device.speed[1] == 40
    motors.close()


def test_bad_checksums_and_other_addresses_are_ignored_and_counted(devices):
    device = SabertoothDevice()
    devices(device)
    motors = Sabertooth(device.path)
    motors.open()
    motors.command(70, 70)
    assert wait_until(lambda: device.speed == {1: 28, 2: 28})
    port = motors.link.device
    port.write(bytes((128, 1, 127, 5)))  # full reverse with a wrong checksum (0 is right): line noise
    port.write(st.frame(129, 1, 127))  # a good packet for another controller
    port.write(b"\x05\x06")  # stray bytes
    motors.command(71, 71)
    assert wait_until(lambda: device.speed == {1: 27, 2: 27})
    assert device.bad_checksum == 1 and device.other_address == 1 and device.parser.stray == 2
    assert all(e.m1 >= 0 for e in device.events)  # the bad frame never drove backwards
    motors.close()


def test_unplugged_port_the_controller_stops_on_its_timeout_and_the_reconnect_starts_with_autobaud(tmp_path, devices, caplog):
    device = SabertoothDevice(link=tmp_path / "motors")
    devices(device)
    motors = Sabertooth(device.path)
    motors.link.backoff = (0.05, 0.2)
    motors.open()
    motors.command(70, 70)
    assert wait_until(lambda: (motors.service(), device.speed == {1: 28, 2: 28})[1])
    unplugged = time.monotonic()
    device.unplug()
    assert wait_until(lambda: (motors.service(), time.sleep(0.005), not motors.link.up)[2], timeout=1)
    assert "lost" in caplog.text
    # The host keeps ticking; the controller hears nothing and stops on its own.
    assert wait_until(lambda: (motors.service(), device.speed == {1: 0, 2: 0})[1], timeout=1)
    assert device.events[-1].why == "timeout" and device.events[-1].t - unplugged <= 0.52
    received_before = len(device.pty.received)
    device.plug()
    assert wait_until(lambda: (motors.service(), motors.link.up)[1], timeout=3)
    assert wait_until(lambda: (motors.service(), device.speed == {1: 28, 2: 28})[1], timeout=2)  # the keepalive resumes it
    assert bytes(device.pty.received[received_before:]).startswith(CONNECT)
    motors.close()


def test_run_refuses_an_address_outside_128_135_in_one_line(capsys):
    from rowpilot.app.cli import main

    assert main(["run", "--lidar", "ascii:/dev/x", "--motors", "sabertooth:/dev/y", "--sabertooth-address", "140"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "address must be 128-135" in err
