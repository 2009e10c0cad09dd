"""LIDAR input: bytes from a source -> packets -> 360-entry table -> nine feeler readings."""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status, binding
from rowpilot.core.freshness import STALE_AFTER, TURN_COVERAGE, FreshTurn, WindowSet, window
from rowpilot.core.io import ByteSource, Clock
from rowpilot.behaviours.lidar_table import write_steady
from rowpilot.core.values import FEELER_ANGLES
from rowpilot.core.wire import lidar_decoder
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel


def feeler_indices(angles: list[int] | tuple[int, ...], spread: int) -> list[tuple[int, ...]]:
    """For each feeler, the table indices it averages: its angle +-spread, wrapping at 360."""
    return [window(a, spread) for a in angles]


@functools.lru_cache(maxsize=None)
def _bits_set(n: int) -> tuple[tuple[int, ...], ...]:
    """For each mask of ``n`` bits, the positions of its set bits (built once: 512 masks for nine feelers)."""
    return tuple(tuple(i for i in range(n) if m >> i & 1) for m in range(1 << n))


class LidarIn(Leaf):
    """Read the LIDAR, update the distance table and the feeler readings, judge their freshness.

    Reads: the byte source bound as ``source`` (its ``protocol`` picks the
    decoder), the ``clock`` binding if there is one, ``tick_late`` (the
    runner's stall fault) and ``windows`` (table windows other leaves read,
    registered at their setup; LidarIn writes ``()`` there at setup if none is).
    Writes: ``table`` (360 distances, never wiped), ``readings`` (each the
    truncated mean of the table over the feeler angle +-``spread``),
    ``accepted`` / ``dropped`` / ``bytes_dropped`` counts, ``last_packet``,
    ``stamps`` (the clock time each angle was last refreshed by a *believed*
    sample, -inf before) and ``stale``, by the one rule of
    :mod:`rowpilot.core.freshness`: True while any feeler window or
    registered window has no fresh majority, from start-up, and from a stall
    on; False again only once a fresh full turn (``turn_coverage`` of the
    angles, refreshed since) has arrived and every window is fresh. A stall
    (``tick_late``) voids every stamp: bytes read after it arrived at unknown
    times. With no clock bound (capture replay, whose ``t`` is display only)
    nothing is stamped and ``stale`` stays False.
    Returns: SUCCESS every tick; a fault is data for the tree, not a failure.
    The distance stored for no return (0) or anything beyond is the robot
    model's LIDAR range (``robot.lidar.range``, 3000 mm for the tank).

    Args:
        source: binding name of the LIDAR byte source.
        spread: angles on each side of a feeler that its reading averages.
        feeler_angles: the nine feeler angles, in readings order.
        angle1_quirk: the original sensor's quirk: after a packet for angle 1,
            the table entry for angle 1 is overwritten with the entry for angle 0.
        stale_after: seconds after which a table angle is no longer fresh.
        turn_coverage: fraction of the 360 angles that must be refreshed
            before a stale LIDAR counts as fresh again.
    """

    INPUT_PORTS = {
        "tick_late": PortInformation(bool, description="the runner's stall fault"),
    }
    OUTPUT_PORTS = {
        # Read each tick; written only at setup, as () if no leaf registered a window yet.
        "windows": PortInformation(tuple, description="table windows other leaves read"),
        "table": PortInformation(np.ndarray, description="distance per degree, mm"),
        "stamps": PortInformation(np.ndarray, description="clock time each angle was last refreshed"),
        "readings": PortInformation(tuple, description="nine feeler readings"),
        "accepted": PortInformation(int, description="well-formed packets decoded since start"),
        "dropped": PortInformation(int, description="malformed or truncated frames dropped since start"),
        "bytes_dropped": PortInformation(int, description="bytes that were not part of an accepted packet"),
        "last_packet": PortInformation(float, description="clock time of the last accepted packet, s"),
        "stale": PortInformation(bool, description="the LIDAR fault: a window read has no fresh majority"),
    }
    WIRING = {
        "tick_late": keys.TICK_LATE,
        "windows": keys.LIDAR_WINDOWS,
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
        spread: int = 2,
        feeler_angles: list[int] = list(FEELER_ANGLES),
        angle1_quirk: bool = True,
        stale_after: float = STALE_AFTER,
        turn_coverage: float = TURN_COVERAGE,
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name)
        if len(feeler_angles) != 9 or not all(0 <= a < 360 for a in feeler_angles):
            raise ValueError("feeler_angles must be nine angles in 0..359")
        if stale_after <= 0:
            raise ValueError("stale_after must be positive")
        self.source_name = source
        self.max_range = robot.lidar.max_range_mm
        self.windows = feeler_indices(feeler_angles, spread)
        self.window_len = 2 * spread + 1
        self.angle1_quirk = angle1_quirk
        self.stale_after = stale_after
        self.fresh_turn = FreshTurn(turn_coverage, stale_after)  # raises on a bad coverage
        self.source: ByteSource | None = None
        self.clock: Clock | None = None
        # The readings index a Python list (several times cheaper than numpy
        # scalar access); ``table`` on the blackboard is a numpy copy written
        # per packet (copying the whole list each tick cost 10 µs).
        self._table = [0] * 360
        # A feeler's reading is computed again only when a packet changed an
        # angle of its window: ``_masks[angle]`` has bit i set when feeler i's
        # window holds that angle, ``_dirty[mask]`` lists the feelers of a mask.
        self._masks = [0] * 360
        for i, w in enumerate(self.windows):
            for a in w:
                self._masks[a] |= 1 << i
        self._dirty = _bits_set(len(self.windows))
        self._feelers = [sum([self._table[a] for a in w]) // self.window_len for w in self.windows]
        self._readings = tuple(self._feelers)

    def setup(self, **kwargs: Any) -> None:
        self.source = binding(kwargs, self.source_name, self, "LIDAR byte source")
        self.clock = kwargs.get("clock")
        self.decoder = lidar_decoder(getattr(self.source, "protocol", "ascii"))
        # The simulator's and the ASCII bridge's path: with a clock, a decoder that reports a believed
        # scan's steady run as a count is read in one pass (_update_steady). It writes an angle of the
        # table array only when its distance changes, so it needs the array to mirror the list from the
        # start: a leaf set up again after it ran (the list kept, the array new) takes the general path.
        self._steady = self.clock is not None and hasattr(self.decoder, "feed_steady") and not any(self._table)
        self._array = np.zeros(360, dtype=np.int32)
        self._last_packet = float("-inf")
        self._stale = self.clock is not None
        self.fresh_turn.restart(float("-inf"))
        self._void = float("-inf")  # stamps at or before this time do not count (a stall ended then)
        self._fresh_until = float("-inf")  # until then no window can go stale (WindowSet.fresh_until)
        self._judged: WindowSet | None = None  # built at the first tick, once every leaf has registered
        self._registered: tuple = ()
        self.bb.table = self._array
        self._stamps = np.full(360, float("-inf"))
        self.bb.stamps = self._stamps
        self.bb.readings = (0,) * 9
        self.bb.accepted = self.bb.dropped = self.bb.bytes_dropped = 0
        self.bb.last_packet = self._last_packet
        self.bb.stale = self._stale
        try:
            self.bb.windows
        except KeyError:  # a key that exists reads in one lookup on the tick path
            self.bb.windows = ()

    def update(self) -> Status:
        assert self.source is not None, "setup() binds the source"
        if self._steady and not self._flag("tick_late"):
            return self._update_steady()
        table, array = self._table, self._array
        clock = self.clock
        if clock is None:
            measurements = self.decoder.feed(self.source.read())
        else:
            now = clock()
            measurements, believed = self.decoder.feed_proven(self.source.read(), now)
        bb = self.bb
        if measurements:
            max_range, masks, quirk = self.max_range, self._masks, self.angle1_quirk
            changed = 0  # the feeler windows whose angles this tick changed
            for angle, distance in measurements:
                if distance == 0 or distance > max_range:
                    distance = max_range
                if table[angle] != distance:
                    table[angle] = distance
                    changed |= masks[angle]
                array[angle] = distance
                if angle == 1 and quirk:
                    if table[1] != table[0]:
                        table[1] = table[0]
                        changed |= masks[1]
                    array[1] = table[0]
            if changed:
                self._average(changed)
            bb.accepted = self.decoder.accepted
        bb.readings = self._readings
        bb.dropped = self.decoder.dropped
        bb.bytes_dropped = self.decoder.bytes_dropped
        if clock is not None:
            if measurements:
                self._last_packet = now
                bb.last_packet = now
            self._judge(believed, now)
        return Status.SUCCESS

    def _average(self, changed: int) -> None:
        """Average again the feeler windows in ``changed`` (a bitmask of windows): the readings."""
        table, feelers, windows, n = self._table, self._feelers, self.windows, self.window_len
        for i in self._dirty[changed]:
            feelers[i] = sum([table[a] for a in windows[i]]) // n
        self._readings = tuple(feelers)

    def _update_steady(self) -> Status:
        """``update`` with a clock, no stall and a decoder with ``feed_steady``: the same table, readings,
        stamps and judgement, in one pass over the tick's packets.

        Most ticks' packets are all the steady run of a believed scan (about ten
        in the simulator): each is written to the table and stamped with ``now``
        as it comes, with no list of believed pairs built and walked again.
        """
        now = self.clock()  # type: ignore[misc]
        measurements, steady, believed = self.decoder.feed_steady(self.source.read(), now)  # type: ignore[attr-defined, union-attr]
        bb = self.bb
        if measurements:
            table, array, stamps = self._table, self._array, self._stamps
            max_range, masks, quirk = self.max_range, self._masks, self.angle1_quirk
            if now <= self._void:
                steady = 0  # nothing arrived after a stall ended at or after now counts (as in _judge)
            changed = write_steady(measurements, steady, now, table, array, stamps, max_range, masks, quirk)
            if believed:
                void = self._void
                for angle, t in believed:
                    if t > void:
                        stamps[angle] = t
            if changed:
                self._average(changed)
            bb.accepted = self.decoder.accepted
        bb.readings = self._readings
        bb.dropped = self.decoder.dropped
        bb.bytes_dropped = self.decoder.bytes_dropped
        if measurements:
            self._last_packet = now
            bb.last_packet = now
        self._verdict(now)
        return Status.SUCCESS

    def _judge(self, believed: list[tuple[int, float]], now: float) -> None:
        stamps = self._stamps
        if self._flag("tick_late"):
            # A stall: what this tick read piled up at unknown times during it,
            # and what was stamped before it is as old as the stall. None counts.
            stamps.fill(float("-inf"))
            self.decoder.proof.reset()
            self._void = now
            self._raise(now)
        else:
            void = self._void
            for angle, t in believed:
                if t > void:
                    stamps[angle] = t
        self._verdict(now)

    def _verdict(self, now: float) -> None:
        """Judge the stamps: raise or clear ``stale`` (the rule of :mod:`rowpilot.core.freshness`)."""
        stamps = self._stamps
        try:
            registered = self.bb.windows
        except KeyError:  # no other leaf registered a window
            registered = ()
        judged = self._judged
        if judged is None or registered is not self._registered:  # the first tick, or a reloaded tree registered more
            judged = self._judged = WindowSet([*self.windows, *registered])
            self._registered = registered
            self._fresh_until = float("-inf")
        if not self._stale and now <= self._fresh_until:
            return  # no window can have gone stale since the last judgement (stamps only grew)
        stale = judged.stale(stamps, now, self.stale_after)
        if not stale:
            self._fresh_until = judged.fresh_until(stamps, self.stale_after)
        if stale:
            if not self._stale:
                self._raise(now)
            w = judged.windows[stale[0]]
            self.feedback_message = f"LIDAR stale: window {w[0]}..{w[-1]} deg has no fresh majority"
        elif self._stale:
            if self.fresh_turn.complete(stamps, now):
                self._stale = False
                self.feedback_message = ""
            else:
                self.feedback_message = f"LIDAR stale: {self.fresh_turn.count(stamps, now)} of {self.fresh_turn.needed} angles of a fresh turn"
        self.bb.stale = self._stale

    def _raise(self, now: float) -> None:
        self._stale = True
        self.fresh_turn.restart(now)

    def _flag(self, port: str) -> bool:
        try:
            return bool(getattr(self.bb, port))
        except KeyError:  # never written (a leaf tested alone): not set
            return False
