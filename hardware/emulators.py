"""Device emulators on pseudo-terminals, speaking each protocol byte for byte.

``rowpilot sim serve`` exposes the simulated robot through these, and the
hardware tests drive the real drivers against them. Each emulator is polled:
``poll(now)`` reads what the host wrote, answers it, and sends whatever the
device would have sent by ``now``. :class:`DeviceThread` polls a set of them in
real time for tests; sim serve polls them from its own loop.

A LIDAR emulator takes a *measurement source*: a callable ``source(now)`` that
returns the ``(angle_ccw, mm)`` measurements the sensor made since its last
call (0 mm = no return). :class:`SpinningScan` is a simple one for tests.
"""

from __future__ import annotations

import random
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from rowpilot.hardware.pty_device import PtyDevice
from rowpilot.core.wire import flag_line
from rowpilot.core.wire import rplidar as rp
from rowpilot.core.wire import sabertooth as st
from rowpilot.core.wire import sabertooth_simple as sts
from rowpilot.core.wire import servo_bridge as sb
from rowpilot.core.wire.lidar_ascii import encode as ascii_packet

MeasurementSource = Callable[[float], list[tuple[int, int]]]


class SpinningScan:
    """A sensor turning at ``rate`` measurements a second, one degree apart, ``distance(angle)`` mm each.

    ``angle_of(k)`` is the angle of measurement k (k % 360 for a sound
    sensor); tests assign a broken one mid-run (``lambda k: 90``, a stuck
    encoder; ``lambda k: k % 180``, half a turn). None sends nothing for k.
    """

    def __init__(self, distance: Callable[[int], int], rate: float = 3600.0, start: float | None = None,
                 angle_of: Callable[[int], int | None] | None = None) -> None:
        self.distance = distance
        self.rate = rate
        self.t0 = start
        self.sent = 0
        self.angle_of: Callable[[int], int | None] = angle_of or (lambda k: k % 360)

    def __call__(self, now: float) -> list[tuple[int, int]]:
        if self.t0 is None:
            self.t0 = now
        due = int((now - self.t0) * self.rate)
        angles = [self.angle_of(i) for i in range(self.sent, due)]
        out = [(a % 360, self.distance(a % 360)) for a in angles if a is not None]
        self.sent = max(self.sent, due)
        return out


class LineNoise:
    """Random bytes at ``baud`` (8N1: baud/10 bytes a second), seeded: line noise, or a sensor at the wrong baud."""

    def __init__(self, baud: int = 115200, seed: int = 0) -> None:
        self.rate = baud / 10.0
        self.rng = random.Random(seed)
        self.t0: float | None = None
        self.sent = 0

    def __call__(self, now: float) -> bytes:
        if self.t0 is None:
            self.t0 = now
        due = int((now - self.t0) * self.rate)
        n, self.sent = max(0, due - self.sent), max(self.sent, due)
        return self.rng.randbytes(n)


class Emulator:
    """Base: one pty, polled."""

    def __init__(self, link: str | Path | None = None) -> None:
        self.pty = PtyDevice(link)
        self.lock = threading.Lock()
        self.garbage = b""  # bytes to send once, before the next frames (tests inject line noise)

    @property
    def path(self) -> str:
        return self.pty.path

    def poll(self, now: float) -> None:
        raise NotImplementedError

    def inject(self, data: bytes) -> None:
        with self.lock:
            self.garbage += data

    def _send(self, data: bytes) -> None:
        if self.garbage:
            data, self.garbage = self.garbage + data, b""
        self.pty.write(data)

    def unplug(self) -> None:
        with self.lock:
            self.pty.unplug()

    def plug(self) -> None:
        with self.lock:
            self.pty.plug()

    def close(self) -> None:
        with self.lock:
            self.pty.close()


