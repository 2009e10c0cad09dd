"""Obstacles in the path: stop short of anything the motion asked for would run into.

``ObstacleStop`` sits between the module that chose the goals and
``MotorsOut``: it looks at the scan points in the strip the robot's
footprint sweeps ahead (its width plus a margin) and, when one is within
``stop_gap`` of the robot's front, replaces the goals with a stop. A pivot
(turning with no forward goal) is stopped when a point lies within the
circle the footprint sweeps. Driving resumes by itself when the path is
clear again (``resume_gap`` > ``stop_gap``: a hysteresis), so a person who
walks away lets the robot go on. The distance is written for the modules
that plan around it (a headland turn passes an obstacle when there is room).
"""

from __future__ import annotations

import math

import numpy as np

from rowpilot.behaviours import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.behaviours.values import Goals


def path_distance(points: np.ndarray, front: float, half_width: float, look: float) -> float:
    """m from the robot's front (``front`` m ahead of the reference point) to the nearest point in its strip.

    The strip is ``|y| <= half_width`` and ``front - 0.05 <= x <= front + look``
    (a point just behind the front edge counts: it is already touching);
    ``inf`` when nothing is in it.
    """
    x, y = points
    inside = (np.abs(y) <= half_width) & (x >= front - 0.05) & (x <= front + look)
    if not inside.any():
        return math.inf
    return max(0.0, float(x[inside].min()) - front)


def pivot_clearance(points: np.ndarray, radius: float) -> float:
    """m from the circle of ``radius`` the footprint sweeps in a pivot to the nearest point (negative: inside)."""
    x, y = points
    if x.size == 0:
        return math.inf
    return float(np.sqrt((x * x + y * y).min())) - radius


class ObstacleStop(Leaf):
    """Replace the goals with a stop when the motion they ask for would run into something.

    Forward motion is stopped when a scan point lies in the strip ahead
    (``half_width + margin`` either side of the axis) within ``stop_gap`` of
    the front; it resumes when the nearest is farther than ``resume_gap``.
    A pivot (forward goal below ``pivot_below``) is stopped when a point is
    within ``margin`` of the circle the footprint sweeps.

    Reads: ``goals``, ``points``. Writes: ``goals`` (unchanged or a stop),
    ``ahead`` (m from the front to the nearest point in the strip, within
    ``look``; inf none), ``blocked``. Returns: SUCCESS.

    Args:
        length: m, the footprint along the heading (centred on the reference point).
        width: m, the footprint across.
        margin: m added to the half width for the strip, and to the pivot circle.
        stop_gap: m from the front at which it stops (0.2 m clearance plus
            the distance driven on one LIDAR turn's latency and braking).
        resume_gap: m the nearest point must be beyond to drive again.
        look: m ahead of the front it reports obstacles within.
        pivot_below: forward goal below which a motion counts as a pivot.
    """

    INPUT_PORTS = {"goals": PortInformation(Goals), "points": PortInformation(np.ndarray)}
    OUTPUT_PORTS = {"ahead": PortInformation(float), "blocked": PortInformation(bool)}
    WIRING = {"goals": keys.GOALS, "points": keys.SCAN_POINTS, "ahead": keys.OBSTACLE_AHEAD,
              "blocked": keys.OBSTACLE_BLOCKED}

    def __init__(
        self,
        name: str | None = None,
        length: float = 0.60,
        width: float = 0.50,
        margin: float = 0.04,
        stop_gap: float = 0.30,
        resume_gap: float = 0.38,
        look: float = 1.2,
        pivot_below: float = 0.2,
    ) -> None:
        super().__init__(name or "Obstacle stop")
        if length <= 0 or width <= 0 or margin < 0 or not 0 < stop_gap < resume_gap <= look:
            raise ValueError("need length, width > 0, margin >= 0, 0 < stop_gap < resume_gap <= look")
        self.front, self.half_width = length / 2, width / 2 + margin
        self.radius = math.hypot(length / 2, width / 2) + margin
        self.stop_gap, self.resume_gap, self.look = stop_gap, resume_gap, look
        self.pivot_below = pivot_below
        self._stopped = False

    def wire(self, remap: dict[str, str] | None = None, namespace: str = "/") -> None:
        super().wire(remap, namespace)
        import py_trees

        self.register_extra("goals_out", self.key_of("goals"), py_trees.common.Access.WRITE)

    def setup(self, **kwargs: object) -> None:
        self._stopped = False
        self._points: np.ndarray | None = None
        self._ahead = self._clearance = math.inf
        self.bb.ahead = math.inf
        self.bb.blocked = False

    def update(self) -> Status:
        bb = self.bb
        goals, points = bb.goals, bb.points
        if points is not self._points:  # new points (ScanPoints writes a new array): measure again
            self._points = points
            self._ahead = path_distance(points, self.front, self.half_width, self.look)
            self._clearance = pivot_clearance(points, self.radius)
            bb.ahead = self._ahead
        ahead = self._ahead
        if goals.forward >= self.pivot_below:
            limit = self.resume_gap if self._stopped else self.stop_gap
            stop = ahead <= limit
        elif abs(goals.turning) > 0:
            stop = self._clearance < 0
        else:
            stop = False
        self._stopped = stop
        bb.blocked = stop
        if stop:
            bb.goals_out = Goals(0.0, 0.0)
            self.feedback_message = f"stopped: obstacle {ahead:.2f} m ahead"
        else:
            self.feedback_message = "clear" if math.isinf(ahead) else f"nearest {ahead:.2f} m ahead"
        return Status.SUCCESS
