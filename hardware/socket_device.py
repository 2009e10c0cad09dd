"""A serial device emulated behind a TCP port: the host opens ``socket://127.0.0.1:PORT`` with pyserial.

The same interface as :class:`~rowpilot.hardware.pty_device.PtyDevice`, so any
emulator can be served over a socket (:func:`serve_on_socket`): this is how a
robot on a desk is reached through a TCP serial bridge (ser2net, an ESP32
bridge). It accepts one host at a time. ``hang_up()`` is the peer closing the
connection (the host sees EOF on its next read, and may connect again);
``unplug()`` also stops listening until ``plug()``. ``host_closed_at`` is when
the host's own close arrived (its FIN), for tests of what the host does
before it closes.
"""

from __future__ import annotations

import errno
import socket
import threading
import time
from typing import TYPE_CHECKING, Callable

if TYPE_CHECKING:
    from rowpilot.hardware.emulators import Emulator


class SocketDevice:
    """A listening socket and at most one accepted host connection, non-blocking; writes never raise."""

    def __init__(self, host: str = "127.0.0.1", port: int = 0, clock: Callable[[], float] = time.monotonic) -> None:
        self.host = host
        self.port = port
        self.clock = clock
        self.listener: socket.socket | None = None
        self.conn: socket.socket | None = None
        self.host_connected = False
        self.host_closed_at: float | None = None
        self.received = bytearray()
        self.written = 0
        self.connections = 0
        self._lock = threading.RLock()  # a test hangs up from its own thread while the emulator polls
        self.plug()

    @property
    def path(self) -> str:
        return f"socket://{self.host}:{self.port}"

    def plug(self) -> None:
        with self._lock:
            listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            listener.bind((self.host, self.port))
            listener.listen(1)
            listener.setblocking(False)
            self.port = listener.getsockname()[1]  # the same port again after an unplug
            self.listener = listener

    def hang_up(self) -> None:
        """The peer closes the connection (keeps listening)."""
        with self._lock:
            if self.conn is not None:
                self.conn.close()
            self.conn = None
            self.host_connected = False

    def unplug(self) -> None:
        with self._lock:
            self.hang_up()
            if self.listener is not None:
                self.listener.close()
            self.listener = None

    def read(self) -> bytes:
        """Bytes from the host; accepts a waiting host, notices one that closed."""
        with self._lock:
            self._accept()
            if self.conn is None:
                return b""
            chunks = []
            while True:
                try:
                    data = self.conn.recv(4096)
                except BlockingIOError:
                    break
                except OSError:
                    data = b""
                if not data:  # the host closed its end
                    self.host_closed_at = self.clock()
                    self.hang_up()
                    break
                chunks.append(data)
            out = b"".join(chunks)
            self.received += out
            return out

    def write(self, data: bytes) -> int:
        """Send to the host; what does not fit is dropped, as a UART would."""
        with self._lock:
            if self.conn is None or not data:
                return 0
            try:
                n = self.conn.send(data)
            except BlockingIOError:
                return 0
            except OSError as exc:
                if exc.errno in (errno.EPIPE, errno.ECONNRESET):
                    self.hang_up()
                return 0
            self.written += n
            return n

    def close(self) -> None:
        self.unplug()

    def _accept(self) -> None:
        if self.conn is not None or self.listener is None:
            return
        try:
            conn, _ = self.listener.accept()
        except BlockingIOError:
            return
        conn.setblocking(False)
        conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.conn = conn
        self.host_connected = True
        self.host_closed_at = None
        self.connections += 1


def serve_on_socket(emulator: "Emulator", port: int = 0) -> "Emulator":
    """Move ``emulator`` from its pty to a TCP socket; its ``path`` becomes the ``socket://`` URL."""
    with emulator.lock:
        emulator.pty.close()
        emulator.pty = SocketDevice(port=port)  # type: ignore[assignment]
    return emulator
