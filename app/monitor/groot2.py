"""Groot2's monitor protocol, served from the monitor process (never in the control loop's).

The protocol is BehaviorTree.CPP's ``loggers/groot2_protocol.h``: ZeroMQ
request/reply on PORT (Groot2 connects to 1667 by default), every message
multipart. A request's first part is 6 bytes, ``protocol`` (2), ``type``
(one ASCII letter) and a 32-bit little-endian ``unique_id``; the reply's
first part repeats them and adds the 16-byte id of the tree. Served here:

- ``T`` (full tree): the tree as BehaviorTree.CPP XML with ``_uid`` on every
  node (:func:`rowpilot.trees.btcpp.export` with ``metadata``);
- ``S`` (status): 3 bytes a node, uid (uint16 LE) and status (0 idle,
  1 running, 2 success, 3 failure; 10 + the previous status for a node that
  went idle, as BehaviorTree.CPP reports a halted node);
- ``B`` (blackboard): the second part names subtree instances separated by
  ``;``; the reply is msgpack of ``{name: {entry: value}}``.

Breakpoints and recording (``I R N U D A X r t``) need a tree that pauses
inside a tick; rowpilot does not pause a robot's tick, so those requests get
BehaviorTree.CPP's error reply (``error``, reason). The publisher socket
(PORT + 1) is bound, as Groot2 expects, and carries nothing.

Bounds (:class:`GrootLimits`): ZeroMQ drops a peer whose message is bigger
than ``max_message`` bytes before it is buffered (the protocol's requests are
a few bytes; a 64 MB one never reaches Python), a peer that does not finish
ZeroMQ's handshake within ``handshake_ms`` (a connection of random bytes) is
closed, and so is one that does not speak ZMTP 3 (with a ZAP handler
installed ZeroMQ refuses the unversioned ZMTP 1.0 greeting, as which it
would read a connection of random bytes), at most ``queue`` requests wait, and at most ``rate`` are answered a
second; beyond it the next one waits its turn, in ZeroMQ's bounded queue.
"""

from __future__ import annotations

import asyncio
import logging
import struct
import time
import uuid
from dataclasses import dataclass
from typing import Any, Callable

import msgpack
import zmq
import zmq.asyncio
from zmq.auth.asyncio import AsyncioAuthenticator

from rowpilot.app.monitor.snapshot import Snapshot, plain
from rowpilot.app.monitor.views import TreeViews

log = logging.getLogger("rowpilot.app.monitor")

PROTOCOL_ID = 2
HEADER = struct.Struct("<BBI")  # protocol, type, unique_id: SerializeHeader's order
DEFAULT_PORT = 1667


@dataclass(frozen=True)
class GrootLimits:
    max_message: int = 65536  # bytes in one message (all its parts); a bigger one closes its connection
    rate: float = 200.0  # requests answered per second (Groot2 polls a few times a second)
    queue: int = 64  # requests waiting to be answered; ZeroMQ stops reading beyond it
    handshake_ms: int = 3000  # a peer must finish ZeroMQ's handshake within this


