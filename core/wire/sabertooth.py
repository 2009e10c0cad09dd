"""Dimension Engineering Sabertooth "Packetized Serial": addressed, checksummed frames, and a serial timeout.

The format is the one in the Sabertooth 2x12/2x25/2x32 manuals (mode 4,
"Packetized Serial"). Every packet is four bytes::

    address (128-135, DIP switches 4-6)  command (0-127)  data (0-127)  checksum = (address + command + data) & 0x7F

Only the address byte has its top bit set, so a receiver finds the start of a
frame after line noise. Before the first packet the host sends the autobaud
byte 0xAA (170), from which the controller learns the baud rate (2400, 9600,
19200 or 38400; 115200 on a 2x32). The controller never answers.

The commands rowpilot uses:

- 0 / 1: motor 1 forward / backward, data = speed 0-127 (127 full speed);
- 4 / 5: motor 2 forward / backward, the same;
- 14: serial timeout, data in units of 100 ms (0 = off, the power-up default):
  if no valid packet arrives within it, the controller stops both motors
  until the next valid command. This is the watchdog that stops the tank
  when the host dies (SIGKILL, a pulled cable, a hung host).

Commands 6/7 drive a motor on the 7-bit scale (0 full reverse, 64 stop, 127
full forward) and 8-13 are mixed mode (drive/turn); rowpilot sends neither,
since each tread is one servo command and the independent commands keep the
full 0-127 range in both directions.

rowpilot's motor commands are R/C servo angles (90 stop, lower = forward on
the strawberry tank, 0..180 full scale). :func:`servo_to_speed` maps one to
a signed speed -127..127: inside ``deadband`` of 90 is stop (the original's
rest command 95 must not creep), outside it the speed is proportional to the
distance from 90 (``round(offset * 127 / 90)``), so 70 is 28 forward and 0 is
full forward.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

BAUDS = (2400, 9600, 19200, 38400, 115200)  # 115200: Sabertooth 2x32 only
DEFAULT_BAUD = 9600
AUTOBAUD = 0xAA
ADDRESSES = range(128, 136)
DEFAULT_ADDRESS = 128
DEFAULT_DEADBAND = 5
SERVO_STOP = 90
FULL_SPEED = 127

MOTOR1_FORWARD, MOTOR1_BACKWARD = 0, 1
MOTOR2_FORWARD, MOTOR2_BACKWARD = 4, 5
MOTOR1_7BIT, MOTOR2_7BIT = 6, 7
SERIAL_TIMEOUT = 14
TIMEOUT_UNIT_S = 0.1
#: The timeout rowpilot sets at connect: five keepalive periods, and the host's death stops the wheels within 0.5 s.
DEFAULT_TIMEOUT_S = 0.5
MAX_TIMEOUT_S = 0.5  # issue 7: a longer watchdog would let a dead host drive on


def checksum(address: int, command: int, data: int) -> int:
    return (address + command + data) & 0x7F


def frame(address: int, command: int, data: int) -> bytes:
    """One packet; ValueError for an address outside 128-135 or a command or data byte above 127."""
    if address not in ADDRESSES:
        raise ValueError(f"address must be 128-135, got {address}")
    if not (0 <= command <= 127 and 0 <= data <= 127):
        raise ValueError(f"command and data must be 0-127, got {command}, {data}")
    return bytes((address, command, data, checksum(address, command, data)))


def motor_frame(address: int, motor: int, speed: int) -> bytes:
    """Drive ``motor`` (1 or 2) at ``speed`` -127..127 (positive forward) with commands 0/1 or 4/5."""
    if motor not in (1, 2):
        raise ValueError(f"motor must be 1 or 2, got {motor}")
    forward, backward = (MOTOR1_FORWARD, MOTOR1_BACKWARD) if motor == 1 else (MOTOR2_FORWARD, MOTOR2_BACKWARD)
    speed = max(-FULL_SPEED, min(FULL_SPEED, speed))
    return frame(address, forward if speed >= 0 else backward, abs(speed))


def stop_frames(address: int) -> bytes:
    """Both motors at speed 0 (forward 0, as the manual's stop)."""
    return motor_frame(address, 1, 0) + motor_frame(address, 2, 0)


def timeout_frame(address: int, seconds: float) -> bytes:
    """Command 14 for a timeout of ``seconds``, rounded up to the controller's 100 ms units (0 = off)."""
    units = math.ceil(round(seconds / TIMEOUT_UNIT_S, 6))  # the round: 0.3 / 0.1 is 2.9999999999999996
    if not 0 <= units <= 127:
        raise ValueError(f"serial timeout must be 0-12.7 s, got {seconds:g}")
    return frame(address, SERIAL_TIMEOUT, units)


def servo_to_speed(angle: int, deadband: int = DEFAULT_DEADBAND, lower_is_forward: bool = True) -> int:
    """The signed speed (-127..127, positive forward) for a servo angle (0..180, 90 stop)."""
    offset = SERVO_STOP - angle if lower_is_forward else angle - SERVO_STOP
    if abs(offset) <= deadband:
        return 0
    return max(-FULL_SPEED, min(FULL_SPEED, round(offset * FULL_SPEED / SERVO_STOP)))


def seven_bit_to_speed(data: int) -> int:
    """Commands 6/7 (0 full reverse, 64 stop, 127 full forward) on the -127..127 scale."""
    return round((data - 64) * FULL_SPEED / (63 if data >= 64 else 64))


def speed_to_servo(speed: int, lower_is_forward: bool = True) -> float:
    """The servo angle a speed stands for: the inverse of :func:`servo_to_speed` outside the deadband."""
    offset = speed * SERVO_STOP / FULL_SPEED
    return SERVO_STOP - offset if lower_is_forward else SERVO_STOP + offset


@dataclass(frozen=True)
class Packet:
    address: int
    command: int
    data: int


@dataclass
class PacketParser:
    """Frames from a byte stream, as the controller reads it: resyncs on address bytes, drops bad checksums.

    Until the autobaud byte arrives every byte is ignored (``before_autobaud``).
    A frame cut short by a new address byte is ``truncated``, a byte below
    128 with no address before it is ``stray``, a frame whose checksum is
    wrong is ``bad_checksum``; all are dropped. A lone 0xAA after bauding (a
    host that reconnects sends it again) is none of these.
    """

    bauded: bool = False
    before_autobaud: int = 0
    bad_checksum: int = 0
    truncated: int = 0
    stray: int = 0
    _buf: bytearray = field(default_factory=bytearray)

    def feed(self, data: bytes) -> list[Packet]:
        out = []
        for byte in data:
            if not self.bauded:
                if byte == AUTOBAUD:
                    self.bauded = True
                else:
                    self.before_autobaud += 1
                continue
            if byte & 0x80:
                if self._buf and self._buf != bytearray((AUTOBAUD,)):
                    self.truncated += 1
                self._buf = bytearray((byte,))
                continue
            if not self._buf:
                self.stray += 1
                continue
            self._buf.append(byte)
            if len(self._buf) == 4:
                address, command, value, check = self._buf
                self._buf = bytearray()
                if check != checksum(address, command, value):
                    self.bad_checksum += 1
                    continue
                out.append(Packet(address, command, value))
        return out
