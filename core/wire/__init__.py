"""Wire formats shared by the leaves, the simulator and the serial drivers.

Each LIDAR format has a decoder with the :class:`LidarDecoder` shape: bytes in
any chunking go in, ``(angle, distance_mm)`` measurements come out, and frames
that are not well formed are dropped and counted, never raised. A well-formed
frame is not yet a believed one: ``feed_proven`` also says which measurements
belong to a stream proven to be a scan (:mod:`rowpilot.core.wire.scan_proof`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from rowpilot.core.wire.scan_proof import ScanProof


class LidarDecoder(Protocol):
    proof: "ScanProof"  # believes measurements only inside a proven scan
    accepted: int  # well-formed frames decoded
    dropped: int  # frames started but malformed or truncated
    bytes_dropped: int  # bytes that belonged to no accepted frame

    def feed(self, data: bytes) -> list[tuple[int, int]]:
        """Decode ``data``; return measurements (angle 0..359 CCW, distance mm, 0 = no return)."""
        ...

    def feed_proven(self, data: bytes, now: float) -> tuple[list[tuple[int, int]], list[tuple[int, float]]]:
        """``feed``; also ``(angle, arrival time)`` of each believed measurement (``now`` is the clock)."""
        ...


def lidar_decoder(protocol: str) -> LidarDecoder:
    """A fresh decoder for the named LIDAR wire format."""
    if protocol == "ascii":
        from rowpilot.core.wire.lidar_ascii import AsciiDecoder

        return AsciiDecoder()
    if protocol == "rplidar":
        from rowpilot.core.wire.rplidar import ScanDecoder

        return ScanDecoder()
    raise ValueError(f"unknown LIDAR protocol {protocol!r} (known: ascii, rplidar)")
