"""The servo-bridge line protocol: the host sets two servo angles on a microcontroller.

ASCII lines, 115200 8N1, each ending in ``\\n`` (a ``\\r`` before it is ignored),
each carrying a checksum: ``BODY*HH`` where HH is the XOR of the BODY bytes in
two upper-case hex digits (as NMEA does), so line noise cannot move a motor.

Host -> bridge:

=================  =========================================================
``M,LLL,RRR*HH``   set the left and right servo angles, 0-180, three digits
``S*53``           stop: both servos to the stop angle (90 = 1500 µs)
``?*3F``           hello: the bridge answers with its ready line
=================  =========================================================

Bridge -> host:

=====================  ====================================================
``READY servo-bridge 1``  after boot (opening the port resets most Arduinos) and on ``?``
``E <reason>``            a line it dropped (bad checksum, bad angle, too long)
=====================  ====================================================

The bridge's watchdog writes the stop angle to both servos when no valid line
arrives for 500 ms, so the host resends the current command as a keepalive
(rowpilot.hardware sends one every 100 ms). The sketch is
``rowpilot/hardware/firmware/servo_bridge/servo_bridge.ino``;
:class:`BridgeParser` below is its logic, line for line, for the emulator.
"""

from __future__ import annotations

from dataclasses import dataclass

BAUD = 115200
STOP_ANGLE = 90
WATCHDOG_S = 0.5
READY_PREFIX = b"READY servo-bridge"
READY_LINE = READY_PREFIX + b" 1\n"
MAX_LINE = 32  # the sketch's line buffer


def checksum(body: bytes) -> int:
    c = 0
    for b in body:
        c ^= b
    return c


def frame(body: bytes) -> bytes:
    return b"%s*%02X\n" % (body, checksum(body))


def encode_command(left: int, right: int) -> bytes:
    if not (0 <= left <= 180 and 0 <= right <= 180):
        raise ValueError(f"servo angles must be 0..180, got {left}, {right}")
    return frame(b"M,%03d,%03d" % (left, right))


STOP = frame(b"S")
HELLO = frame(b"?")


@dataclass(frozen=True)
class Command:
    """What the bridge did with one line: set angles (``stop`` when it was ``S``), or answered hello."""

    left: int
    right: int
    stop: bool = False
    hello: bool = False


class BridgeParser:
    """The sketch's line parser: bytes from the host in, commands and error lines out."""

    def __init__(self) -> None:
        self._line = bytearray()
        self._overflow = False
        self.errors: list[bytes] = []  # the E lines the sketch would send back

    def feed(self, data: bytes) -> list[Command]:
        out: list[Command] = []
        for byte in data:
            if byte == 0x0A:
                if self._overflow:
                    self.errors.append(b"E too long\n")
                else:
                    cmd = self._parse(bytes(self._line))
                    if cmd is not None:
                        out.append(cmd)
                self._line.clear()
                self._overflow = False
            elif byte == 0x0D:
                continue
            elif len(self._line) < MAX_LINE:
                self._line.append(byte)
            else:
                self._overflow = True
        return out

    def _parse(self, line: bytes) -> Command | None:
        star = line.rfind(b"*")
        if star < 0 or len(line) - star != 3:
            self.errors.append(b"E no checksum\n")
            return None
        body, given = line[:star], line[star + 1 :]
        try:
            if int(given, 16) != checksum(body):
                raise ValueError
        except ValueError:
            self.errors.append(b"E checksum\n")
            return None
        if body == b"S":
            return Command(STOP_ANGLE, STOP_ANGLE, stop=True)
        if body == b"?":
            return Command(-1, -1, hello=True)
        parts = body.split(b",")
        if len(parts) == 3 and parts[0] == b"M" and all(len(p) == 3 and p.isdigit() for p in parts[1:]):
            left, right = int(parts[1]), int(parts[2])
            if left <= 180 and right <= 180:
                return Command(left, right)
        self.errors.append(b"E bad command\n")
        return None
