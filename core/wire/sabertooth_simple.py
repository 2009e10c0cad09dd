"""Dimension Engineering Sabertooth "Simplified Serial": one byte per motor command.

Byte 1-127 drives motor 1 (1 full reverse, 64 stop, 127 full forward),
128-255 motor 2 (128 full reverse, 192 stop, 255 full forward), and 0 stops
both at once. The baud rate is set by the controller's DIP switches: 2400,
9600, 19200 or 38400 (9600 by default). The controller never answers, and
it has no watchdog: it keeps the last speed for ever when the host dies or
the cable is pulled. The ``sabertooth`` driver speaks Packetized Serial
(:mod:`rowpilot.core.wire.sabertooth`) with the controller's serial timeout; this
mode stays as ``sabertooth-simple`` for controllers wired for mode 3.

rowpilot's motor commands are R/C servo angles (90 stop, lower = forward on
the strawberry tank, 0..180 full scale), so :func:`servo_to_byte` maps an
angle to a motor byte: inside ``deadband`` of 90 is stop (the original's rest
command 95 must not creep), otherwise speed is proportional to the distance
from 90.
"""

from __future__ import annotations

BAUDS = (2400, 9600, 19200, 38400)
DEFAULT_BAUD = 9600
STOP_BOTH = 0
MOTOR1_STOP = 64
MOTOR2_STOP = 192
DEFAULT_DEADBAND = 5
SERVO_STOP = 90


def servo_to_byte(angle: int, motor: int, deadband: int = DEFAULT_DEADBAND, lower_is_forward: bool = True) -> int:
    """The Simplified Serial byte for a servo angle on motor 1 or 2."""
    if motor not in (1, 2):
        raise ValueError(f"motor must be 1 or 2, got {motor}")
    stop = MOTOR1_STOP if motor == 1 else MOTOR2_STOP
    offset = SERVO_STOP - angle if lower_is_forward else angle - SERVO_STOP
    if abs(offset) <= deadband:
        return stop
    # Motor 2's reverse has one step more (128 = -64) than its forward (255 = +63).
    reverse_full = 64 if motor == 2 else 63
    scale = 63 if offset > 0 else reverse_full
    return stop + max(-reverse_full, min(63, round(offset * scale / 90)))


def byte_to_speed(byte: int) -> tuple[int | None, int]:
    """Decode one byte as the controller does: (motor 1 or 2, speed -63..63), or (None, 0) for stop-both."""
    if byte == STOP_BOTH:
        return None, 0
    if byte < 128:
        return 1, byte - MOTOR1_STOP
    return 2, byte - MOTOR2_STOP


def speed_to_servo(speed: int, motor: int, lower_is_forward: bool = True) -> float:
    """The servo angle a motor speed (-64..63) stands for: the inverse of :func:`servo_to_byte` outside the deadband."""
    scale = 63 if speed > 0 else (64 if motor == 2 else 63)
    offset = speed * 90 / scale
    return SERVO_STOP - offset if lower_is_forward else SERVO_STOP + offset
