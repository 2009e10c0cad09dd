"""The hot paths written plainly, as they were before they were made fast: references for differential tests.

Each function here is the straightforward formulation of a fast path in the
package (a match object and ``int()`` per packet, every sample through
``ScanProof.sample``, every feeler reading averaged afresh each tick, a new
motor command and message each tick, the trace line through ``json.dumps``,
a capture read a line at a time). The tests patch them in and check that a
run decides and writes exactly as with the fast paths, tick for tick
(tests/test_fast_paths.py).
"""

from __future__ import annotations

import json
import re

from rowpilot.behaviours.base import Status
from rowpilot.behaviours.motors import servo_commands
from rowpilot.core.values import MotorCommand

PACKET = re.compile(rb"A,(\d{3}),(\d{4}),Z")


def ascii_feed(self, data: bytes) -> list[tuple[int, int]]:
    """``AsciiDecoder.feed``: every regular-expression match, its groups through ``int()``."""
    buf = self._pending + data if self._pending else data
    out = [(int(m.group(1)), int(m.group(2))) for m in PACKET.finditer(buf) if int(m.group(1)) <= 359]
    starts = buf.count(b"A")
    last_a = buf.rfind(b"A")
    pending = b""
    if last_a != -1 and len(buf) - last_a < 12:
        pending = buf[last_a:]
        starts -= 1
    self._pending = pending
    self.accepted += len(out)
    self.dropped += starts - len(out)
    self.bytes_dropped += len(buf) - len(pending) - len(out) * 12
    return out


class PlainAsciiDecoder:
    """An ASCII decoder with only :func:`ascii_feed` (its counters start at zero)."""

    feed = ascii_feed

    def __init__(self) -> None:
        self._pending = b""
        self.accepted = self.dropped = self.bytes_dropped = 0


def proof_feed(self, samples: list[tuple[float, bool, int]], now: float, believed: list[tuple[int, float]]) -> None:
    """``ScanProof.feed``: every sample through ``ScanProof.sample``, the rule as written."""
    for angle, start, key in samples:
        self.sample(angle, start, key, now, believed)


def lidar_update(self) -> Status:
    """``LidarIn.update``: every packet into the table, all nine readings averaged afresh every tick."""
    table, array = self._table, self._array
    clock = self.clock
    if clock is None:
        measurements = self.decoder.feed(self.source.read())
    else:
        now = clock()
        measurements, believed = self.decoder.feed_proven(self.source.read(), now)
    max_range = self.max_range
    for angle, distance in measurements:
        table[angle] = array[angle] = max_range if distance == 0 or distance > max_range else distance
        if angle == 1 and self.angle1_quirk:
            table[1] = array[1] = table[0]
    bb = self.bb
    if measurements:
        bb.accepted = self.decoder.accepted
    n = self.window_len
    bb.readings = tuple(sum([table[i] for i in w]) // n for w in self.windows)
    bb.dropped = self.decoder.dropped
    bb.bytes_dropped = self.decoder.bytes_dropped
    if clock is not None:
        if measurements:
            self._last_packet = now
            bb.last_packet = now
        self._judge(believed, now)
    return Status.SUCCESS


def trace_line(self, runner) -> str:
    """``TraceEncoder.__call__``: the trace dict through ``json.dumps``."""
    return json.dumps(runner.trace())


def motors_update(self) -> Status:
    """``MotorsOut.update``: a new command and message every tick, compared with the last one."""
    self.updates += 1
    bb = self.bb
    raw = servo_commands(bb.goals, self.center, self.span, self.speed_multiplier, self.turn_gain)
    bb.raw = raw
    stopped = self.first_true(self._stop_aliases) is not None
    cmd = self.stop_cmd if stopped else MotorCommand(int(raw[0]), int(raw[1]))
    if cmd != self.last:
        if stopped:
            self.sink.stop()
        else:
            self.sink.command(*cmd)
        self.last = cmd
        bb.command = cmd
    self.feedback_message = f"L{cmd.left} R{cmd.right}"
    return Status.SUCCESS


def batched(ticks, n: int):
    """``capture._batched``: no reading ahead, one tick read at a time."""
    return ticks


def patch(monkeypatch) -> None:
    """Put every plain formulation above in place of its fast path (tests/test_fast_paths.py)."""
    from rowpilot.app.trace_line import TraceEncoder
    from rowpilot.behaviours.lidar import LidarIn
    from rowpilot.behaviours.motors import MotorsOut
    from rowpilot.core import capture
    from rowpilot.core.wire.lidar_ascii import AsciiDecoder
    from rowpilot.core.wire.scan_proof import ScanProof

    monkeypatch.setattr(AsciiDecoder, "feed", ascii_feed)
    monkeypatch.setattr(ScanProof, "feed", proof_feed)
    monkeypatch.setattr(LidarIn, "update", lidar_update)
    monkeypatch.setattr(MotorsOut, "update", motors_update)
    monkeypatch.setattr(TraceEncoder, "__call__", trace_line)
    monkeypatch.setattr(capture, "_batched", batched)
