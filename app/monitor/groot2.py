"""Groot2's monitor protocol, served from a running rowpilot tree.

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
"""

from __future__ import annotations

import logging
import struct
import threading
import uuid
from typing import Any

import msgpack
import py_trees
import zmq

from rowpilot.app.monitor.snapshot import SnapshotTaker
from rowpilot.trees.btcpp import Export, entry

log = logging.getLogger("rowpilot.app.monitor")

PROTOCOL_ID = 2
HEADER = struct.Struct("<BBI")  # protocol, type, unique_id: SerializeHeader's order
DEFAULT_PORT = 1667

_CODES = {
    py_trees.common.Status.RUNNING: 1,
    py_trees.common.Status.SUCCESS: 2,
    py_trees.common.Status.FAILURE: 3,
}


class Groot2Server:
    """Answers Groot2 from the latest snapshot, on a thread of its own."""

    def __init__(self, exported: Export, snapshots: SnapshotTaker, port: int = DEFAULT_PORT, host: str = "127.0.0.1") -> None:
        self.exported = exported
        self.snapshots = snapshots
        self.port = port
        self.host = host
        self.tree_id = uuid.uuid4().bytes
        self._last: dict[int, int] = {}  # uid -> last active status code, for "idle from"
        self._context = zmq.Context()
        self._server = self._context.socket(zmq.REP)
        self._publisher = self._context.socket(zmq.PUB)
        for sock in (self._server, self._publisher):
            sock.setsockopt(zmq.LINGER, 0)
        self._server.setsockopt(zmq.RCVTIMEO, 100)
        self._server.setsockopt(zmq.SNDTIMEO, 1000)
        self._server.bind(f"tcp://{host}:{port}")
        self._publisher.bind(f"tcp://{host}:{port + 1}")
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="groot2", daemon=True)

    def retarget(self, exported: Export) -> None:
        """Serve another tree (hot reload): a new tree id tells Groot2 to ask for the tree again."""
        self.exported = exported
        self.tree_id = uuid.uuid4().bytes
        self._last = {}

    def start(self) -> "Groot2Server":
        self._thread.start()
        return self

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self._server.close()
        self._publisher.close()
        self._context.term()

    # -- requests ----------------------------------------------------------
    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                request = self._server.recv_multipart()
            except zmq.Again:
                continue
            except zmq.ZMQError:
                break
            try:
                reply = self.answer(request)
            except Exception as exc:  # noqa: BLE001 - a bad request must not end the monitor
                log.warning("Groot2 request failed: %s", exc)
                reply = [b"error", str(exc).encode()]
            try:
                self._server.send_multipart(reply)
            except zmq.ZMQError:
                continue

    def answer(self, request: list[bytes]) -> list[bytes]:
        """The reply parts for one request (public so tests can check it without sockets)."""
        if not request or len(request[0]) != HEADER.size:
            return [b"error", b"wrong request header"]
        _protocol, kind, unique_id = HEADER.unpack(request[0])
        header = HEADER.pack(PROTOCOL_ID, kind, unique_id) + self.tree_id
        letter = chr(kind)
        if letter == "T":
            return [header, self.exported.xml.encode()]
        if letter == "S":
            return [header, self.status_buffer()]
        if letter == "B":
            if len(request) != 2:
                return [b"error", b"must be 2 parts message"]
            return [header, self.blackboard_dump(request[1].decode(errors="replace"))]
        return [b"error", f"request {letter!r} is not supported: rowpilot does not pause a tick".encode()]

    def status_buffer(self) -> bytes:
        snap = self.snapshots.latest
        out = bytearray()
        for uid, node in self.exported.nodes.items():
            status = snap.statuses.get(id(node), py_trees.common.Status.INVALID)
            code = _CODES.get(status, 0) if id(node) in snap.visited else 0
            if code:
                self._last[uid] = code
            elif uid in self._last:
                code = 10 + self._last[uid]
            out += struct.pack("<HB", uid, code)
        return bytes(out)

    def blackboard_dump(self, names: str) -> bytes:
        board = self.snapshots.latest.blackboard
        out: dict[str, Any] = {}
        for name in filter(None, names.split(";")):
            if name == self.exported.main_tree:
                keys = set(self.snapshots.keys.used)  # the running mission's keys, its state keys among them
            elif name in self.exported.instances:
                keys = self.exported.instances[name]
            else:
                continue
            out[name] = {entry(k): board[k] for k in sorted(keys) if k in board}
        return msgpack.packb(out, use_bin_type=True)
