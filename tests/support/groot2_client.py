"""A Groot2 client written from BehaviorTree.CPP's ``loggers/groot2_protocol.h``, for the tests.

It is checked against BehaviorTree.CPP's own publisher (behaviortreepy) in
test_btcpp.py, then used against rowpilot's server in test_groot2.py.
"""

from __future__ import annotations

import random
import struct

import msgpack
import zmq

HEADER = struct.Struct("<BBI")  # protocol, request type, unique id (SerializeHeader's order)
PROTOCOL = 2


class Groot2Client:
    def __init__(self, port: int, host: str = "127.0.0.1", timeout_ms: int = 3000) -> None:
        self.context = zmq.Context()
        self.socket = self.context.socket(zmq.REQ)
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.setsockopt(zmq.RCVTIMEO, timeout_ms)
        self.socket.setsockopt(zmq.SNDTIMEO, timeout_ms)
        self.socket.connect(f"tcp://{host}:{port}")

    def request(self, kind: str, *extra: bytes) -> tuple[bytes, list[bytes]]:
        unique_id = random.getrandbits(32)
        self.socket.send_multipart([HEADER.pack(PROTOCOL, ord(kind), unique_id), *extra])
        parts = self.socket.recv_multipart()
        header = parts[0]
        if header == b"error":
            raise RuntimeError(parts[1].decode())
        assert len(header) == 22, f"reply header is 6 + 16 bytes, got {len(header)}"
        protocol, reply_kind, reply_id = HEADER.unpack(header[:6])
        assert (protocol, chr(reply_kind), reply_id) == (PROTOCOL, kind, unique_id)
        return header[6:], parts[1:]

    def full_tree(self) -> str:
        return self.request("T")[1][0].decode()

    def statuses(self) -> dict[int, int]:
        buf = self.request("S")[1][0]
        assert len(buf) % 3 == 0
        return {uid: status for uid, status in (struct.unpack_from("<HB", buf, i) for i in range(0, len(buf), 3))}

    def blackboard(self, *names: str) -> dict:
        return msgpack.unpackb(self.request("B", ";".join(names).encode())[1][0], raw=False)

    def close(self) -> None:
        self.socket.close()
        self.context.term()
