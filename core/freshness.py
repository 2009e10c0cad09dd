"""When a LIDAR reading may be used: the one freshness rule.

``LidarIn`` stamps every table angle with the bound clock's time when a
*believed* sample for it arrives (``/lidar/stamps``; -inf for an angle never
seen). A sample is believed once the stream it belongs to is proven to be a
scan (``rowpilot.core.wire.scan_proof``). On those stamps:

- **An angle is fresh** when its stamp is within ``stale_after`` of now
  (:func:`fresh_mask`). A leaf that uses table angles one by one (a line fit
  over the whole table) uses only the fresh ones.
- **A window is fresh** when a strict majority of its angles is fresh
  (:func:`window_needs`): one missed angle (the simulator misses 0.2 % of
  them) cannot stop the robot, a stuck or half-turn sensor stops it within
  ``stale_after``, and the median of a fresh window always lies between two
  fresh values. Every window a leaf reads is judged by LidarIn before any
  module runs: its nine feeler windows and the windows other leaves register
  (:class:`WindowSet`, the ``/lidar/windows`` key); one stale window raises
  ``/faults/lidar_stale``.
- **The fault clears after a fresh full turn**: ``turn_coverage`` of the 360
  angles refreshed since the fault was raised and fresh now
  (:class:`FreshTurn`), with every window fresh. The LIDAR drivers use the
  same class after a reconnection (``rowpilot.hardware.lidar``).

With no clock bound (capture replay without ``clock``) nothing is judged
stale, as the original robot had no clock.
"""

from __future__ import annotations

import math
from typing import Any
from typing import Iterable, Sequence

import numpy as np

#: Seconds after which a table angle no longer counts (LidarIn's default ``stale_after``).
STALE_AFTER = 0.5
#: Fraction of the 360 angles a fresh full turn needs (LidarIn's default ``turn_coverage``).
TURN_COVERAGE = 0.9

Window = tuple[int, ...]


def fresh_mask(stamps: np.ndarray, now: float | None, stale_after: float = STALE_AFTER) -> np.ndarray:
    """A bool array over ``stamps``: True where the angle was refreshed within ``stale_after`` of ``now``."""
    if now is None:
        return np.ones(stamps.shape, dtype=bool)
    return (now - stamps) <= stale_after


def window(angle: int, spread: int) -> Window:
    """The table indices ``angle - spread .. angle + spread``, wrapping at 360."""
    return tuple((angle + d) % 360 for d in range(-spread, spread + 1))


def window_needs(size: int) -> int:
    """Fresh angles a window of ``size`` angles needs to be fresh: a strict majority."""
    return size // 2 + 1


def needed_angles(coverage: float) -> int:
    """Angles a fresh full turn needs: ``ceil(coverage * 360)``, immune to float noise (0.55 -> 198)."""
    if not 0.0 < coverage <= 1.0:
        raise ValueError("turn_coverage must be in (0, 1]")
    return math.ceil(round(coverage * 360, 6))


def register_windows(bb: Any, windows: list[tuple[int, ...]]) -> None:
    """Register table windows a leaf reads, for LidarIn to judge: call from the leaf's ``setup``.

    ``bb`` is the leaf's blackboard client with a ``windows`` output port wired
    to ``/lidar/windows`` (``keys.LIDAR_WINDOWS``).
    """
    try:
        known = tuple(bb.windows)
    except KeyError:  # the first leaf to register
        known = ()
    bb.windows = known + tuple(w for w in windows if w not in known)


class WindowSet:
    """Windows of the table judged together: which of them are stale now, and until when none can be.

    Both judgements read the windows' stamps once (one ``take``, as Python
    floats) and walk them in typed loops: this module is compiled (mypyc), and
    a judgement of nine 5-angle windows in numpy calls cost 30-35 µs each, a
    few % of the field mission's tick. The same floats are compared and added,
    so the answers are the same bit for bit (the order statistic is a sort).
    """

    def __init__(self, windows: Iterable[Sequence[int]] = ()) -> None:
        self.windows: list[Window] = []
        self._flat = np.zeros(0, dtype=np.intp)  # every window's angles, one after another
        self._sizes: list[int] = []  # per window: its angles
        self._needs: list[int] = []  # per window: the fresh angles it needs (window_needs)
        self.add(windows)

    def add(self, windows: Iterable[Sequence[int]]) -> None:
        for w in windows:
            w = tuple(int(a) % 360 for a in w)
            if w and w not in self.windows:
                self.windows.append(w)
        self._flat = np.array([a for w in self.windows for a in w], dtype=np.intp)
        self._sizes = [len(w) for w in self.windows]
        self._needs = [window_needs(len(w)) for w in self.windows]

    def stale(self, stamps: np.ndarray, now: float, stale_after: float = STALE_AFTER) -> list[int]:
        """Indices (into ``windows``) of the windows with fewer fresh angles than :func:`window_needs`."""
        values: list[float] = stamps.take(self._flat).tolist()
        out: list[int] = []
        j = 0
        for i in range(len(self._sizes)):
            n = self._sizes[i]
            fresh = 0
            for k in range(j, j + n):
                if now - values[k] <= stale_after:  # fresh_mask's test, the same float operations
                    fresh += 1
            j += n
            if fresh < self._needs[i]:
                out.append(i)
        return out

    def fresh_until(self, stamps: np.ndarray, stale_after: float = STALE_AFTER) -> float:
        """The last moment at which every window is still fresh if no stamp changes (stamps only grow).

        A window stays fresh while its ``need``-th newest stamp is within
        ``stale_after``; LidarIn judges again only after this moment or when a
        stamp was voided, which saves the judgement on most ticks.
        """
        values: list[float] = stamps.take(self._flat).tolist()
        until = math.inf
        oldest = math.inf  # the least of the windows' need-th newest stamps
        j = 0
        for i in range(len(self._sizes)):
            n = self._sizes[i]
            m = n - self._needs[i]
            # The window's m-th smallest stamp (np.partition's kth, sorted()[m]): the stamp with at most m
            # below it and more than m at or below it; a few compares on native floats, no list sorted.
            kth = math.inf
            for a in range(j, j + n):
                v = values[a]
                below = at_or_below = 0
                for b in range(j, j + n):
                    w = values[b]
                    if w < v:
                        below += 1
                    if w <= v:
                        at_or_below += 1
                if below <= m < at_or_below:
                    kth = v
                    break
            if kth < oldest:
                oldest = kth
            j += n
        if self._sizes:
            until = min(until, oldest + stale_after)
        # One ulp early: (kth + stale_after) - kth may round above stale_after.
        return math.nextafter(until, -math.inf)


class FreshTurn:
    """Has a fresh full turn arrived since ``since``? The one rule for clearing a stale LIDAR.

    ``complete(stamps, now)``: at least ``needed_angles(coverage)`` angles were
    refreshed after ``since`` and are fresh at ``now``.
    """

    def __init__(self, coverage: float = TURN_COVERAGE, stale_after: float = STALE_AFTER) -> None:
        self.needed = needed_angles(coverage)
        self.stale_after = stale_after
        self.since = float("-inf")

    def restart(self, since: float) -> None:
        """Count only angles refreshed after ``since`` (the moment the data stopped counting)."""
        self.since = since

    def count(self, stamps: np.ndarray, now: float) -> int:
        return int(np.count_nonzero((stamps > self.since) & ((now - stamps) <= self.stale_after)))

    def complete(self, stamps: np.ndarray, now: float) -> bool:
        return self.count(stamps, now) >= self.needed
