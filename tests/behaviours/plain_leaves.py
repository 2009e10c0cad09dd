"""fastleaves' hot paths written plainly, as they were before they were made fast: references for differential tests.

Each function here is the straightforward formulation of a fast path in
``rowpilot.behaviours`` (LidarIn, ObstacleStop, HeadlandTurn); the tests in
``test_fast_leaves.py`` patch them in and check that a run decides and writes
exactly as with the fast paths, tick for tick, and hold the fast functions
equal to them on generated inputs.
"""

from __future__ import annotations

import math

import numpy as np

from rowpilot.behaviours.base import Status
from rowpilot.core.freshness import fresh_mask
from rowpilot.behaviours.obstacles import first_touch, path_distance
from rowpilot.core.values import Goals


def arc_distance(points: np.ndarray, curvature: float, front: float, half_width: float, margin: float,
                 look: float, step: float = 0.02) -> float:
    """``obstacles.arc_distance``: the footprint swept over every near point, no ring around the turn centre."""
    if abs(curvature) < 0.01:
        return path_distance(points, front, half_width + margin, look)
    x, y = points
    reach = look + math.hypot(front, half_width + margin)
    near = x * x + y * y <= reach * reach
    if not near.any():
        return math.inf
    step /= 1.0 + abs(curvature) * math.hypot(front, half_width + margin)
    d = np.arange(0.0, look + 0.5 * step, step)
    th = curvature * d
    i = first_touch(points[:, near], np.sin(th) / curvature, (1.0 - np.cos(th)) / curvature, th,
                    front, half_width, margin, front_band=True)
    return math.inf if i is None else float(d[i])


def obstacle_update(self) -> Status:
    """``ObstacleStop.update``: every tick's messages formatted afresh."""
    bb = self.bb
    goals, points = bb.goals, bb.points
    if points is not self._points:  # new points (ScanPoints writes a new array): measure again
        self._points = points
        self._cache.clear()
        self._ahead = path_distance(points, self.front, self.half_width + self.margin, self.look)
        bb.ahead = self._ahead
    out = goals
    if abs(goals.forward) >= self.pivot_below:
        limit = self.resume_gap if self._stopped else self.stop_gap
        travel = self._travel(goals)
        stop = travel <= limit
        why = f"{travel:.2f} m along the path"
        if stop and goals.turning != 0:
            for cut in self.STRAIGHTEN:
                straighter = Goals(goals.turning * cut, goals.forward)
                if self._travel(straighter) > self.resume_gap:
                    out, stop = straighter, False
                    break
        self._stopped = stop
    elif goals.turning != 0:
        self._stopped = False
        stop = not self._pivot_clear(goals)
        why = "in the pivot's sweep"
    else:
        self._stopped = self._pivot_stopped = stop = False
        why = "standing"
    bb.blocked = stop
    if stop:
        bb.goals_out = Goals(0.0, 0.0)
        self.feedback_message = f"stopped: obstacle {why}"
    elif out is not goals:
        bb.goals_out = out
        self.feedback_message = f"the curve asked would touch ({why}): straightened to turning {out.turning:.2f}"
    else:
        self.feedback_message = "clear" if math.isinf(self._ahead) else f"nearest {self._ahead:.2f} m ahead"
    return Status.SUCCESS


def ascii_feed_proven(self, data: bytes, now: float) -> tuple[list[tuple[int, int]], list[tuple[int, float]]]:
    """``AsciiDecoder.feed_proven``: every measurement handed to ``ScanProof.feed`` as a sample."""
    out = self.feed(data)
    believed: list[tuple[int, float]] = []
    if out:
        self.proof.feed([(angle, False, angle) for angle, _ in out], now, believed)
    return out, believed


