"""BehaviorTree.CPP's FileLogger2 format (``.btlog``), which Groot2 opens and scrubs: a writer and a reader.

From ``include/behaviortree_cpp/loggers/bt_file_logger_v2.h`` and its
``.cpp`` (BehaviorTree.CPP 4), all integers little-endian::

    "BTCPP4-FileLogger2"           18 bytes
    protocol                       1 byte, 1
    N                              int32: the length of the XML
    XML                            N bytes: the tree as WriteTreeToXML(tree, metadata, builtin models) writes it
                                   (every node with its _uid)
    first timestamp                int64: microseconds since the epoch
    transitions, 9 bytes each:     uint48 microseconds since the first timestamp,
                                   uint16 node uid, uint8 status (IDLE 0, RUNNING 1, SUCCESS 2, FAILURE 3)

Groot2 reads the file only when its name ends in ``.btlog`` (FileLogger2
refuses any other name). The XML is ``rowpilot export --uids``'s, so the
uids are the export's. Time is the run's clock (simulated time in ``rowpilot
sim``), counted from the first tick; the first timestamp is the wall time
the log was opened, so Groot2 shows when the run was made.

As FileLogger2 does, transitions are written by a thread of their own, so
the tick never waits for the disk: the tick appends them to a queue, the
writer takes the queue every :data:`FLUSH_S` s and writes whole records in
one ``os.write``. A run killed at any moment (SIGKILL) leaves a log that
ends on a whole record and lacks at most the last 100 ms.
"""

from __future__ import annotations

import os
import struct
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

MAGIC = b"BTCPP4-FileLogger2"
PROTOCOL = 1
RECORD = 9
FLUSH_S = 0.05  # the writer's period: a kill loses at most this, and the write in progress (well under 100 ms)
_HEAD = struct.Struct("<HB")


class BtlogError(Exception):
    """A file that is not a FileLogger2 log (the reader's message names the byte)."""


class BtlogWriter:
    """Writes the header at once, then every transition added, from a thread of its own."""

    def __init__(self, path: str | Path, xml: str, flush_every: float = FLUSH_S) -> None:
        if Path(path).suffix != ".btlog":
            raise ValueError(f"{path}: a FileLogger2 log's name ends in .btlog (Groot2 opens no other)")
        self.path = str(path)
        data = xml.encode("utf-8")
        self.first_us = time.time_ns() // 1000
        header = MAGIC + bytes([PROTOCOL]) + struct.pack("<i", len(data)) + data + struct.pack("<q", self.first_us)
        # The header goes to a file of another name, renamed into place whole: a log is never without one.
        part = f"{self.path}.part"
        fd = os.open(part, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666)
        try:
            _write_all(fd, header)
            os.replace(part, self.path)
        except BaseException:
            os.close(fd)
            os.unlink(part)
            raise
        self.fd: int | None = fd
        self.written = 0  # transitions written so far
        self.queue: deque[tuple[int, list[tuple[int, int, int]]]] = deque()
        self.flush_every = flush_every
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="btlog writer", daemon=True)
        self._thread.start()

    def add(self, t_us: int, changes: list[tuple[int, int, int]]) -> None:
        """Queue one tick's transitions, ``(uid, previous, status)``, at ``t_us`` µs of the run's clock."""
        self.queue.append((t_us, changes))

    def _loop(self) -> None:
        while not self._stop.wait(self.flush_every):
            self._drain()
        self._drain()

    def _drain(self) -> None:
        parts = []
        queue = self.queue
        pack = _HEAD.pack
        n = 0
        while queue:
            t_us, changes = queue.popleft()
            stamp = max(0, t_us).to_bytes(8, "little")[:6]
            for uid, _, status in changes:
                parts.append(stamp + pack(uid, status))
                n += 1
        if parts and self.fd is not None:
            _write_all(self.fd, b"".join(parts))
            self.written += n

    def close(self) -> None:
        if self.fd is None:
            return
        self._stop.set()
        self._thread.join()
        os.close(self.fd)
        self.fd = None


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:  # a regular file takes it all at once; a full disk may take part
        view = view[os.write(fd, view):]


@dataclass
class Transition:
    t_us: int  # since the first timestamp
    uid: int
    status: int


@dataclass
class Btlog:
    """A FileLogger2 log as read back."""

    xml: str
    first_us: int
    transitions: list[Transition] = field(default_factory=list)
    torn: int = 0  # bytes at the end short of a whole record (a write cut by a kill)


def read_btlog(path: str | Path) -> Btlog:
    """Read a FileLogger2 log (written by rowpilot or by BehaviorTree.CPP); BtlogError if it is not one."""
    data = Path(path).read_bytes()
    if not data.startswith(MAGIC):
        raise BtlogError(f"{path}: not a FileLogger2 log (it does not start with {MAGIC.decode()})")
    at = len(MAGIC)
    if len(data) < at + 5:
        raise BtlogError(f"{path}: the header ends at byte {len(data)}")
    if data[at] != PROTOCOL:
        raise BtlogError(f"{path}: protocol {data[at]} at byte {at}; this reader knows protocol {PROTOCOL}")
    (n,) = struct.unpack_from("<i", data, at + 1)
    at += 5
    if n < 0 or len(data) < at + n + 8:
        raise BtlogError(f"{path}: the XML of {n} bytes and the first timestamp run past the end ({len(data)} bytes)")
    xml = data[at:at + n].decode("utf-8")
    at += n
    (first,) = struct.unpack_from("<q", data, at)
    at += 8
    body = data[at:]
    whole = len(body) - len(body) % RECORD
    out = Btlog(xml, first, torn=len(body) - whole)
    for i in range(0, whole, RECORD):
        t = int.from_bytes(body[i:i + 6], "little")
        uid, status = _HEAD.unpack_from(body, i + 6)
        out.transitions.append(Transition(t, uid, status))
    return out


__all__ = ["BtlogWriter", "Btlog", "Transition", "read_btlog", "BtlogError", "MAGIC"]
