"""ObstacleStop: stop short of what the goals would run into, go on when it is gone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.behaviours import keys
from rowpilot.behaviours.obstacles import ObstacleStop, path_distance, pivot_clearance
from rowpilot.behaviours.testing import LeafHarness
from rowpilot.behaviours.values import Goals

from .field_points import field_lines, segment_points

AISLE = segment_points(field_lines(), 5.0, 0.0, 0.0, noise=0.005)


def post(x: float, y: float = 0.0, r: float = 0.05) -> np.ndarray:
    a = np.linspace(0, 2 * math.pi, 24, endpoint=False)
    return np.vstack((x + r * np.cos(a), y + r * np.sin(a)))


def test_the_plant_lines_beside_the_path_are_not_obstacles() -> None:
    assert math.isinf(path_distance(AISLE, 0.3, 0.29, 1.2))


def test_a_post_ahead_is_measured_from_the_front() -> None:
    pts = np.hstack((AISLE, post(1.2)))
    assert path_distance(pts, 0.3, 0.29, 1.2) == pytest.approx(1.2 - 0.05 - 0.3, abs=0.01)
    assert math.isinf(path_distance(np.hstack((AISLE, post(1.2, y=0.40))), 0.3, 0.29, 1.2))  # beside the strip


def test_pivot_clearance_is_negative_inside_the_swept_circle() -> None:
    assert pivot_clearance(post(0.35, 0.2), 0.43) < 0 < pivot_clearance(post(0.8, 0.2), 0.43)


def run(points: np.ndarray, goals: Goals, h: LeafHarness | None = None) -> LeafHarness:
    if h is None:
        h = LeafHarness(ObstacleStop(), {keys.GOALS: goals, keys.SCAN_POINTS: points})
    else:
        h.set_key(keys.GOALS, goals)
        h.set_key(keys.SCAN_POINTS, points)
    h.tick()
    return h


def test_it_stops_at_least_the_gap_before_an_obstacle_and_goes_on_when_it_is_gone() -> None:
    drive = Goals(0.1, 1.0)
    h = run(np.hstack((AISLE, post(1.5))), drive)
    assert h.get(keys.GOALS) == drive and not h.get(keys.OBSTACLE_BLOCKED)
    h = run(np.hstack((AISLE, post(0.3 + 0.05 + 0.28))), drive, h)  # 0.28 m from the front: within 0.30
    assert h.get(keys.GOALS) == Goals(0.0, 0.0) and h.get(keys.OBSTACLE_BLOCKED)
    h = run(np.hstack((AISLE, post(0.3 + 0.05 + 0.34))), drive, h)  # 0.34 m: still within the resume gap
    assert h.get(keys.GOALS) == Goals(0.0, 0.0)
    h = run(AISLE.copy(), drive, h)  # gone
    assert h.get(keys.GOALS) == drive and not h.get(keys.OBSTACLE_BLOCKED)


def test_a_pivot_stops_when_the_swept_circle_would_touch() -> None:
    pivot = Goals(-0.3, 0.0)
    h = run(post(0.35, -0.2), pivot)
    assert h.get(keys.GOALS) == Goals(0.0, 0.0)
    h = run(post(0.9, -0.2), pivot, h)
    assert h.get(keys.GOALS) == pivot


def test_standing_still_is_never_blocked() -> None:
    h = run(post(0.2), Goals(0.0, 0.0))
    assert not h.get(keys.OBSTACLE_BLOCKED)
