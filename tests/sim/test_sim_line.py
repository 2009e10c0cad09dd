"""LidarByteSource delivers, read for read, the bytes a packet-by-packet walk of the line delivers.

The source finds the whole packets by bisection and slices one buffer;
``Walk`` is the plain rule it implements (each queued packet in turn: the
bytes done by now are int((now - start) / byte_time + 1e-9)). Hypothesis
interleaves pushes and reads at arbitrary times, including reads between a
packet's bytes and reads exactly at a byte's end.
"""

from __future__ import annotations

from collections import deque

from hypothesis import given, settings
from hypothesis import strategies as st

from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.sim.lidar import LidarByteSource
from rowpilot.core.wire.lidar_ascii import PACKET_SIZE, encode

SPEC = load_field(DEFAULT_FIELD).lidar


class Walk:
    def __init__(self, clock) -> None:
        self.clock = clock
        self.byte_time = 10.0 / SPEC.baud
        self.queue: deque[tuple[float, bytes]] = deque()
        self.sent = 0

    def push(self, measurements, times) -> None:
        for (angle, mm), t in zip(measurements, times):
            self.queue.append((t, encode(angle, mm)))

    def read(self) -> bytes:
        now, q, out = self.clock(), self.queue, []
        while q:
            t, packet = q[0]
            done = int((now - t) / self.byte_time + 1e-9)
            if done <= self.sent:
                break
            if done >= PACKET_SIZE:
                out.append(packet[self.sent:])
                q.popleft()
                self.sent = 0
                continue
            out.append(packet[self.sent:done])
            self.sent = done
            break
        return b"".join(out)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 30), st.sampled_from([0.0, 0.25, 0.5, 1.0, 0.37, 1.0 / 12]),
                          st.integers(0, 3)), min_size=1, max_size=60))
def test_reads_match_the_packet_walk(steps) -> None:
    now = [0.0]
    clock = lambda: now[0]  # noqa: E731
    line, walk = LidarByteSource(SPEC, clock), Walk(clock)
    slot = 0
    period = 1.0 / SPEC.packet_rate
    for count, fraction, reads in steps:
        # ``count`` packets sampled from the next slot on, then the clock moves on past them
        meas = [((slot + i) % 360, (slot * 7 + i * 13) % 3001) for i in range(count)]
        times = [(slot + i) / SPEC.packet_rate for i in range(count)]
        line.push(meas, times)
        walk.push(meas, times)
        slot += count
        for _ in range(reads):
            now[0] = max(now[0], slot / SPEC.packet_rate - fraction * period)
            got = line.read()
            assert got == walk.read() and line.last == got
        now[0] = max(now[0], slot / SPEC.packet_rate + fraction * period)
        got = line.read()
        assert got == walk.read() and line.last == got
    now[0] += 1.0
    assert line.read() == walk.read()
