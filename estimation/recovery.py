"""How long the robot has been stuck: stopped by an obstacle and not got on since (the recovery's clock).

An episode starts the first tick the motion asked is stopped for an
obstacle. It lasts, through the recovery's own manoeuvres (a wait, a back
off, a try again, a call for help standing), until the robot gets on: it is
``progress`` m from where it was first stopped, or it has not been stopped
for ``free_s`` s (while no call stands), or a call stood and was answered,
or a call stands and the path ahead, blocked when the episode began, has
been clear for ``clear`` m for ``clear_s`` s on end (the cause went by
itself: one scan is not enough, as a scan's noise can leave a canopy that
grazes the footprint's margin out of one scan and not the next; a call
cleared on such a scan was raised again 45 s later at the same place, with
nothing changed, seed 130's eight calls in aisle 1). Plain Python: the leaf
``Stuck`` (behaviours/recovery.py) is its adapter.
"""

from __future__ import annotations

import math

__all__ = ["StuckTimer"]


class StuckTimer:
    """Seconds stuck (:meth:`update`); 0 while the robot is not stuck."""

    def __init__(self, progress: float = 1.0, free_s: float = 10.0, clear: float = 1.0,
                 clear_s: float = 1.0) -> None:
        if progress <= 0 or free_s <= 0 or clear <= 0 or clear_s < 0:
            raise ValueError("need progress > 0, free_s > 0, clear > 0 and clear_s >= 0")
        self.progress, self.free_s, self.clear, self.clear_s = progress, free_s, clear, clear_s
        self.since: float | None = None  # clock time the episode began
        self._where: tuple[float, float] | None = None
        self._last_blocked = -math.inf
        self._ahead_then = math.inf
        self._called = False
        self._clear_since: float | None = None  # with a call standing: since when the path ahead is clear

    @property
    def stuck(self) -> bool:
        """An episode is under way: :meth:`update` must be called whatever ``blocked`` is (when not
        stuck and not blocked it returns 0.0 and changes nothing, whatever its other arguments)."""
        return self.since is not None

    def update(self, now: float, blocked: bool, where: tuple[float, float] | None, calling: bool,
               ahead: float) -> float:
        """This tick: whether the motion asked was stopped, where the robot is (None: unknown),
        whether a call for help stands, the free path straight ahead (m). Returns the seconds stuck."""
        if self.since is not None and self._ended(now, where, calling, ahead):
            self.since = None
        if self.since is None:
            if not blocked:
                return 0.0
            self.since, self._where, self._ahead_then, self._called = now, where, ahead, False
            self._clear_since = None
        if blocked:
            self._last_blocked = now
        self._called = self._called or calling
        return now - self.since

    def _ended(self, now: float, where: tuple[float, float] | None, calling: bool, ahead: float) -> bool:
        if self._called and not calling:
            return True  # the call was answered (or cleared): try afresh
        if calling:
            # the cause went by itself: what stood straight ahead is gone, and stays gone for clear_s
            if not self._ahead_then < self.clear <= ahead:
                self._clear_since = None
                return False
            if self._clear_since is None:
                self._clear_since = now
            return now - self._clear_since >= self.clear_s
        if now - self._last_blocked > self.free_s:
            return True
        w0 = self._where
        return w0 is not None and where is not None and math.hypot(where[0] - w0[0], where[1] - w0[1]) >= self.progress
