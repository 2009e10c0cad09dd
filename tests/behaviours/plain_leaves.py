"""fastleaves' hot paths written plainly, as they were before they were made fast: references for differential tests.

Each function here is the straightforward formulation of a fast path in
``rowpilot.behaviours`` and ``rowpilot.estimation`` (LidarIn, ObstacleStop, the footprint's table way); the tests in
``test_fast_leaves.py`` patch them in and check that a run decides and writes
exactly as with the fast paths, tick for tick, and hold the fast functions
equal to them on generated inputs.
"""

from __future__ import annotations

import math

import numpy as np

from rowpilot.behaviours.base import Status
from rowpilot.core.freshness import fresh_mask
from rowpilot.estimation.footprint import first_touch, path_distance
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
        stood = self._stopped or self._pivot_stopped  # stopped: the last scan's points still stand where they were
        self._check = points if not stood or self._points is None else np.hstack((points, self._points))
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


def table_way_blocked(self, table, stamps, now: float, direction: int) -> bool:
    """``TableWay.blocked`` (FollowRoute's): every fresh table angle turned into a point and tested."""
    r = np.asarray(table, dtype=float) / 1000.0
    ok = (r > 0) & fresh_mask(np.asarray(stamps, dtype=float), now)
    a = np.radians(np.arange(360))[ok]
    px, py = r[ok] * np.cos(a), r[ok] * np.sin(a)
    if direction == 0:
        return bool((np.hypot(px, py) < math.hypot(self.half_length, self.half_width) + 0.03).any())
    ahead = px * direction
    return bool(((ahead > self.half_length - 0.05) & (ahead < self.half_length + self.stop_distance)
                 & (np.abs(py) < self.half_width + 0.03)).any())


def patch(monkeypatch) -> None:
    """Put every plain formulation above in place of its fast path, with the LIDAR path's older ones
    (tests/plain_paths.py): tests/behaviours/test_fast_leaves.py."""
    from rowpilot.behaviours import obstacles
    from rowpilot.behaviours.lidar import LidarIn
    from rowpilot.core.wire.lidar_ascii import AsciiDecoder
    from rowpilot.core.wire.scan_proof import ScanProof
    from rowpilot.estimation import footprint
    from tests import plain_paths

    monkeypatch.setattr(AsciiDecoder, "feed", plain_paths.ascii_feed)
    monkeypatch.setattr(AsciiDecoder, "feed_proven", ascii_feed_proven)
    monkeypatch.delattr(AsciiDecoder, "feed_steady")  # LidarIn takes its general path
    monkeypatch.setattr(ScanProof, "feed", plain_paths.proof_feed)
    monkeypatch.setattr(LidarIn, "update", plain_paths.lidar_update)
    monkeypatch.setattr(obstacles, "arc_distance", arc_distance)
    monkeypatch.setattr(obstacles.ObstacleStop, "update", obstacle_update)
    monkeypatch.setattr(footprint.TableWay, "blocked", table_way_blocked)