class AsciiLidarDevice(Emulator):
    """The seed's LIDAR bridge: streams ``A,ddd,dddd,Z`` packets whenever a host is connected."""

    def __init__(self, source: MeasurementSource, link: str | Path | None = None, silent: bool = False) -> None:
        super().__init__(link)
        self.source = source
        self.silent = silent  # a bridge that never sends
        self.noise: Callable[[float], bytes] | None = None  # when set, the line carries this instead (LineNoise)
        self.packets = 0

    def poll(self, now: float) -> None:
        with self.lock:
            self.pty.read()
            measurements = self.source(now)
            noise = self.noise(now) if self.noise is not None else None
            if self.silent or not self.pty.host_connected:
                return
            if noise is not None:
                self._send(noise)
                return
            self._send(b"".join(ascii_packet(a, d) for a, d in measurements))
            self.packets += len(measurements)


class RplidarDevice(Emulator):
    """An RPLIDAR A1: answers STOP, RESET, GET_INFO, GET_HEALTH and SCAN as the protocol says.

    ``answers=False`` makes a sensor that never answers; ``health`` sets what
    GET_HEALTH reports. Scan samples mirror the source's counter-clockwise
    angles to the sensor's clockwise ones, quality 0 on no return, and set
    the start flag on the first sample of each turn. ``silent`` stops the
    samples (the requests are still answered); ``noise`` (a :class:`LineNoise`)
    replaces them with what it returns while scanning.
    """

    INFO = rp.Info(model=0x18, firmware=(1, 29), hardware=7, serial=bytes(range(16)))

    def __init__(self, source: MeasurementSource, link: str | Path | None = None, answers: bool = True, health: rp.Health = rp.Health(0, 0)) -> None:
        super().__init__(link)
        self.source = source
        self.answers = answers
        self.health = health
        self.scanning = False
        self.silent = False
        self.noise: Callable[[float], bytes] | None = None
        self.requests: list[int] = []
        self.samples = 0
        self._rx = b""
        self._last_cw: int | None = None

    def poll(self, now: float) -> None:
        with self.lock:
            was_connected = self.pty.host_connected
            self._rx += self.pty.read()
            self._handle_requests()
            if was_connected and not self.pty.host_connected:
                self.scanning = False
                self._rx = b""
            measurements = self.source(now)
            noise = self.noise(now) if self.noise is not None else None
            if self.scanning and self.pty.host_connected and not self.silent:
                if noise is not None:
                    self._send(noise)
                    return
                self._send(b"".join(self._sample(a, d) for a, d in measurements))
                self.samples += len(measurements)

    def _sample(self, angle_ccw: int, mm: int) -> bytes:
        cw = (360 - angle_ccw) % 360
        # The first sample of each turn: where the angle wraps, whichever way the source turns.
        start = self._last_cw is not None and abs(cw - self._last_cw) > 180
        self._last_cw = cw
        return rp.encode_sample(cw, mm, quality=0 if mm == 0 else 47, start=start)

    def _handle_requests(self) -> None:
        while self._rx:
            if self._rx[0] != rp.SYNC:
                self._rx = self._rx[1:]
                continue
            if len(self._rx) < 2:
                return
            cmd = self._rx[1]
            size = 2
            if cmd & 0x80:  # a request with payload: size byte, payload, checksum
                if len(self._rx) < 3 or len(self._rx) < 4 + self._rx[2]:
                    return
                size = 4 + self._rx[2]
            self._rx = self._rx[size:]
            self.requests.append(cmd)
            if self.answers:
                self._answer(cmd)

    def _answer(self, cmd: int) -> None:
        if cmd in (rp.STOP, rp.RESET):
            self.scanning = False
        elif cmd == rp.GET_HEALTH:
            self._send(rp.HEALTH_DESCRIPTOR.encode() + self.health.encode())
        elif cmd == rp.GET_INFO:
            self._send(rp.INFO_DESCRIPTOR.encode() + self.INFO.encode())
        elif cmd in (rp.SCAN, rp.FORCE_SCAN):
            self._send(rp.SCAN_DESCRIPTOR.encode())
            self.scanning = True
            self._last_cw = None


@dataclass(frozen=True)
class ServoEvent:
    """The servo outputs changed at ``t`` (seconds, the emulator's clock) for ``why``."""

    t: float
    left: int
    right: int
    why: str  # "command", "stop", "watchdog", "boot"