def find_lines(c: np.ndarray, bin_width: float = 0.03, min_count: int = 5, min_gap: float = 0.25) -> list[float]:
    """``turning.find_lines``: np.roll, one centre at a time, numpy scalars and ``mean``."""
    if c.size < min_count:
        return []
    lo = float(c.min()) - 3 * bin_width  # three empty bins each side: no peak at an edge
    idx = ((c - lo) / bin_width).astype(np.int64)
    counts = np.bincount(idx, minlength=int(idx.max()) + 4).astype(float)
    smooth = np.convolve(counts, [1.0, 2.0, 3.0, 2.0, 1.0], "same")
    peak = (smooth >= np.roll(smooth, 1)) & (smooth > np.roll(smooth, -1))
    order = np.flatnonzero(peak & (smooth >= 3 * min_count))
    order = order[np.argsort(-smooth[order])]
    lines: list[float] = []
    for i in order:
        centre = lo + (i + 0.5) * bin_width
        if all(abs(centre - other) >= min_gap for other in lines):
            lines.append(centre)
    out = []
    for centre in sorted(lines):
        near = np.abs(c - centre) <= 0.08
        if np.count_nonzero(near) >= min_count:
            out.append(float(c[near].mean()))
    return out



def headland_correct(self, points: np.ndarray) -> None:
    """``HeadlandTurn._correct``: each line's points one line at a time, numpy's ptp, mean, sort and median."""
    s, c = self._to_frame(points)
    bed = (s < 0.08) & (s > -2.5)
    sb, cb = s[bed], c[bed]
    lines = find_lines(cb)  # the plain one above
    if not lines:
        return
    # Heading: the lines' common slope ds -> dc (they run along s).
    sxx = sxy = 0.0
    ends = []
    members = []
    for line in lines:
        on = np.abs(cb - line) <= 0.06
        ls, lc = sb[on], cb[on]
        members.append((line, ls, lc))
        if ls.size >= 5 and np.ptp(ls) > 0.3:
            ds, dc = ls - ls.mean(), lc - lc.mean()
            sxx += float(ds @ ds)
            sxy += float(ds @ dc)
        if ls.size >= 3:
            ends.append(float(np.sort(ls)[-2]))
    if sxx > 0.05:
        dpsi = math.atan(sxy / sxx)
        self.psi -= dpsi
    # Along: the line ends lie at s = 0 (only ends near it: a line seen from afar may show no end).
    # The median over the lines seen: one line cut short by a gap, or an object in line
    # with one, is outvoted by the others.
    # Used only when three or more line ends agree: single plants with the last ones missing
    # end lines anywhere in the last metre, and that is no bed end to correct on.
    near_end = [e for e in ends if -0.8 < e < 0.8]
    if len(near_end) >= 3:
        med = float(np.median(near_end))
        if sum(abs(e - med) < 0.1 for e in near_end) >= 3:
            self.s -= 0.3 * med
    # Across: offsets from the map.
    if self.map:
        offsets = []
        for line, _, _ in members:
            nearest = min(self.map, key=lambda m: abs(m - line))
            if abs(nearest - line) < 0.2:
                offsets.append(line - nearest)
        if offsets:
            self.c -= 0.5 * float(np.median(offsets))
    for line, _, _ in members:
        corrected = line  # close enough for a new entry; corrected next scan
        if all(abs(corrected - m) >= 0.3 for m in self.map):
            self.map.append(corrected)
    self.map.sort()


def follow_route_blocked(self, now: float, direction: int) -> bool:
    """``FollowRoute._blocked``: every fresh table angle turned into a point and tested."""
    try:
        table, stamps = self.bb.table, self.bb.stamps
    except KeyError:
        return False
    r = np.asarray(table, dtype=float) / 1000.0
    ok = (r > 0) & fresh_mask(np.asarray(stamps, dtype=float), now)
    a = np.radians(np.arange(360))[ok]
    px, py = r[ok] * np.cos(a), r[ok] * np.sin(a)
    if direction == 0:
        return bool((np.hypot(px, py) < math.hypot(self.half_length, self.half_width) + 0.03).any())
    ahead = px * direction
    return bool(((ahead > self.half_length - 0.05) & (ahead < self.half_length + self.stop_distance)
                 & (np.abs(py) < self.half_width + 0.03)).any())
