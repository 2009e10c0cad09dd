"""Slamtec RPLIDAR A1/A2 serial protocol, standard scan mode (public protocol v2 docs).

Requests are ``A5 cmd`` (commands without payload) or ``A5 cmd size payload
checksum`` (checksum = XOR of every byte before it). Answers start with a
7-byte response descriptor ``A5 5A len:30|mode:2 (LE u32) type``. A SCAN
answer is then an endless stream of 5-byte samples::

    byte 0: quality:6 | not_start:1 | start:1     (start and not_start differ)
    byte 1: angle_q6[6:0] | check:1               (check is always 1)
    byte 2: angle_q6[14:7]                        (angle = angle_q6 / 64 degrees)
    byte 3-4: distance_q2, little endian           (distance = distance_q2 / 4 mm)

The sensor's angles run clockwise seen from above; rowpilot's run
counter-clockwise (0 ahead, 90 left), so the decoder mirrors them. Quality 0 or
distance 0 means no return, reported as distance 0 like the ASCII bridge's.
Both the host driver (rowpilot.hardware) and the device emulators use this
module, so the two ends of the wire cannot disagree about a byte.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from rowpilot.core.wire.scan_proof import RPLIDAR_LIMITS, ScanProof

SYNC = 0xA5
SYNC2 = 0x5A

# Commands
STOP = 0x25
RESET = 0x40
SCAN = 0x20
FORCE_SCAN = 0x21
GET_INFO = 0x50
GET_HEALTH = 0x52

# Response data types and lengths
TYPE_INFO = 0x04
TYPE_HEALTH = 0x06
TYPE_SCAN = 0x81
INFO_LEN = 20
HEALTH_LEN = 3
SAMPLE_LEN = 5
DESCRIPTOR_LEN = 7

MODE_SINGLE = 0
MODE_MULTIPLE = 1

HEALTH_STATUS = {0: "good", 1: "warning", 2: "error"}

#: How long the sensor needs after STOP before it takes the next request (the docs say 1 ms; be generous).
STOP_SETTLE_S = 0.01

_MAX_ANGLE_Q6 = 360 * 64


def request(cmd: int, payload: bytes = b"") -> bytes:
    """The bytes of one request."""
    if not payload:
        return bytes((SYNC, cmd))
    body = bytes((SYNC, cmd, len(payload))) + payload
    check = 0
    for b in body:
        check ^= b
    return body + bytes((check,))


@dataclass(frozen=True)
class Descriptor:
    length: int
    mode: int
    data_type: int

    def encode(self) -> bytes:
        return bytes((SYNC, SYNC2)) + struct.pack("<I", (self.mode << 30) | self.length) + bytes((self.data_type,))


SCAN_DESCRIPTOR = Descriptor(SAMPLE_LEN, MODE_MULTIPLE, TYPE_SCAN)
INFO_DESCRIPTOR = Descriptor(INFO_LEN, MODE_SINGLE, TYPE_INFO)
HEALTH_DESCRIPTOR = Descriptor(HEALTH_LEN, MODE_SINGLE, TYPE_HEALTH)


class ProtocolError(Exception):
    """An answer that is not what the protocol says (bad descriptor, wrong type)."""


def parse_descriptor(data: bytes) -> Descriptor:
    if len(data) != DESCRIPTOR_LEN or data[0] != SYNC or data[1] != SYNC2:
        raise ProtocolError(f"bad response descriptor {data.hex(' ') or '(nothing)'}")
    word = struct.unpack("<I", data[2:6])[0]
    return Descriptor(word & 0x3FFFFFFF, word >> 30, data[6])


@dataclass(frozen=True)
class Info:
    model: int
    firmware: tuple[int, int]  # major, minor
    hardware: int
    serial: bytes

    def encode(self) -> bytes:
        return bytes((self.model, self.firmware[1], self.firmware[0], self.hardware)) + self.serial.ljust(16, b"\0")[:16]

    @classmethod
    def parse(cls, data: bytes) -> "Info":
        if len(data) != INFO_LEN:
            raise ProtocolError(f"GET_INFO answer of {len(data)} bytes, expected {INFO_LEN}")
        return cls(data[0], (data[2], data[1]), data[3], bytes(data[4:20]))

    def __str__(self) -> str:
        return f"model {self.model}, firmware {self.firmware[0]}.{self.firmware[1]:02d}, hardware {self.hardware}, serial {self.serial.hex().upper()}"


@dataclass(frozen=True)
class Health:
    status: int
    error_code: int

    def encode(self) -> bytes:
        return struct.pack("<BH", self.status, self.error_code)

    @classmethod
    def parse(cls, data: bytes) -> "Health":
        if len(data) != HEALTH_LEN:
            raise ProtocolError(f"GET_HEALTH answer of {len(data)} bytes, expected {HEALTH_LEN}")
        status, code = struct.unpack("<BH", data)
        return cls(status, code)

    def __str__(self) -> str:
        return f"{HEALTH_STATUS.get(self.status, f'status {self.status}')} (error code {self.error_code})"


def encode_sample(angle_cw_deg: float, distance_mm: float, quality: int = 47, start: bool = False) -> bytes:
    """One scan sample as the sensor sends it (angle clockwise, as the sensor measures)."""
    angle_q6 = int(round(angle_cw_deg * 64)) % _MAX_ANGLE_Q6
    dist_q2 = min(max(int(round(distance_mm * 4)), 0), 0xFFFF)
    s = 1 if start else 0
    b0 = ((quality & 0x3F) << 2) | ((1 - s) << 1) | s
    return struct.pack("<BBBH", b0, ((angle_q6 & 0x7F) << 1) | 1, angle_q6 >> 7, dist_q2)


def _valid(b0: int, b1: int, b2: int) -> bool:
    return ((b0 ^ (b0 >> 1)) & 1) == 1 and (b1 & 1) == 1 and ((b2 << 7) | (b1 >> 1)) < _MAX_ANGLE_Q6


#: Two samples in a row lie this close (degrees) on a spinning sensor; used to lock onto the stream.
LOCK_GAP_DEG = 20


def _close_angles(buf: bytes, i: int) -> bool:
    a = (buf[i + 2] << 7) | (buf[i + 1] >> 1)
    b = (buf[i + 7] << 7) | (buf[i + 6] >> 1)
    gap = (b - a) % _MAX_ANGLE_Q6
    return gap <= LOCK_GAP_DEG * 64 or gap >= _MAX_ANGLE_Q6 - LOCK_GAP_DEG * 64


class ScanDecoder:
    """Stream decoder for standard-scan samples, in any chunking (the :class:`LidarDecoder` shape).

    A sample is valid when its start and inverse-start bits differ, its check
    bit is set and its angle is under 360 degrees. About one random 5-byte run
    in six passes those tests, so after losing sync the decoder slides byte by
    byte and locks again only on two valid samples in a row whose angles lie
    within ``LOCK_GAP_DEG`` of each other (a spinning sensor's do); while locked,
    each valid sample is accepted and an invalid one drops one byte and
    unlocks. ``dropped`` counts losses of sync, ``bytes_dropped`` the bytes
    skipped. Angles come out counter-clockwise, whole degrees.

    Sync is not belief: ``feed_proven`` also runs :attr:`proof`, which
    believes samples only while they form a plausible scan (start-flag
    cadence, angles advancing through a turn, samples and time per turn).
    """

    def __init__(self) -> None:
        self._buf = b""
        self._locked = False
        self.accepted = 0
        self.dropped = 0
        self.bytes_dropped = 0
        self.starts = 0  # samples flagged as the first of a new turn
        self.proof = ScanProof(RPLIDAR_LIMITS)

    def feed(self, data: bytes) -> list[tuple[int, int]]:
        return self._feed(data, None)

    def feed_proven(self, data: bytes, now: float) -> tuple[list[tuple[int, int]], list[tuple[int, float]]]:
        """``feed``, and the ``(angle, arrival time)`` of the samples believed by :attr:`proof`.

        The proof sees the sensor's own clockwise angles at full resolution
        and its start flags (``rowpilot.core.wire.scan_proof``).
        """
        raw: list[tuple[float, bool]] = []
        out = self._feed(data, raw)
        believed: list[tuple[int, float]] = []
        if out:
            self.proof.feed([(angle_cw, start, angle_ccw) for (angle_ccw, _), (angle_cw, start) in zip(out, raw)], now, believed)
        return out, believed

    def _feed(self, data: bytes, raw: list[tuple[float, bool]] | None) -> list[tuple[int, int]]:
        buf = self._buf + data if self._buf else data
        out: list[tuple[int, int]] = []
        i, n = 0, len(buf)
        locked = self._locked
        while n - i >= SAMPLE_LEN:
            b0, b1, b2 = buf[i], buf[i + 1], buf[i + 2]
            if not _valid(b0, b1, b2):
                if locked:
                    locked = False
                    self.dropped += 1
                i += 1
                self.bytes_dropped += 1
                continue
            if not locked:
                # Hunting: need the next sample valid too, so wait for it.
                if n - i < 2 * SAMPLE_LEN:
                    break
                if not _valid(buf[i + 5], buf[i + 6], buf[i + 7]) or not _close_angles(buf, i):
                    i += 1
                    self.bytes_dropped += 1
                    continue
                locked = True
            out.append(self._measurement(buf, i))
            if raw is not None:
                raw.append((((b2 << 7) | (b1 >> 1)) / 64.0, bool(b0 & 1)))
            i += SAMPLE_LEN
        self._buf = buf[i:]
        self._locked = locked
        self.accepted += len(out)
        return out

    def _measurement(self, buf: bytes, i: int) -> tuple[int, int]:
        b0 = buf[i]
        if b0 & 1:
            self.starts += 1
        angle_q6 = (buf[i + 2] << 7) | (buf[i + 1] >> 1)
        dist_q2 = buf[i + 3] | (buf[i + 4] << 8)
        # Round to the nearest degree, then mirror clockwise -> counter-clockwise.
        angle_ccw = (360 - ((angle_q6 + 32) >> 6)) % 360
        distance = 0 if (b0 >> 2) == 0 else (dist_q2 + 2) >> 2
        return angle_ccw, distance