class ServoBridgeDevice(Emulator):
    """The servo-bridge sketch: ready line on connect, commands, ``?``, and the 500 ms watchdog.

    ``boot_time`` is how long the "Arduino" takes to start after the host
    opens the port (an Uno's bootloader takes about 1.6 s); ``answers=False``
    makes a board with no sketch that never sends its ready line;
    ``resets=False`` a board that does not reset when the port opens (it
    answers only the hello).
    """

    def __init__(self, link: str | Path | None = None, boot_time: float = 0.05, answers: bool = True, watchdog: float = sb.WATCHDOG_S, resets: bool = True) -> None:
        super().__init__(link)
        self.boot_time = boot_time
        self.resets = resets
        self.answers = answers
        self.watchdog = watchdog
        self.parser = sb.BridgeParser()
        self.left = self.right = sb.STOP_ANGLE
        self.events: list[ServoEvent] = []
        self.lines: list[tuple[float, sb.Command]] = []
        self._boot_at: float | None = None
        self._running = False
        self._last_valid = 0.0
        self._timed_out = True

    def poll(self, now: float) -> None:
        with self.lock:
            was_connected = self.pty.host_connected
            data = self.pty.read()
            if self.pty.host_connected and not was_connected:
                if self.resets or self._boot_at is None:  # (a board that never resets boots once)
                    self._boot_at = now + self.boot_time  # opening the port reset the board
                    self._running = False
                    self._set(now, sb.STOP_ANGLE, sb.STOP_ANGLE, "boot")
            if not self._running:
                if self._boot_at is not None and now >= self._boot_at and self.pty.host_connected:
                    self._running = True
                    self._last_valid = now
                    self.parser = sb.BridgeParser()
                    if self.answers and self.resets:
                        self._send(sb.READY_LINE)
                return  # bytes sent while booting are lost, as on the real board
            if not self.answers:
                return
            for cmd in self.parser.feed(data):
                self._last_valid = now
                self._timed_out = False
                self.lines.append((now, cmd))
                if cmd.hello:
                    self._send(sb.READY_LINE)
                else:
                    self._set(now, cmd.left, cmd.right, "stop" if cmd.stop else "command")
            if self.parser.errors:
                self._send(b"".join(self.parser.errors))
                self.parser.errors.clear()
            if not self._timed_out and now - self._last_valid > self.watchdog:
                self._timed_out = True
                self._set(now, sb.STOP_ANGLE, sb.STOP_ANGLE, "watchdog")

    def _set(self, now: float, left: int, right: int, why: str) -> None:
        if (left, right) != (self.left, self.right) or why in ("stop", "watchdog", "boot"):
            self.events.append(ServoEvent(now, left, right, why))
        self.left, self.right = left, right


@dataclass(frozen=True)
class MotorEvent:
    """A Sabertooth's motor outputs changed at ``t``: speeds of motors 1 and 2, and ``why``."""

    t: float
    m1: int
    m2: int
    why: str  # "command", "stop-both", "timeout"


