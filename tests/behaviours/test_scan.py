"""ScanPoints: the scan points every period of the bound clock, de-skewed by what the robot model makes of the goals."""

from __future__ import annotations

import numpy as np
import pytest

from rowpilot.core import keys
from rowpilot.behaviours.scan import ScanPoints
from rowpilot.estimation.robot import GoalMapping, RobotModel
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core.values import Goals


def wall_table(distance_mm: int = 1000) -> np.ndarray:
    return np.full(360, distance_mm, dtype=np.int32)


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_scan_points_updates_every_period_from_the_clock() -> None:
    clock = Clock()
    h = LeafHarness(ScanPoints(period=0.1), {keys.LIDAR_TABLE: wall_table(), keys.LIDAR_STAMPS: np.zeros(360),
                                             keys.GOALS: Goals(0.0, 0.0)}, bindings={"clock": clock})
    assert h.tick() == Status.SUCCESS
    assert h.get(keys.SCAN_POINTS).shape == (2, 360) and h.get(keys.SCAN_TIME) == 0.0
    clock.t = 0.05
    h.tick()
    assert keys.SCAN_POINTS not in h.written  # within the period: left as it was
    clock.t = 0.1
    h.tick()
    assert h.get(keys.SCAN_TIME) == 0.1
    clock.t = 0.7  # every angle now older than stale_after (0.5 s): no points at all
    h.tick()
    assert h.get(keys.SCAN_POINTS).shape == (2, 0)


def test_scan_points_needs_a_clock() -> None:
    with pytest.raises(RuntimeError, match="clock"):
        LeafHarness(ScanPoints(), {keys.LIDAR_TABLE: wall_table(), keys.LIDAR_STAMPS: np.zeros(360)})


def test_the_de_skewing_motion_is_the_robot_model_s() -> None:
    clock = Clock()
    table = np.full(360, 3000, dtype=np.int32)
    table[0] = 1000
    bb = {keys.LIDAR_TABLE: table, keys.LIDAR_STAMPS: np.full(360, -0.4), keys.GOALS: Goals(0.0, 1.0)}
    ahead = []
    for robot in (RobotModel(), RobotModel(goals=GoalMapping(speed_multiplier=0.7))):
        h = LeafHarness(ScanPoints(robot=robot), dict(bb), bindings={"clock": clock})
        h.tick()
        ahead.append(float(h.get(keys.SCAN_POINTS)[0, 0]))
    # 0.4 s old at 0.175 m/s (the tank) and at 0.35 m/s (twice the multiplier)
    assert ahead == pytest.approx([1.0 - 0.4 * 0.175, 1.0 - 0.4 * 0.35])
