"""Bounded channels between the control loop and its helper processes: nothing here ever waits.

The tick's side of every channel is non-blocking and bounded in bytes:

- :class:`LatestSender` / :class:`LatestReceiver`: snapshots, tick -> monitor
  process. A Unix datagram socket pair: a datagram is queued whole or not at
  all, so there is no framing to tear. When the queue is full (the monitor is
  slow or stopped) the sender drops the *oldest* snapshot by reading it off
  the receiving end, which it keeps a handle on, and queues the new one; it
  never waits.
- :class:`DatagramSender` / :class:`DatagramReceiver`: controls, monitor
  process -> tick. Small datagrams; a full queue refuses the new one (the web
  page's control gets 503), and the tick takes at most a few per tick.
- :class:`FrameWriter` / :class:`FrameReader`: larger messages (a tree parsed
  by the reload process, a new tree's views for the monitor) over a stream
  socket, as length-prefixed frames, moved a bounded number of bytes per tick.

Datagrams are Unix-only (``socket.AF_UNIX``); so is rowpilot's serial code.
"""

from __future__ import annotations

import socket
import struct
from typing import Any

#: The largest snapshot sent (bytes). The field mission's is about 12 KB; a bigger one is counted and dropped.
MAX_SNAPSHOT_BYTES = 1 << 20
#: The largest control datagram (a flag name, a stop, a "help resolved"): anything bigger is refused.
MAX_CONTROL_BYTES = 4096
#: The kernel buffer of the snapshot socket: a few snapshots, never more memory than this.
SNAPSHOT_BUFFER = 4 << 20

_LENGTH = struct.Struct("!I")


def datagram_pair(buffer: int = SNAPSHOT_BUFFER) -> tuple[socket.socket, socket.socket]:
    """A connected pair of Unix datagram sockets, both non-blocking, the first one's send buffer ``buffer`` bytes."""
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_DGRAM)
    for s in (a, b):
        s.setblocking(False)
    a.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, buffer)
    b.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, buffer)
    return a, b


def stream_pair() -> tuple[socket.socket, socket.socket]:
    """A connected pair of Unix stream sockets (non-blocking; the process that blocks on its end sets it so)."""
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
    for s in (a, b):
        s.setblocking(False)
    return a, b


class LatestSender:
    """The tick's end of the snapshot channel: :meth:`send` never blocks; a full queue loses its oldest message.

    ``drain`` is a second handle on the receiving socket (a ``dup`` of the
    end handed to the other process): reading one datagram from it discards
    the oldest queued snapshot. It also keeps the channel open if the other
    process dies, so a send never fails for that reason either.
    """

    def __init__(self, sock: socket.socket, drain: socket.socket, max_bytes: int = MAX_SNAPSHOT_BYTES) -> None:
        self.sock = sock
        self.drain = drain
        self.max_bytes = max_bytes
        self.sent = 0
        self.dropped = 0  # oldest ones discarded to make room, or new ones that could not be queued
        self.too_big = 0

    def send(self, data: bytes) -> bool:
        if len(data) > self.max_bytes:
            self.too_big += 1
            return False
        try:
            self.sock.send(data)
        except BlockingIOError:
            self._drop_oldest()
            try:
                self.sock.send(data)
            except OSError:
                self.dropped += 1
                return False
        except OSError:
            self.dropped += 1
            return False
        self.sent += 1
        return True

    def _drop_oldest(self) -> None:
        try:
            self.drain.recv(1)  # a datagram is read whole: recv(1) discards all of it
            self.dropped += 1
        except OSError:
            pass

    def close(self) -> None:
        self.sock.close()
        self.drain.close()


class LatestReceiver:
    """The monitor's end of the snapshot channel: :meth:`latest` reads what is queued and keeps only the newest."""

    def __init__(self, sock: socket.socket, max_bytes: int = MAX_SNAPSHOT_BYTES) -> None:
        self.sock = sock
        self._buffer = bytearray(max_bytes + 1)
        self.received = 0

    def latest(self) -> bytes | None:
        """The newest queued message, or None when nothing came since the last call."""
        newest: bytes | None = None
        view = memoryview(self._buffer)
        while True:
            try:
                n = self.sock.recv_into(self._buffer)
            except (BlockingIOError, InterruptedError):
                return newest
            except OSError:
                return newest
            self.received += 1
            newest = bytes(view[:n])

    def fileno(self) -> int:
        return self.sock.fileno()


class DatagramSender:
    """Sends small messages without waiting: False when the queue is full or the message too big."""

    def __init__(self, sock: socket.socket, max_bytes: int = MAX_CONTROL_BYTES) -> None:
        self.sock = sock
        self.max_bytes = max_bytes

    def send(self, data: bytes) -> bool:
        if len(data) > self.max_bytes:
            return False
        try:
            self.sock.send(data)
        except OSError:  # full (BlockingIOError), or the other end is gone
            return False
        return True


