"""Motor drivers: the MotorSink that MotorsOut writes, on a real serial port.

MotorsOut writes only when a command changes, so each driver resends its
current frame as a keepalive from :meth:`SerialMotors.service` (the control
loop calls it every tick): the servo bridge's watchdog stops the servos when
the host is silent for 500 ms, a Sabertooth in Packetized Serial stops on
its serial timeout (set to 500 ms at connect), and a resent frame also
restores the command after a controller brown-out. ``stop()`` writes the
controller's own stop at once. A write error means the port is gone: one
log line, a last stop on the failing port, close, reconnect with backoff
(the controller's watchdog stops the motors meanwhile), and after
reconnecting the first frame written is the stop. Only Simplified Serial
(``sabertooth-simple``) has no watchdog: it warns at start.
"""

from __future__ import annotations

import logging
import time
from typing import Any, Callable

import serial

from rowpilot.hardware.link import Link
from rowpilot.hardware.ports import PORT_ERRORS, PortError, close_quietly, open_port, read_available, reason
from rowpilot.core.wire import sabertooth as st
from rowpilot.core.wire import sabertooth_simple as sts
from rowpilot.core.wire import servo_bridge as sb

log = logging.getLogger("rowpilot.hardware")

KEEPALIVE_S = 0.1


class SerialMotors:
    """Base of the motor drivers: keeps the current frame, writes it, resends it as a keepalive."""

    name = "motors"
    stop_frame = b""
    watchdog = 0.5  # seconds of silence after which the controller has stopped on its own

    def __init__(self, url: str, baud: int, keepalive: float = KEEPALIVE_S, clock: Callable[[], float] = time.monotonic) -> None:
        self.url = url
        self.baud = baud
        self.keepalive = keepalive
        self.clock = clock
        self.link: Link[serial.SerialBase] = Link(f"motors {url}", self._connect, self._disconnect, farewell=self._farewell)
        self.link.on_change.append(self._link_changed)
        self.frame = self.stop_frame  # what the controller should be doing now
        self.last_write = float("-inf")
        self.writes = 0

    def open(self) -> None:
        self.link.open()
        self._write(self.stop_frame)

    # MotorSink
    def command(self, left: int, right: int) -> None:
        self.frame = self.encode(left, right)
        self._write(self.frame)

    def stop(self) -> None:
        self.frame = self.stop_frame
        self._write(self.stop_frame)

    def service(self) -> None:
        """Resend the current frame if the keepalive period passed; drain what the controller says.

        After a silence longer than the controller's watchdog (the host was
        stopped or starved) the controller has stopped on its own, and a
        keepalive must not restart it on a decision made before the stall:
        the frame written then is the stop, and the tree's command follows
        at the next keepalive, by when the tree has ticked on fresh inputs.
        """
        port = self.link.current()
        if port is None:
            return
        silent = self.clock() - self.last_write
        if silent >= self.keepalive:
            self._write(self._keepalive_prefix() + (self.stop_frame if silent > self.watchdog else self.frame))
        self._drain()

    def _keepalive_prefix(self) -> bytes:
        """Bytes to send ahead of a keepalive frame (a controller setting to refresh)."""
        return b""

    def close(self) -> None:
        """Stop, wait until the stop has left the port, then close it."""
        self.stop()
        port = self.link.current()
        if port is not None:
            try:
                port.flush()
            except PORT_ERRORS:
                pass
        self.link.close()

    def encode(self, left: int, right: int) -> bytes:
        raise NotImplementedError

    def _write(self, frame: bytes) -> None:
        port = self.link.current()
        if port is None:
            return
        try:
            # No drain here: the kernel sends the bytes at once either way, and at 9600 baud
            # waiting for two packets to leave (tcdrain) would hold the tick for 8 ms.
            port.write(frame)
        except PORT_ERRORS as exc:
            self.link.lost(exc)
            return
        self.last_write = self.clock()
        self.writes += 1

    def _drain(self) -> None:
        pass

    def _link_changed(self, up: bool) -> None:
        if up:
            # A reconnected controller starts from stop; the tree's command follows at the next keepalive.
            self._write(self.stop_frame)
            self.last_write = self.clock()

    def _connect(self) -> serial.SerialBase:
        return open_port(self.url, self.baud, self.name)

    def _farewell(self, port: serial.SerialBase) -> None:
        """The stop on a port that failed, before it is closed (it may still reach the controller)."""
        port.write(self.stop_frame)
        port.flush()

    def _disconnect(self, port: serial.SerialBase) -> None:
        close_quietly(port)