class GrootAnswers:
    """The replies, from the views and the latest snapshot (no sockets: the tests call :meth:`answer`)."""

    def __init__(self, views: TreeViews, latest: Callable[[], Snapshot | None]) -> None:
        self.latest = latest
        self.retarget(views)

    def retarget(self, views: TreeViews) -> None:
        """Serve another tree (hot reload): a new tree id tells Groot2 to ask for the tree again."""
        self.views = views
        self.tree_id = uuid.uuid4().bytes
        self._last: dict[int, int] = {}  # uid -> last active status code, for "idle from"
        self._xml = views.groot_xml.encode()
        self._instances = {name: set(keys) for name, keys in views.groot_instances.items()}

    def answer(self, request: list[bytes]) -> list[bytes]:
        if not request or len(request[0]) != HEADER.size:
            return [b"error", b"wrong request header"]
        _protocol, kind, unique_id = HEADER.unpack(request[0])
        header = HEADER.pack(PROTOCOL_ID, kind, unique_id) + self.tree_id
        letter = chr(kind)
        if letter == "T":
            return [header, self._xml]
        if letter == "S":
            return [header, self.status_buffer()]
        if letter == "B":
            if len(request) != 2:
                return [b"error", b"must be 2 parts message"]
            return [header, self.blackboard_dump(request[1].decode(errors="replace"))]
        return [b"error", f"request {letter!r} is not supported: rowpilot does not pause a tick".encode()]

    def _snapshot(self) -> Snapshot | None:
        snap = self.latest()
        return snap if snap is not None and len(snap.codes) == self.views.node_count else None

    def status_buffer(self) -> bytes:
        snap = self._snapshot()
        codes = snap.codes if snap is not None else bytes(self.views.node_count)
        out = bytearray()
        for uid, index in self.views.groot_uids:
            code = codes[index]
            if code:
                self._last[uid] = code
            elif uid in self._last:
                code = 10 + self._last[uid]
            out += struct.pack("<HB", uid, code)
        return bytes(out)

    def blackboard_dump(self, names: str) -> bytes:
        from rowpilot.trees.btcpp import entry  # here, not at start: the trees package takes a while to import

        snap = self._snapshot()
        board = snap.blackboard if snap is not None else {}
        out: dict[str, Any] = {}
        for name in filter(None, names.split(";")):
            if name == self.views.groot_main:
                wanted = set(self.views.keys["used"]) or set(board)  # the running mission's keys, its states among them
            elif name in self._instances:
                wanted = self._instances[name]
            else:
                continue
            out[name] = {entry(k): plain(board[k]) for k in sorted(wanted) if k in board}
        return msgpack.packb(out, use_bin_type=True)


class Groot2Server:
    """The REP socket on PORT (and the silent PUB on PORT + 1), answering at a bounded rate."""

    def __init__(self, answers: GrootAnswers, port: int = DEFAULT_PORT, host: str = "127.0.0.1",
                 limits: GrootLimits = GrootLimits()) -> None:
        self.answers = answers
        self.limits = limits
        self.context = zmq.asyncio.Context()
        # A ZAP handler that lets every NULL-mechanism peer in (Groot2 connects so): with one, ZeroMQ refuses the
        # unversioned ZMTP 1.0 handshake, as which it would otherwise read random bytes, and answer them as requests.
        self.auth = AsyncioAuthenticator(self.context)
        self.auth.log.setLevel(logging.CRITICAL)
        self.auth.start()
        self.server = self.context.socket(zmq.REP)
        self.publisher = self.context.socket(zmq.PUB)
        for sock in (self.server, self.publisher):
            sock.setsockopt(zmq.ZAP_DOMAIN, b"rowpilot")
            sock.setsockopt(zmq.LINGER, 0)
            sock.setsockopt(zmq.MAXMSGSIZE, limits.max_message)
            sock.setsockopt(zmq.HANDSHAKE_IVL, limits.handshake_ms)
        self.server.setsockopt(zmq.RCVHWM, limits.queue)
        self.server.setsockopt(zmq.SNDHWM, limits.queue)
        self.server.setsockopt(zmq.SNDTIMEO, 1000)
        try:
            self.server.bind(f"tcp://{host}:{port}")
            self.publisher.bind(f"tcp://{host}:{port + 1}")
        except zmq.ZMQError:
            self.close()
            raise
        self.answered = 0

    async def serve(self) -> None:
        interval = 1.0 / self.limits.rate
        ready_at = time.monotonic()
        while True:
            try:
                request = await self.server.recv_multipart()
            except zmq.ZMQError:
                return
            try:
                reply = self.answers.answer(request)
            except Exception as exc:  # noqa: BLE001 - a bad request must not end the monitor
                log.warning("Groot2 request failed: %s", exc)
                reply = [b"error", str(exc).encode()[:200]]
            try:
                await self.server.send_multipart(reply)
            except zmq.ZMQError:
                pass
            self.answered += 1
            # At most `rate` a second: the next request waits its turn in ZeroMQ's bounded queue.
            ready_at = max(ready_at + interval, time.monotonic())
            delay = ready_at - time.monotonic()
            if delay > 0:
                await asyncio.sleep(delay)

    def close(self) -> None:
        self.auth.stop()
        self.server.close(linger=0)
        self.publisher.close(linger=0)
        self.context.term()
