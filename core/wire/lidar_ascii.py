"""The seed's ASCII LIDAR bridge protocol: ``A,ddd,dddd,Z`` (12 bytes, 115200 8N1).

The original assembled packets byte by byte: an ``A`` restarts the packet at
position 0, every byte is stored and the position advances, a ``Z`` stored at
position 11 completes a packet, and the position wraps after 12 bytes. A
well-formed packet holds exactly one ``A`` (its first byte), so the packets the
original decodes from well-formed input are exactly the non-overlapping
matches of :data:`PACKET` in the byte stream; this decoder finds them with one
regular expression per chunk instead of a Python loop per byte (about 5x
faster on a 64-byte chunk), keeping an unfinished packet between chunks.
"""

from __future__ import annotations

import functools
import re
from typing import Final

from rowpilot import compiled
from rowpilot.core.wire.scan_proof import ASCII_LIMITS, ScanProof

# Final: compiled, these are C constants (the packet walk below does its arithmetic in native ints).
PACKET_SIZE: Final = 12
PACKET = re.compile(rb"A,(\d{3}),(\d{4}),Z")
MAX_ANGLE: Final = 359


@functools.lru_cache(maxsize=None)
def _digit_tables() -> tuple[dict[bytes, int | None], dict[bytes, int]]:
    """The three angle digits and four distance digits of a packet, as their values (None: no such angle).

    Built once, by the first decoder (a few ms; not at import, which the simulator and the tools pay)."""
    angles = {b"%03d" % a: (a if a <= MAX_ANGLE else None) for a in range(1000)}
    return angles, dict(zip([b"%04d" % d for d in range(10_000)], range(10_000)))


def whole_packets(buf: bytes) -> list[tuple[int, int]] | None:
    """``feed``'s packets of ``buf``, byte by byte, when ``buf`` is whole packets and at most the start of one more.

    That is the stream of a sensor in step (the simulator's, a bridge's):
    every 12 bytes ``A,ddd,dddd,Z``, then nothing or an unfinished packet (an
    ``A`` and no other). There the regular expression finds exactly these
    packets and keeps exactly the tail. None for anything else, which the
    regular expression decides. Compiled (``rowpilot/compiled.py``) this is
    several times faster than the expression and its tables; interpreted it
    is slower, so ``feed`` uses it only when compiled.
    """
    n = len(buf)
    whole = n - n % PACKET_SIZE
    out: list[tuple[int, int]] = []
    p = 0
    while p < whole:  # (a while over an int, not a range with a step: mypyc iterates that one as an object)
        if buf[p] != 65 or buf[p + 1] != 44 or buf[p + 5] != 44 or buf[p + 10] != 44 or buf[p + 11] != 90:
            return None  # not "A,", ",", ",Z" where they belong
        a0, a1, a2 = buf[p + 2] - 48, buf[p + 3] - 48, buf[p + 4] - 48
        d0, d1, d2, d3 = buf[p + 6] - 48, buf[p + 7] - 48, buf[p + 8] - 48, buf[p + 9] - 48
        if not (0 <= a0 <= 9 and 0 <= a1 <= 9 and 0 <= a2 <= 9
                and 0 <= d0 <= 9 and 0 <= d1 <= 9 and 0 <= d2 <= 9 and 0 <= d3 <= 9):
            return None  # a digit that is not one
        angle = a0 * 100 + a1 * 10 + a2
        if angle <= MAX_ANGLE:  # (the tables drop the others)
            out.append((angle, d0 * 1000 + d1 * 100 + d2 * 10 + d3))
        p += PACKET_SIZE
    if whole < n and (buf[whole] != 65 or buf.find(b"A", whole + 1) != -1):
        return None  # the tail is not the start of one packet
    return out


def encode(angle: int, distance_mm: int) -> bytes:
    """One packet; the distance is clipped to the 4 digits the format has."""
    if not 0 <= angle <= MAX_ANGLE:
        raise ValueError(f"angle {angle} outside 0..359")
    return b"A,%03d,%04d,Z" % (angle, min(max(int(distance_mm), 0), 9999))


class AsciiDecoder:
    """Stream decoder for ASCII packets; see the module docstring for the rule.

    ``feed_proven`` also runs :attr:`proof`: a well-formed packet is not yet a
    believed one. Random bytes that happen to form packets carry random
    angles; the bridge's packets walk round the turn one degree at a time.
    """

    def __init__(self) -> None:
        self._pending = b""  # an unfinished packet: from its 'A', under 12 bytes
        self._angles, self._distances = _digit_tables()
        self.proof = ScanProof(ASCII_LIMITS)
        self.accepted = 0
        self.dropped = 0
        self.bytes_dropped = 0
        self.walk = compiled.status().compiled  # whole_packets first (worth it compiled only)

    def feed(self, data: bytes) -> list[tuple[int, int]]:
        buf = self._pending + data if self._pending else data
        if self.walk:
            walked = whole_packets(buf)
            if walked is not None:
                n = len(buf) // PACKET_SIZE  # whole packets; the rest, if any, is the unfinished one kept
                self._pending = buf[n * PACKET_SIZE:]
                self.accepted += len(walked)
                self.dropped += n - len(walked)
                self.bytes_dropped += (n - len(walked)) * PACKET_SIZE
                return walked
        # findall hands back the digit groups as bytes; the tables turn them
        # into ints in one lookup each (int() on bytes costs several times that)
        # and drop angles over 359 (the original wrote out of bounds there).
        angles, distances = self._angles, self._distances
        found = PACKET.findall(buf)
        out = [(angle, distances[d]) for a, d in found if (angle := angles[a]) is not None]
        starts = buf.count(b"A")
        # Keep a possibly unfinished packet: the tail from the last 'A' if it
        # is shorter than a packet and not itself a complete match.
        last_a = buf.rfind(b"A")
        pending = b""
        if last_a != -1 and len(buf) - last_a < PACKET_SIZE:
            pending = buf[last_a:]
            starts -= 1
        self._pending = pending
        n = len(out)
        self.accepted += n
        self.dropped += starts - n
        self.bytes_dropped += len(buf) - len(pending) - n * PACKET_SIZE
        return out

    def feed_proven(self, data: bytes, now: float) -> tuple[list[tuple[int, int]], list[tuple[int, float]]]:
        """``feed``, and the ``(angle, arrival time)`` of the packets believed by :attr:`proof`."""
        out, steady, believed = self.feed_steady(data, now)
        if steady:
            believed[:0] = [(angle, now) for angle, _ in out[:steady]]
        return out, believed

    def feed_steady(self, data: bytes, now: float) -> tuple[list[tuple[int, int]], int, list[tuple[int, float]]]:
        """:meth:`feed_proven` in the form LidarIn takes on every tick: the measurements, how many of the first
        ones are believed at ``now`` (the steady state of a believed scan, :meth:`ScanProof.steady`), and the
        ``(angle, arrival time)`` of the believed ones among the rest."""
        out = self.feed(data)
        believed: list[tuple[int, float]] = []
        steady = self.proof.steady(out, now) if out else 0
        if steady < len(out):
            self.proof.feed([(angle, False, angle) for angle, _ in out[steady:]], now, believed)
        return out, steady, believed
