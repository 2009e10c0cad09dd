"""LIDAR input: bytes from a source -> packets -> 360-entry table -> nine feeler readings."""

from __future__ import annotations

from typing import Any

import numpy as np

from rowpilot.behaviours import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status, binding
from rowpilot.behaviours.io import ByteSource, Clock
from rowpilot.behaviours.values import FEELER_ANGLES
from rowpilot.wire import lidar_decoder


def feeler_indices(angles: list[int] | tuple[int, ...], spread: int) -> list[tuple[int, ...]]:
    """For each feeler, the table indices it averages: its angle +-spread, wrapping at 360."""
    return [tuple((a + d) % 360 for d in range(-spread, spread + 1)) for a in angles]


class LidarIn(Leaf):
    """Read the LIDAR, update the distance table and the feeler readings.

    Reads: the byte source bound as ``source`` (its ``protocol`` picks the
    decoder), the ``clock`` binding if there is one.
    Writes: ``table`` (360 distances, never wiped), ``stamps`` (the clock
    time each angle was last refreshed, -inf before; the rule that uses them is
    ``freshness.fresh_mask``), ``readings`` (each the
    truncated mean of the table over the feeler angle +-``spread``),
    ``accepted`` / ``dropped`` / ``bytes_dropped`` counts, ``last_packet``, and
    ``stale``: True when a clock is bound and no valid packet came for
    ``stale_after`` seconds, until angles covering ``turn_coverage`` of a full
    turn have arrived since (so it is True from start-up until the first
    turn). With no clock bound (capture replay, whose ``t`` is display only)
    ``stale`` stays False.
    Returns: SUCCESS every tick; a fault is data for the tree, not a failure.

    Args:
        source: binding name of the LIDAR byte source.
        max_range: distance stored for no return (0) or anything beyond it, mm.
        spread: angles on each side of a feeler that its reading averages.
        feeler_angles: the nine feeler angles, in readings order.
        angle1_quirk: the original sensor's quirk: after a packet for angle 1,
            the table entry for angle 1 is overwritten with the entry for angle 0.
        stale_after: seconds without a valid packet before the LIDAR is stale.
        turn_coverage: fraction of the 360 angles that must arrive before a
            stale LIDAR counts as fresh again.
    """

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS = {
        "table": PortInformation(np.ndarray, description="distance per degree, mm"),
        "stamps": PortInformation(np.ndarray, description="clock time each angle was last refreshed"),
        "readings": PortInformation(tuple, description="nine feeler readings"),
        "accepted": PortInformation(int),
        "dropped": PortInformation(int),
        "bytes_dropped": PortInformation(int),
        "last_packet": PortInformation(float),
        "stale": PortInformation(bool),
    }
    WIRING = {
        "table": keys.LIDAR_TABLE,
        "stamps": keys.LIDAR_STAMPS,
        "readings": keys.READINGS,
        "accepted": keys.LIDAR_ACCEPTED,
        "dropped": keys.LIDAR_DROPPED,
        "bytes_dropped": keys.LIDAR_BYTES_DROPPED,
        "last_packet": keys.LIDAR_LAST_PACKET,
        "stale": keys.LIDAR_STALE,
    }

    def __init__(
        self,
        name: str | None = None,
        source: str = "lidar",
        max_range: int = 3000,
        spread: int = 2,
        feeler_angles: list[int] = list(FEELER_ANGLES),
        angle1_quirk: bool = True,
        stale_after: float = 0.5,
        turn_coverage: float = 0.9,
    ) -> None:
        super().__init__(name)
        if len(feeler_angles) != 9 or not all(0 <= a < 360 for a in feeler_angles):
            raise ValueError("feeler_angles must be nine angles in 0..359")
        if not 0.0 < turn_coverage <= 1.0:
            raise ValueError("turn_coverage must be in (0, 1]")
        self.source_name = source
        self.max_range = max_range
        self.windows = feeler_indices(feeler_angles, spread)
        self.window_len = 2 * spread + 1
        self.angle1_quirk = angle1_quirk
        self.stale_after = stale_after
        self.needed_angles = int(np.ceil(turn_coverage * 360))
        self.source: ByteSource | None = None
        self.clock: Clock | None = None
        # The readings index a Python list (several times cheaper than numpy
        # scalar access); ``table`` on the blackboard is a numpy copy written
        # per packet (copying the whole list each tick cost 10 µs).
        self._table = [0] * 360
        self._seen = bytearray(360)
        self._seen_count = 0

    def setup(self, **kwargs: Any) -> None:
        self.source = binding(kwargs, self.source_name, self, "LIDAR byte source")
        self.clock = kwargs.get("clock")
        self.decoder = lidar_decoder(getattr(self.source, "protocol", "ascii"))
        self._array = np.zeros(360, dtype=np.int32)
        self._last_packet = float("-inf")
        self._stale = self.clock is not None
        self.bb.table = self._array
        self._stamps = np.full(360, float("-inf"))
        self.bb.stamps = self._stamps
        self.bb.readings = (0,) * 9
        self.bb.accepted = self.bb.dropped = self.bb.bytes_dropped = 0
        self.bb.last_packet = self._last_packet
        self.bb.stale = self._stale

    def update(self) -> Status:
        assert self.source is not None, "setup() binds the source"
        table, array = self._table, self._array
        measurements = self.decoder.feed(self.source.read())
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
        if self.clock is not None:
            now = self.clock()
            stamps = self._stamps
            for angle, _ in measurements:
                stamps[angle] = now
            self._track_staleness(measurements, now)
        return Status.SUCCESS

    def _track_staleness(self, measurements: list[tuple[int, int]], now: float) -> None:
        if measurements:
            self._last_packet = now
            self.bb.last_packet = now
        if not self._stale and now - self._last_packet > self.stale_after:
            self._stale = True
            self._seen = bytearray(360)
            self._seen_count = 0
            self.feedback_message = "LIDAR stale"
        if self._stale:
            seen = self._seen
            for angle, _ in measurements:
                if not seen[angle]:
                    seen[angle] = 1
                    self._seen_count += 1
            if self._seen_count >= self.needed_angles and now - self._last_packet <= self.stale_after:
                self._stale = False
                self.feedback_message = ""
        self.bb.stale = self._stale