class ServoBridge(SerialMotors):
    """Two R/C servo signals from a microcontroller running ``firmware/servo_bridge``.

    The protocol is in :mod:`rowpilot.core.wire.servo_bridge`. Opening the port
    resets most Arduinos, so connecting waits for the sketch's ready line
    (``ready_timeout``), then asks once with ``?`` for boards that do not reset.
    """

    name = "servo-bridge"
    stop_frame = sb.STOP
    watchdog = sb.WATCHDOG_S

    def __init__(self, url: str, baud: int = sb.BAUD, ready_timeout: float = 3.0, **kwargs: Any) -> None:
        self.ready_timeout = ready_timeout
        self.errors = 0
        self._rx = b""
        super().__init__(url, baud, **kwargs)

    def encode(self, left: int, right: int) -> bytes:
        return sb.encode_command(min(max(left, 0), 180), min(max(right, 0), 180))

    def _connect(self) -> serial.SerialBase:
        port = super()._connect()
        try:
            self._await_ready(port)
        except BaseException:
            close_quietly(port)
            raise
        return port

    def _await_ready(self, port: serial.SerialBase) -> None:
        deadline = time.monotonic() + self.ready_timeout
        asked = False
        seen = b""
        while True:
            now = time.monotonic()
            if now >= deadline:
                if asked:
                    raise PortError(f"servo-bridge on {self.url}: no ready line within {self.ready_timeout + 0.5:g} s (is the sketch loaded?)")
                port.write(sb.HELLO)  # a board that did not reset on open answers this
                port.flush()
                asked = True
                deadline = now + 0.5
            seen = (seen + read_available(port))[-256:]
            if sb.READY_PREFIX in seen:
                return
            time.sleep(0.005)

    def _drain(self) -> None:
        port = self.link.device
        if port is None:
            return
        try:
            data = read_available(port)
        except PORT_ERRORS as exc:
            self.link.lost(exc)
            return
        if not data:
            return
        lines = (self._rx + data).split(b"\n")
        self._rx = lines.pop()[-64:]
        for line in lines:
            if line.startswith(b"E"):
                self.errors += 1
                log.warning("servo-bridge: the bridge dropped a line: %s", line.decode("ascii", "replace").strip())
            elif line.startswith(sb.READY_PREFIX):
                log.warning("servo-bridge: the bridge restarted; resending the command")
                self.last_write = self.clock() - self.keepalive  # due now (not a stall: the host never stopped)


