"""The spinning LIDAR and the byte stream it sends.

The seed's sensor is a 360-degree LIDAR with 1-degree bins and a 3 m range,
bridged to the robot as 12-byte ASCII packets ``A,ddd,dddd,Z`` on a 115200
baud line. Eight data bits, no parity and one stop bit make 10 bits a byte,
so the line carries 11 520 bytes/s: 960 packets/s, one per angle, 2.67 turns
a second. Sample ``k`` (counting from the start of the run) is taken at
``k / 960`` s at angle ``start_angle + k`` (``ccw``) or ``start_angle - k``
(``cw``), from the pose the robot has at that moment, and its 12 bytes
follow on the line during the next 1/960 s. A missed angle sends nothing in
its slot; a dropout sends distance 0 (no return), as does anything beyond
``range`` or closer than ``min_range``.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from rowpilot.sim.field import LidarSpec
from rowpilot.core.wire.lidar_ascii import MAX_ANGLE, PACKET_SIZE, encode


class SpinningLidar:
    """Sample slots, angles and noise of the sensor; the world supplies poses and ray casts."""

    def __init__(self, spec: LidarSpec, seed: int) -> None:
        self.spec = spec
        self.rate = spec.packet_rate
        self.next_slot = 0
        self.step = 1 if spec.rotation == "ccw" else -1
        # Slot k's angle is periodic in k with period 360: one turn of angles (and of their radians),
        # laid out twice so that a run of up to 360 consecutive slots is one slice.
        turn = (spec.start_angle + self.step * np.arange(720)) % 360
        self._turn = turn
        self._turn_radians = np.radians(turn)
        self._turn_list = turn.tolist()
        noise, drop, miss = np.random.SeedSequence(seed).spawn(3)
        # The streams are drawn as before; what each sample needs of its draw is worked out per block.
        self._noise = _Draws(np.random.default_rng(noise), np.random.Generator.standard_normal,
                             lambda d: spec.noise * d)
        self._drop = _Draws(np.random.default_rng(drop), np.random.Generator.random, lambda d: d >= spec.dropout)
        self._miss = _Draws(np.random.default_rng(miss), np.random.Generator.random, lambda d: d >= spec.missed)
        self._mm_min = spec.min_range * 1000.0
        self._mm_max = spec.range * 1000.0

    def slots_before(self, t_end: float) -> range:
        """The slots whose sample time is before ``t_end``, from the next unsampled one; consumes them."""
        first = self.next_slot
        last = math.ceil(t_end * self.rate - 1e-9)  # first slot at or after t_end
        if last < first:
            last = first
        self.next_slot = last
        return range(first, last)

    def angles(self, slots: range) -> np.ndarray:
        """Angles (whole degrees, CCW from ahead) of these slots."""
        n = len(slots)
        if n <= 360:
            i = slots.start % 360
            return self._turn[i:i + n]
        return (self.spec.start_angle + self.step * np.arange(slots.start, slots.stop)) % 360

    def radians(self, slots: range) -> np.ndarray:
        """``np.radians(self.angles(slots))``."""
        n = len(slots)
        if n <= 360:
            i = slots.start % 360
            return self._turn_radians[i:i + n]
        return np.radians(self.angles(slots))

    def angle_list(self, slots: range) -> list[int]:
        """``self.angles(slots).tolist()``."""
        n = len(slots)
        if n <= 360:
            i = slots.start % 360
            return self._turn_list[i:i + n]
        return self.angles(slots).tolist()

    def turn_radians(self, heading: float) -> np.ndarray:
        """``heading + self.radians(range(k, k + n))`` for every k and n <= 360, as one array: index k % 360 on."""
        return self._turn_radians + heading

    def packets(self, slots: range, distances_m: list[float]) -> tuple[list[tuple[int, int]], list[bool] | None]:
        """The (angle, mm) packets samples ``slots`` send, given their true distances (inf = nothing).

        Also which samples sent one, or None when all did (an angle missed
        sends nothing). Each of the three random streams gives one draw to
        every sample, whatever the settings and however the time is cut
        into ``advance`` calls: sample k's noise depends only on the seed
        and k. A tick has about ten samples: plain floats, the same IEEE
        steps as the array form (tests/sim/plain_world.py), ``round``
        halving to even as ``np.rint`` does.
        """
        n = len(distances_m)
        # Typed, so the compiled build does the arithmetic and the tests on C doubles and ints (the same
        # IEEE steps; mypyc's round(float) is CPython's, halving to even).
        noise: list[float] = self._noise.take_list(n)
        drop: list[bool] = self._drop.take_list(n)
        sent: list[bool] = self._miss.take_list(n)
        angles = self.angle_list(slots)
        lo, hi = self._mm_min, self._mm_max
        out: list[tuple[int, int]] = []
        for angle, d, e, ok in zip(angles, distances_m, noise, drop):
            m = (d + e) * 1000.0
            # No return: not finite (the bracket fails for inf and nan), beyond range, under min_range, a dropout.
            if ok and lo - 1.0 <= m <= hi + 1.0:
                r = round(m)
                out.append((angle, r if lo <= r <= hi else 0))
            else:
                out.append((angle, 0))
        if all(sent):
            return out, None
        return [p for p, s in zip(out, sent) if s], sent


class _Draws:
    """A random stream drawn in blocks and handed out in order (fewer, larger calls into numpy).

    ``derive`` maps a block of draws, element by element, to what is handed
    out (a scaled draw, a draw compared with a probability), once per block.
    """

    BLOCK = 4096

    def __init__(self, rng: np.random.Generator, draw, derive) -> None:
        self.rng = rng
        self.draw = draw
        self.derive = derive
        self.buf = np.empty(0)
        self.out: list = []
        self.pos = 0

    def take_list(self, n: int) -> list:
        """The next ``n`` derived draws, as Python floats or bools."""
        if self.pos + n > len(self.buf):
            self.buf = np.concatenate([self.buf[self.pos:], self.draw(self.rng, max(self.BLOCK, n))])
            self.out = self.derive(self.buf).tolist()
            self.pos = 0
        out = self.out[self.pos:self.pos + n]
        self.pos += n
        return out


class LidarByteSource:
    """A ByteSource that delivers the world's LIDAR packets as a 115200-baud line would.

    ``push`` queues the packets of one ``World.advance``; ``read`` returns
    every byte whose transmission has finished by ``clock()`` (the simulation
    time), so a packet can be split across two reads as on the real line.
    ``last`` holds what the last ``read`` returned (the simulator records it).
    """

    protocol = "ascii"

    def __init__(self, spec: LidarSpec, clock) -> None:
        self.clock = clock
        self.byte_time = 10.0 / spec.baud
        # The queued packets' start times, and their bytes end to end (every packet is PACKET_SIZE).
        self._times: list[float] = []
        self._bytes = b""
        self._sent = 0  # bytes of the first queued packet already delivered
        self.last = b""
        self._pieces = _packet_pieces()

    def push(self, measurements: list[tuple[int, int]], times: list[float]) -> None:
        n = min(len(measurements), len(times))
        if n:
            if n < len(measurements):
                measurements = measurements[:n]
            self._times += times[:n]
            head, tail = self._pieces
            try:
                self._bytes += b"".join([head[angle] + tail[mm] for angle, mm in measurements])
            except KeyError:
                self._bytes += b"".join([encode(angle, mm) for angle, mm in measurements])

    def read(self) -> bytes:
        now = self.clock()
        times = self._times
        bt = self.byte_time
        # Bytes of packet i done by now: int((now - t_i) / bt + 1e-9), falling along the queue (t_i
        # rises): the packets before the first with fewer than PACKET_SIZE done are whole. A walk from
        # the front rather than a bisect with a key function: a tick's queue is a dozen packets, most of
        # them whole, and the key's calls cost more than the walk (the same test, the same index).
        whole = 0
        queued = len(times)
        while whole < queued and -((now - times[whole]) / bt + 1e-9) <= -PACKET_SIZE:
            whole += 1
        end = whole * PACKET_SIZE
        sent = self._sent if whole == 0 else 0
        if whole < len(times):
            done = int((now - times[whole]) / bt + 1e-9)
            if done > sent:
                end += done
                sent = done
        # (end <= _sent gives b"" in Python; compiled by mypyc such a slice fails: no slice ends before it starts)
        out = self._bytes[self._sent:end] if end > self._sent else b""
        if whole:
            del times[:whole]
            self._bytes = self._bytes[whole * PACKET_SIZE:]
        self._sent = sent
        self.last = out
        return out


@functools.cache
def _packet_pieces() -> tuple[dict[int, bytes], dict[int, bytes]]:
    """A packet's two halves: ``b"A,ddd,"`` per angle and ``b"dddd,Z"`` per distance (built at the first push).

    Two small-int lookups and a concatenation cost a third of formatting
    the packet, and of a cache of whole packets, whose many entries the tree
    pushes out of the processor's caches between ticks; any key outside
    them (no such angle, a distance to clip) goes through ``encode``.
    """
    return {a: b"A,%03d," % a for a in range(MAX_ANGLE + 1)}, {d: b"%04d,Z" % d for d in range(10_000)}
