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
from typing import NamedTuple

import numpy as np

__all__ = ["StuckTimer", "Sidestep", "facing", "squeeze_target"]


class Sidestep(NamedTuple):
    """Where the aisle follower holds the robot off the aisle's middle to pass something beside its path."""

    bias: float  # m left of the aisle's middle (negative: right)
    aisle: int  # the aisle it is for (the pose's)
    direction: int  # +1 driving +x along the rows, -1 driving -x
    x_from: float  # the pose's x (m along the rows) where it was decided
    x_to: float  # the pose's x past which it ends: the robot's back past the farthest point it passes

    def bias_at(self, x: float, heading: float, aisle: int | None) -> float:
        """The bias while it holds for a pose (``x``, ``heading``) in ``aisle``: that aisle, that way along
        the rows, from ``x_from`` (0.5 m of slack behind it) to short of ``x_to``; else 0."""
        d = self.direction
        if aisle != self.aisle or facing(heading) != d or not self.x_from * d - 0.5 <= x * d < self.x_to * d:
            return 0.0
        return self.bias


def facing(heading: float) -> int:
    """+1 for a heading (rad, rows frame) with a part along +x, -1 along -x."""
    return 1 if math.cos(heading) >= 0 else -1


def squeeze_target(points: np.ndarray, left: float, right: float, slope: float, front: float, half_width: float,
                   margin: float = 0.05, look: float = 0.6, line_tol: float = 0.03,
                   ends: float = math.inf) -> tuple[float, float] | None:
    """Where across the robot's centre must be to pass what stands in the aisle ahead, and how far ahead it is.

    ``points`` ((2, n), robot frame, m) are the scan; ``left`` and
    ``right`` the aisle's plant lines' y at x = 0, ``slope`` their dy/dx
    (``AisleFit``). Over the corridor from the robot's back (``-front``) to
    ``look`` m past its front, every point inside the aisle by more than
    ``line_tol`` (the lines' own points, with their noise, are the lines),
    and the lines themselves, bound the centre: one left of the aisle's middle from above,
    one right of it from below, each by ``half_width + margin``. Only what
    stands short of ``ends`` (x, m, where the lines end ahead) counts: past
    the bed ends, in the headland, passing is the headland turn's. Returns
    (the y nearest 0 within the bounds, the farthest point's x ahead), or
    None when the bounds cross (no room: something in the middle, or on both
    sides) or nothing stands in the corridor ahead.
    """
    x, y = points[0], points[1]
    mid = 0.5 * (left + right)
    across = y - slope * x  # each point's offset at x = 0 along the lines' direction (to first order)
    # In the corridor and inside the aisle by more than the scan's noise: the lines' own points are the lines.
    inside = ((x >= -front) & (x <= min(front + look, ends)) & (across < left - line_tol)
              & (across > right + line_tol))
    if not np.any(inside & (x > front)):
        return None
    a, xs = across[inside], x[inside]
    hi = min(left, float(np.min(a[a >= mid]))) if np.any(a >= mid) else left
    lo = max(right, float(np.max(a[a < mid]))) if np.any(a < mid) else right
    upper, lower = hi - half_width - margin, lo + half_width + margin
    if lower > upper:
        return None
    return min(max(0.0, lower), upper), float(np.max(xs))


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