class Sabertooth(SerialMotors):
    """A Dimension Engineering Sabertooth in Packetized Serial mode (:mod:`rowpilot.core.wire.sabertooth`).

    Each connection starts with the autobaud byte, the serial timeout
    (command 14, ``timeout`` seconds, at most 0.5) and the stop; after that
    each tread is one independent motor command (0/1 motor 1, 4/5 motor 2)
    at ``address``, both resent every ``keepalive``. The timeout setting is
    resent with the first keepalive after each :data:`SETTINGS_EVERY_S`, so
    a setting lost to line noise is back within a second. (A controller that
    restarts needs the autobaud byte again, which only a reconnect sends: until
    then it ignores every packet, and the motors stay stopped.)
    ``left_motor`` says which motor (1 or 2) is the left tread; servo
    commands within ``deadband`` of 90 are a stop.
    """

    name = "sabertooth"
    SETTINGS_EVERY_S = 1.0

    def __init__(
        self,
        url: str,
        baud: int = st.DEFAULT_BAUD,
        address: int = st.DEFAULT_ADDRESS,
        timeout: float = st.DEFAULT_TIMEOUT_S,
        left_motor: int = 1,
        deadband: int = st.DEFAULT_DEADBAND,
        **kwargs: Any,
    ) -> None:
        if baud not in st.BAUDS:
            raise PortError(f"sabertooth: baud {baud} is not one Packetized Serial supports ({', '.join(map(str, st.BAUDS))})")
        if address not in st.ADDRESSES:
            raise PortError(f"sabertooth: address must be 128-135 (DIP switches 4-6), got {address}")
        if not 0 < timeout <= st.MAX_TIMEOUT_S:
            raise PortError(f"sabertooth: serial timeout must be above 0 and at most {st.MAX_TIMEOUT_S:g} s, got {timeout:g}")
        if left_motor not in (1, 2):
            raise PortError(f"sabertooth: left motor must be 1 or 2, got {left_motor}")
        self.address = address
        self.timeout = self.watchdog = timeout
        self.left_motor = left_motor
        self.deadband = deadband
        self.stop_frame = st.stop_frames(address)
        self.settings_frame = st.timeout_frame(address, timeout)
        super().__init__(url, baud, **kwargs)
        self.last_settings = float("-inf")

    def encode(self, left: int, right: int) -> bytes:
        right_motor = 3 - self.left_motor
        return st.motor_frame(self.address, self.left_motor, st.servo_to_speed(left, self.deadband)) + st.motor_frame(
            self.address, right_motor, st.servo_to_speed(right, self.deadband)
        )

    def _keepalive_prefix(self) -> bytes:
        if self.clock() - self.last_settings < self.SETTINGS_EVERY_S:
            return b""
        self.last_settings = self.clock()
        return self.settings_frame

    def _connect(self) -> serial.SerialBase:
        port = super()._connect()
        try:
            # Autobaud first (the controller ignores everything before it), then its watchdog, then the stop.
            port.write(bytes((st.AUTOBAUD,)) + self.settings_frame + self.stop_frame)
            port.flush()
        except PORT_ERRORS as exc:
            close_quietly(port)
            raise PortError(f"sabertooth: cannot write to {self.url}: {reason(exc)}") from None
        self.last_settings = self.clock()
        return port


class SabertoothSimple(SerialMotors):
    """A Sabertooth in Simplified Serial mode (:mod:`rowpilot.core.wire.sabertooth_simple`): no watchdog.

    ``left_motor`` says which of the controller's motors (1 or 2) is the left
    tread. Servo commands within ``deadband`` of 90 are a stop. The mode has
    no serial timeout, so a host that dies leaves the motors at their last
    speed: :meth:`open` says so in one warning line.
    """

    name = "sabertooth-simple"
    stop_frame = bytes((sts.STOP_BOTH,))
    WARNING = (
        "sabertooth-simple: Simplified Serial has no watchdog: if rowpilot dies or the cable is pulled the motors keep "
        "their last speed; set the controller to Packetized Serial and use --motors sabertooth"
    )

    def __init__(self, url: str, baud: int = sts.DEFAULT_BAUD, left_motor: int = 1, deadband: int = sts.DEFAULT_DEADBAND, **kwargs: Any) -> None:
        if baud not in sts.BAUDS:
            raise PortError(f"sabertooth-simple: baud {baud} is not one the controller supports ({', '.join(map(str, sts.BAUDS))})")
        if left_motor not in (1, 2):
            raise PortError(f"sabertooth-simple: left motor must be 1 or 2, got {left_motor}")
        self.left_motor = left_motor
        self.deadband = deadband
        super().__init__(url, baud, **kwargs)

    def open(self) -> None:
        log.warning("%s", self.WARNING)
        super().open()

    def encode(self, left: int, right: int) -> bytes:
        right_motor = 3 - self.left_motor
        return bytes((sts.servo_to_byte(left, self.left_motor, self.deadband), sts.servo_to_byte(right, right_motor, self.deadband)))


MOTOR_DRIVERS: dict[str, type[SerialMotors]] = {"servo-bridge": ServoBridge, "sabertooth": Sabertooth, "sabertooth-simple": SabertoothSimple}
