"""ObstacleStop: stop short of what the goals would run into, go on when it is gone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.core import keys
from rowpilot.behaviours.obstacles import ObstacleStop
from rowpilot.estimation.footprint import arc_distance, path_distance, pivot_clearance, pivot_distance
from rowpilot.behaviours.testing import LeafHarness
from rowpilot.core.values import Goals

from tests.support.field_points import field_lines, segment_points

AISLE = segment_points(field_lines(), 5.0, 0.0, 0.0, noise=0.005)


def post(x: float, y: float = 0.0, r: float = 0.05) -> np.ndarray:
    a = np.linspace(0, 2 * math.pi, 24, endpoint=False)
    return np.vstack((x + r * np.cos(a), y + r * np.sin(a)))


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
    h = run(AISLE.copy(), drive, h)  # gone: but the last scan, made standing where it stands, saw it
    assert h.get(keys.GOALS) == Goals(0.0, 0.0) and h.get(keys.OBSTACLE_BLOCKED)
    h = run(AISLE.copy(), drive, h)  # gone from two scans
    assert h.get(keys.GOALS) == drive and not h.get(keys.OBSTACLE_BLOCKED)


def test_a_pivot_stops_when_the_swept_circle_would_touch() -> None:
    pivot = Goals(-0.3, 0.0)
    h = run(post(0.35, -0.2), pivot)
    assert h.get(keys.GOALS) == Goals(0.0, 0.0)
    h = run(post(0.9, -0.2), pivot, h)
    assert h.get(keys.GOALS) == Goals(0.0, 0.0)  # the scan before still stands
    h = run(post(0.9, -0.2), pivot, h)
    assert h.get(keys.GOALS) == pivot


def test_a_stopped_motion_does_not_resume_on_one_scan_that_misses_what_stopped_it() -> None:
    # Real field 178: a pivot stopped for a canopy's end; the next scan's fresh angles left that sector
    # out, the pivot resumed, and the scan after came too late: the corner touched the canopy.
    pivot = Goals(-0.36, 0.0)
    canopy = post(0.35, -0.2)
    h = run(canopy, pivot)
    assert h.get(keys.OBSTACLE_BLOCKED)
    for seen in (np.zeros((2, 0)), canopy, post(2.0), canopy):  # every other scan misses it
        h = run(seen, pivot, h)
        assert h.get(keys.GOALS) == Goals(0.0, 0.0) and h.get(keys.OBSTACLE_BLOCKED), seen
    drive = Goals(0.0, 1.0)
    h = run(np.hstack((AISLE, post(0.3 + 0.05 + 0.2))), drive)  # driving alike
    assert h.get(keys.OBSTACLE_BLOCKED)
    h = run(AISLE.copy(), drive, h)
    assert h.get(keys.OBSTACLE_BLOCKED)
    h = run(AISLE.copy(), drive, h)
    assert not h.get(keys.OBSTACLE_BLOCKED)


def test_standing_still_is_never_blocked() -> None:
    h = run(post(0.2), Goals(0.0, 0.0))
    assert not h.get(keys.OBSTACLE_BLOCKED)


# -- the path asked: arcs, reversing, pivots ---------------------------------------------------------

def askew(offset: float = 0.10, heading_deg: float = 10.0) -> np.ndarray:
    """The aisle seen from a robot put down ``offset`` m left of its middle, turned ``heading_deg`` left."""
    return segment_points(field_lines(), 0.6, offset, heading_deg, noise=0.003)


def test_a_plant_line_the_robot_steers_away_from_is_not_in_its_path() -> None:
    # 10 cm off, 10 degrees towards the left line: straight on, the line is in the strip 5 cm from the front.
    pts = askew()
    assert path_distance(pts, 0.3, 0.29, 1.2) < 0.1
    # Steering right, as the row follower asks (a turning goal of -0.5 at full forward: 0.28 m radius).
    assert arc_distance(pts, -0.5 * 1.25 / 0.175, 0.3, 0.25, 0.04, 0.43) > 0.38
    h = run(pts, Goals(-0.5, 1.0))
    assert h.get(keys.GOALS) == Goals(-0.5, 1.0) and not h.get(keys.OBSTACLE_BLOCKED)
    # Steering further into it is stopped.
    h = run(pts, Goals(0.3, 1.0))
    assert h.get(keys.GOALS) == Goals(0.0, 0.0) and h.get(keys.OBSTACLE_BLOCKED)


def test_reversing_is_stopped_by_what_is_behind_on_its_arc() -> None:
    behind = post(-0.3 - 0.05 - 0.2)  # 0.2 m behind the tail
    h = run(behind, Goals(0.0, -0.5))
    assert h.get(keys.GOALS) == Goals(0.0, 0.0) and h.get(keys.OBSTACLE_BLOCKED)
    h = run(behind, Goals(0.0, 0.5))  # forward: away from it
    assert h.get(keys.GOALS) == Goals(0.0, 0.5)


def test_a_pivot_is_judged_on_the_way_it_turns() -> None:
    # A post beside the left front corner, 6 cm off: turning left swings the corner into it, turning right away.
    pts = post(0.22, 0.33, 0.02)
    assert pivot_clearance(pts, 0.43) < 0  # inside the full circle either way
    assert pivot_distance(pts, +1.0, 0.3, 0.25, 0.04, 0.35) < 0.25
    assert math.isinf(pivot_distance(pts, -1.0, 0.3, 0.25, 0.04, 0.35))
    assert run(pts, Goals(0.3, 0.0)).get(keys.GOALS) == Goals(0.0, 0.0)
    assert run(pts, Goals(-0.3, 0.0)).get(keys.GOALS) == Goals(-0.3, 0.0)


def test_a_curve_that_would_touch_is_straightened_to_the_nearest_that_is_clear() -> None:
    # Stepping out round a crate on its right, the turn asks to swing back right too soon: the front right
    # corner would catch the crate's corner. Straight on is clear: it drives the nearest clear curve.
    crate = post(0.15, -0.36, 0.02)
    ask = Goals(-0.35, 0.8)
    h = run(crate, ask)
    out = h.get(keys.GOALS)
    assert not h.get(keys.OBSTACLE_BLOCKED) and out.forward == 0.8 and -0.35 < out.turning <= 0.0
    k = out.turning * 1.25 / (0.8 * 0.175)
    assert arc_distance(crate, k, 0.3, 0.25, 0.04, 0.43) > 0.38
    # Something straight ahead as well: nothing is clear, it stops.
    h = run(np.hstack((crate, post(0.6))), ask)
    assert h.get(keys.GOALS) == Goals(0.0, 0.0) and h.get(keys.OBSTACLE_BLOCKED)