class DatagramReceiver:
    """Takes at most ``limit`` queued messages per call, never waiting."""

    def __init__(self, sock: socket.socket, max_bytes: int = MAX_CONTROL_BYTES) -> None:
        self.sock = sock
        self.max_bytes = max_bytes

    def take(self, limit: int) -> list[bytes]:
        out: list[bytes] = []
        while len(out) < limit:
            try:
                out.append(self.sock.recv(self.max_bytes))
            except OSError:  # nothing queued (BlockingIOError), or closed
                break
        return out

    def fileno(self) -> int:
        return self.sock.fileno()

    def close(self) -> None:
        self.sock.close()


class FrameError(Exception):
    """The other end sent a frame over the bound, or closed mid-frame: the channel is unusable."""


class FrameWriter:
    """Length-prefixed frames onto a non-blocking stream, at most ``max_pending`` bytes waiting.

    :meth:`send` only queues; :meth:`flush` writes what the socket takes now
    and returns. A frame that would take the queue over its bound is refused.
    """

    def __init__(self, sock: socket.socket, max_pending: int = 64 << 20) -> None:
        self.sock = sock
        self.max_pending = max_pending
        self._pending = bytearray()
        self.refused = 0
        self.closed = False

    def send(self, payload: bytes) -> bool:
        if len(self._pending) + len(payload) + _LENGTH.size > self.max_pending:
            self.refused += 1
            return False
        self._pending += _LENGTH.pack(len(payload))
        self._pending += payload
        self.flush()
        return True

    @property
    def pending(self) -> int:
        return len(self._pending)

    def flush(self, max_bytes: int = 1 << 20) -> None:
        """Write up to ``max_bytes`` of what waits, as far as the socket takes it without waiting."""
        if not self._pending or self.closed:
            return
        try:
            n = self.sock.send(memoryview(self._pending)[:max_bytes])
        except (BlockingIOError, InterruptedError):
            return
        except OSError:  # the other end is gone: nothing more will be taken
            self.closed = True
            self._pending.clear()
            return
        del self._pending[:n]

    def close(self) -> None:
        self.sock.close()


class FrameReader:
    """Reads length-prefixed frames from a non-blocking stream, at most ``max_bytes`` per :meth:`read`."""

    def __init__(self, sock: socket.socket, max_frame: int = 64 << 20) -> None:
        self.sock = sock
        self.max_frame = max_frame
        self._buffer = bytearray()
        self.eof = False

    def read(self, max_bytes: int = 1 << 20) -> list[bytes]:
        """The frames completed by what could be read now (possibly none); FrameError on a broken stream."""
        if not self.eof:
            try:
                chunk = self.sock.recv(max_bytes)
            except (BlockingIOError, InterruptedError):
                chunk = None
            except OSError:
                chunk = b""
            if chunk == b"":
                self.eof = True
            elif chunk:
                self._buffer += chunk
        frames: list[bytes] = []
        while len(self._buffer) >= _LENGTH.size:
            (length,) = _LENGTH.unpack_from(self._buffer)
            if length > self.max_frame:
                raise FrameError(f"a frame of {length:,} bytes (at most {self.max_frame:,})")
            if len(self._buffer) < _LENGTH.size + length:
                break
            frames.append(bytes(self._buffer[_LENGTH.size:_LENGTH.size + length]))
            del self._buffer[:_LENGTH.size + length]
        return frames

    def fileno(self) -> int:
        return self.sock.fileno()


def write_frame_blocking(sock: socket.socket, payload: bytes) -> None:
    """For a helper process, which may wait: the whole frame, however long the reader takes."""
    sock.sendall(_LENGTH.pack(len(payload)) + payload)


def read_frame_blocking(sock: socket.socket, max_frame: int = 64 << 20) -> bytes | None:
    """For a helper process: the next whole frame, or None at the end of the stream."""
    head = _recv_exactly(sock, _LENGTH.size)
    if head is None:
        return None
    (length,) = _LENGTH.unpack(head)
    if length > max_frame:
        raise FrameError(f"a frame of {length:,} bytes (at most {max_frame:,})")
    body = _recv_exactly(sock, length)
    if body is None:
        raise FrameError("the stream ended inside a frame")
    return body


def _recv_exactly(sock: socket.socket, n: int) -> bytes | None:
    parts: list[bytes] = []
    got = 0
    while got < n:
        chunk = sock.recv(n - got)
        if not chunk:
            if got:
                raise FrameError("the stream ended inside a frame")
            return None
        parts.append(chunk)
        got += len(chunk)
    return b"".join(parts)


def loads_control(data: bytes) -> tuple[str, Any] | None:
    """A control datagram as (kind, value): ``["flag", "basketFull"]`` JSON; None for anything else."""
    import json

    try:
        kind, value = json.loads(data)
    except (ValueError, TypeError):
        return None
    return (kind, value) if isinstance(kind, str) else None


def dumps_control(kind: str, value: Any) -> bytes:
    import json

    return json.dumps([kind, value]).encode()