class SabertoothDevice(Emulator):
    """A Sabertooth in Packetized Serial mode (:mod:`rowpilot.core.wire.sabertooth`), byte for byte.

    It ignores everything until the autobaud byte; then it reads 4-byte
    packets, drops bad checksums (``bad_checksum``) and packets for other
    addresses (``other_address``), and obeys commands 0/1, 4/5, 6/7 and 14
    (the serial timeout, off at power-up). When the timeout is set and no
    valid packet has arrived within it, both motors stop (a ``timeout``
    event) until the next motor command. Like the controller, it never
    answers and knows nothing of the host's port: a host that dies or a
    pulled cable just means silence. ``speed`` is -127..127 per motor.
    """

    def __init__(self, link: str | Path | None = None, address: int = st.DEFAULT_ADDRESS) -> None:
        super().__init__(link)
        self.address = address
        self.parser = st.PacketParser()
        self.speed = {1: 0, 2: 0}
        self.timeout = 0.0  # seconds; 0 = off, as at power-up
        self.packets: list[tuple[float, st.Packet]] = []  # valid packets to this address, with when they were read
        self.events: list[MotorEvent] = []
        self.other_address = 0
        self.unknown_commands = 0
        self._last_valid: float | None = None

    @property
    def bad_checksum(self) -> int:
        return self.parser.bad_checksum

    def poll(self, now: float) -> None:
        with self.lock:
            for packet in self.parser.feed(self.pty.read()):
                if packet.address != self.address:
                    self.other_address += 1
                    continue
                self.packets.append((now, packet))
                self._last_valid = now
                self._obey(now, packet)
            if self.timeout and self._last_valid is not None and now - self._last_valid > self.timeout and any(self.speed.values()):
                self._set(now, {1: 0, 2: 0}, "timeout")

    def _obey(self, now: float, packet: st.Packet) -> None:
        cmd, data = packet.command, packet.data
        speed = dict(self.speed)
        if cmd in (st.MOTOR1_FORWARD, st.MOTOR1_BACKWARD):
            speed[1] = data if cmd == st.MOTOR1_FORWARD else -data
        elif cmd in (st.MOTOR2_FORWARD, st.MOTOR2_BACKWARD):
            speed[2] = data if cmd == st.MOTOR2_FORWARD else -data
        elif cmd in (st.MOTOR1_7BIT, st.MOTOR2_7BIT):
            speed[1 if cmd == st.MOTOR1_7BIT else 2] = st.seven_bit_to_speed(data)
        elif cmd == st.SERIAL_TIMEOUT:
            self.timeout = data * st.TIMEOUT_UNIT_S
            return
        else:
            self.unknown_commands += 1  # voltage limits, mixed mode, baud, ramping: not emulated
            return
        self._set(now, speed, "command")

    def _set(self, now: float, speed: dict[int, int], why: str) -> None:
        if speed != self.speed or why != "command":
            self.events.append(MotorEvent(now, speed[1], speed[2], why))
        self.speed = speed


class SabertoothSimpleDevice(Emulator):
    """A Sabertooth in Simplified Serial mode: bytes in, motor speeds (-64..63) out; no answer, no watchdog."""

    def __init__(self, link: str | Path | None = None) -> None:
        super().__init__(link)
        self.speed = {1: 0, 2: 0}
        self.bytes: list[tuple[float, int]] = []
        self.events: list[MotorEvent] = []

    def poll(self, now: float) -> None:
        with self.lock:
            for byte in self.pty.read():
                self.bytes.append((now, byte))
                motor, speed = sts.byte_to_speed(byte)
                before = dict(self.speed)
                if motor is None:
                    self.speed = {1: 0, 2: 0}
                else:
                    self.speed[motor] = speed
                if self.speed != before or motor is None:
                    self.events.append(MotorEvent(now, self.speed[1], self.speed[2], "stop-both" if motor is None else "command"))


class FlagDevice(Emulator):
    """An arm/battery controller: sends the current flag set every ``period`` seconds."""

    def __init__(self, flags: Callable[[], Iterable[str]], link: str | Path | None = None, period: float = 0.1) -> None:
        super().__init__(link)
        self.flags = flags
        self.period = period
        self.silent = False
        self._next = 0.0

    def poll(self, now: float) -> None:
        with self.lock:
            self.pty.read()
            if now >= self._next:
                self._next = now + self.period
                if not self.silent and self.pty.host_connected:
                    self._send(flag_line.encode(self.flags()))


class DeviceThread:
    """Polls emulators every ``interval`` seconds in a background thread (tests)."""

    def __init__(self, *devices: Emulator, interval: float = 0.001) -> None:
        self.devices = list(devices)
        self.interval = interval
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="emulators", daemon=True)

    def __enter__(self) -> "DeviceThread":
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _run(self) -> None:
        while not self._stop.is_set():
            now = time.monotonic()
            for device in self.devices:
                device.poll(now)
            time.sleep(self.interval)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        now = time.monotonic()
        for device in self.devices:
            device.poll(now)  # what the host wrote just before the end
            device.close()
