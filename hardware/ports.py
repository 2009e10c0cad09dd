"""Opening serial ports by pyserial URL, with errors a user can act on.

Every driver opens its port here: ``serial.serial_for_url`` accepts a device
path (``/dev/ttyUSB0``), ``socket://host:port``, ``rfc2217://``, ``loop://``
and the rest of pyserial's URL handlers, so a robot on a desk can be driven
through a TCP serial bridge with no code change.
"""

from __future__ import annotations

import logging
import time

import serial

log = logging.getLogger("rowpilot.hardware")

#: The exceptions a serial port raises when its device goes away or misbehaves.
PORT_ERRORS = (serial.SerialException, OSError, ValueError)


class PortError(Exception):
    """A port that cannot be opened, or a device that does not answer as it should: one line."""


def open_port(url: str, baud: int, what: str) -> serial.SerialBase:
    """Open ``url`` at ``baud`` 8N1, non-blocking reads; PortError says which port and why."""
    try:
        try:
            port = serial.serial_for_url(url, baudrate=baud, timeout=0, write_timeout=0.5)
        except NotImplementedError:  # pyserial's rfc2217:// has no write timeout
            port = serial.serial_for_url(url, baudrate=baud, timeout=0)
    except PORT_ERRORS as exc:
        raise PortError(f"{what}: cannot open {url}: {reason(exc)}") from None
    return port


def set_dtr(port: serial.SerialBase, value: bool) -> bool:
    """Set DTR if the port can; a pseudo-terminal or a socket cannot, and that is not an error."""
    try:
        port.dtr = value
        return True
    except PORT_ERRORS:
        return False


def read_available(port: serial.SerialBase, limit: int = 1 << 16) -> bytes:
    """Every byte waiting on a non-blocking port, up to ``limit``; raises the port's errors."""
    chunks = []
    total = 0
    while total < limit:
        data = port.read(4096)
        if not data:
            break
        chunks.append(data)
        total += len(data)
    return b"".join(chunks)


def read_exactly(port: serial.SerialBase, n: int, timeout: float) -> bytes:
    """Up to ``n`` bytes, waiting at most ``timeout`` seconds in all (fewer means the device went quiet)."""
    deadline = time.monotonic() + timeout
    out = bytearray()
    while len(out) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            break
        port.timeout = min(left, 0.05)
        out += port.read(n - len(out))
    port.timeout = 0
    return bytes(out)


def close_quietly(port: serial.SerialBase | None) -> None:
    if port is None:
        return
    try:
        port.close()
    except PORT_ERRORS:
        pass


def reason(exc: BaseException) -> str:
    """A one-line description of a port error."""
    text = str(exc).strip() or type(exc).__name__
    # pyserial wraps OSError as "[Errno 2] could not open port X: [Errno 2] No such file ..."; keep the tail.
    if ": [Errno" in text:
        text = "[Errno" + text.rsplit(": [Errno", 1)[1]
    return text.splitlines()[0]

