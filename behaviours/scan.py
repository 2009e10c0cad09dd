"""Scan points: the fresh angles of the LIDAR table as points in the robot frame (estimation/scan.py).

The field mission's leaves (rows.py, the headland turn's, obstacles.py) work
on points, not on feeler windows: ``ScanPoints`` turns every table angle whose
stamp is fresh (``freshness.fresh_mask``) and that holds a return into a
point ``x`` ahead / ``y`` left, in metres, de-skewed by the motion the goals
asked for since it was sampled.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.core.freshness import STALE_AFTER
from rowpilot.core.io import Clock
from rowpilot.core.values import Goals
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel
from rowpilot.estimation.scan import mount, table_points

__all__ = ["ScanPoints", "table_points"]


class ScanPoints(Leaf):
    """Write the fresh LIDAR returns as robot-frame points, every ``period`` s of the bound clock.

    Between two updates the points are left as they are (the scan changes by
    a few angles a tick; fitting lines every tick would cost more than the
    rest of the tree). The motion used for de-skewing is what the goals of
    the previous tick ask of the robot model (``RobotModel.motion``: 0.175
    m/s at forward 1 and 1.25 rad/s at turning 1 for the tank); the range
    limits and the mounting pose (offset, yaw) are its LIDAR's (``robot.lidar``).

    Reads: ``table``, ``stamps``, ``goals``, the clock bound as ``clock``.
    Writes: ``points`` ((2, n) float array, m), ``time`` (clock time of the points).
    Returns: SUCCESS.

    Args:
        period: s between two updates of the points.
        stale_after: s; older table angles are not used (freshness.fresh_mask).
    """

    INPUT_PORTS = {
        "table": PortInformation(np.ndarray, description="the LIDAR table: mm per whole degree, CCW"),
        "stamps": PortInformation(np.ndarray, description="clock time each table angle was refreshed, s"),
        "goals": PortInformation(Goals, description="the goals of the last tick: the motion to de-skew by"),
    }
    OUTPUT_PORTS = {"points": PortInformation(np.ndarray, description="the fresh returns, robot frame (x ahead, y left), m"),
                    "time": PortInformation(float, description="clock time the points were made at, s")}
    WIRING = {"table": keys.LIDAR_TABLE, "stamps": keys.LIDAR_STAMPS, "goals": keys.GOALS,
              "points": keys.SCAN_POINTS, "time": keys.SCAN_TIME}

    def __init__(
        self,
        name: str | None = None,
        period: float = 0.1,
        stale_after: float = STALE_AFTER,
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name or "Scan points")
        if period < 0 or stale_after <= 0:
            raise ValueError("need period >= 0 and stale_after > 0")
        self.period, self.stale_after = period, stale_after
        self.max_range, self.min_range = robot.lidar.max_range_mm, robot.lidar.min_range_mm
        self.speed_per_forward, self.rate_per_turning = robot.speed_per_forward, robot.rate_per_turning
        self.at = mount(robot.lidar.offset, robot.lidar.yaw)
        self.clock: Clock | None = None
        self._next = float("-inf")

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)
        self.bb.points = np.zeros((2, 0))
        self.bb.time = float("-inf")
        self._next = float("-inf")

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        now = self.clock()
        if now < self._next:
            return Status.SUCCESS
        self._next = now + self.period
        bb = self.bb
        try:
            goals = bb.goals
        except KeyError:  # first tick: nothing has asked for motion yet
            goals = Goals(0.0, 0.0)
        pts = table_points(bb.table, bb.stamps, now, self.stale_after, self.max_range, self.min_range,
                           goals.forward * self.speed_per_forward, goals.turning * self.rate_per_turning, self.at)
        bb.points = pts
        bb.time = now
        self.feedback_message = f"{pts.shape[1]} points"
        return Status.SUCCESS
