"""A serial device emulated behind a TCP port: the host opens ``socket://127.0.0.1:PORT`` with pyserial.

The same interface as :class:`~rowpilot.hardware.pty_device.PtyDevice`, so any
emulator can be served over a socket (:func:`serve_on_socket`): this is how a
robot on a desk is reached through a TCP serial bridge (ser2net, an ESP32
bridge). It accepts one host at a time. ``hang_up()`` is the peer closing the
connection (the host sees EOF on its next read, and may connect again);
``unplug()`` also stops listening until ``plug()``. ``host_closed_at`` is when
the host's own close arrived (its FIN), for tests of what the host does
before it closes. :class:`Rfc2217Device` is the same behind an RFC 2217
(Telnet COM port control) server, for ``rfc2217://`` URLs.
"""

from __future__ import annotations

import errno
import socket
import threading
import time
from typing import TYPE_CHECKING, Callable

import serial
from serial import rfc2217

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


class Rfc2217Device(SocketDevice):
    """A :class:`SocketDevice` speaking RFC 2217: pyserial's own PortManager does the Telnet side.

    The port settings the host negotiates (baud rate, DTR, ...) land on a
    ``loop://`` port that only holds them; the emulator sees the data bytes.
    """

    @property
    def path(self) -> str:
        return f"rfc2217://{self.host}:{self.port}"

    def _accept(self) -> None:
        had = self.conn
        super()._accept()
        if self.conn is not None and self.conn is not had:
            conn = self.conn

            class _Raw:  # the PortManager's replies go straight to the socket
                def write(self, data: bytes) -> None:
                    try:
                        conn.sendall(data)
                    except OSError:
                        pass

            self.manager = rfc2217.PortManager(serial.serial_for_url("loop://"), _Raw())

    def read(self) -> bytes:
        with self._lock:
            raw = super().read()
            return b"".join(self.manager.filter(raw)) if raw else b""

    def write(self, data: bytes) -> int:
        with self._lock:
            if self.conn is None or not data:
                return 0
            return super().write(b"".join(self.manager.escape(data)))


def serve_on_socket(emulator: "Emulator", port: int = 0, rfc2217: bool = False) -> "Emulator":
    """Move ``emulator`` from its pty to a TCP socket; its ``path`` becomes the ``socket://`` (or ``rfc2217://``) URL."""
    with emulator.lock:
        emulator.pty.close()
        emulator.pty = (Rfc2217Device if rfc2217 else SocketDevice)(port=port)  # type: ignore[assignment]
    return emulator
