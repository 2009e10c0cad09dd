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

from rowpilot.behaviours.obstacles import first_touch, path_distance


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
