"""Free TCP ports on the loopback interface."""

from __future__ import annotations

import socket
from typing import Callable, TypeVar

T = TypeVar("T")


def free_port() -> int:
    """A port P with P + 1 free too (Groot2 binds PORT and PORT + 1)."""
    while True:
        with socket.socket() as a:
            a.bind(("127.0.0.1", 0))
            port = a.getsockname()[1]
        with socket.socket() as b:
            try:
                b.bind(("127.0.0.1", port + 1))
            except OSError:
                continue
        return port


def on_free_port(start: Callable[[int], T], tries: int = 5) -> tuple[int, T]:
    """``start(port)`` on a :func:`free_port`, tried on another when the port was taken between the look and the
    bind (another test's connection drew it from the ephemeral range: "Address already in use"); the port and
    what ``start`` returned."""
    for attempt in range(tries):
        port = free_port()
        try:
            return port, start(port)
        except Exception as exc:  # the server's own error type is the caller's (UsageError, OSError)
            if "in use" not in str(exc) or attempt == tries - 1:
                raise
    raise AssertionError("unreachable")
