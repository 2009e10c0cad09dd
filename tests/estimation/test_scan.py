"""table_points: the table's fresh returns as robot-frame points, de-skewed by the motion since each was sampled."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.estimation.scan import AT_CENTRE, mount, table_points


def wall_table(distance_mm: int = 1000) -> np.ndarray:
    return np.full(360, distance_mm, dtype=np.int32)


def test_points_are_ahead_and_left_in_metres() -> None:
    table = np.full(360, 3000, dtype=np.int32)
    table[0], table[90], table[270] = 1000, 450, 500
    pts = table_points(table, np.zeros(360), 0.1)
    assert pts.shape == (2, 3)
    got = sorted(zip(np.round(pts[0], 3), np.round(pts[1], 3)))
    assert got == sorted([(1.0, 0.0), (0.0, 0.45), (-0.0, -0.5)])


def test_stale_angles_no_returns_and_blind_zone_are_no_points() -> None:
    table = wall_table()
    table[10] = 3000  # no return
    table[20] = 50  # inside the blind zone
    stamps = np.zeros(360)
    stamps[30:40] = -1.0  # last refreshed 1.1 s before now: stale
    pts = table_points(table, stamps, 0.1, stale_after=0.5)
    assert pts.shape[1] == 360 - 1 - 1 - 10


def test_without_a_clock_every_angle_counts() -> None:
    stamps = np.full(360, -np.inf)
    assert table_points(wall_table(), stamps, None).shape[1] == 360


def test_a_point_taken_while_pivoting_is_turned_back_by_its_age() -> None:
    table = np.full(360, 3000, dtype=np.int32)
    table[0] = 1000  # a point straight ahead, 0.2 s old, while turning left at 0.5 rad/s
    stamps = np.full(360, 0.8)
    pts = table_points(table, stamps, 1.0, rate=0.5)
    # The robot has turned 0.1 rad left since: the point is now 0.1 rad to its right.
    assert math.atan2(pts[1, 0], pts[0, 0]) == pytest.approx(-0.1, abs=1e-9)


def test_a_point_taken_while_driving_is_nearer_by_the_distance_driven() -> None:
    table = np.full(360, 3000, dtype=np.int32)
    table[0] = 1000
    stamps = np.full(360, 0.6)
    pts = table_points(table, stamps, 1.0, speed=0.2)
    assert pts[0, 0] == pytest.approx(1.0 - 0.2 * 0.4)


def test_a_mounted_sensor_s_returns_are_placed_from_where_it_sits() -> None:
    # a LIDAR 0.2 m ahead and 0.05 m right of the centre, its angle 0 facing backwards: a return 1 m
    # at its angle 0 is 0.8 m behind the centre; at its angle 90 (its left: the robot's right) 0.5 m
    table = np.full(360, 3000, dtype=np.int32)
    table[0], table[90] = 1000, 500
    at = mount((0.2, -0.05), 180.0)
    pts = table_points(table, np.zeros(360), 0.1, at=at)
    got = sorted((round(float(x), 6), round(float(y), 6)) for x, y in pts.T)
    assert got == sorted([(-0.8, -0.05), (0.2, -0.55)])
    moving = table_points(table, np.zeros(360), 0.1, speed=0.5, rate=0.0, at=at)
    assert moving[0] == pytest.approx(pts[0] - 0.05)  # de-skewed about the centre as before: 0.1 s at 0.5 m/s


def test_at_the_centre_facing_ahead_the_points_are_the_original_s_floats() -> None:
    assert mount((0.0, 0.0), 0.0) is AT_CENTRE
    table = np.random.default_rng(3).integers(200, 2900, 360).astype(np.int32)
    stamps = np.linspace(-0.3, 0.0, 360)
    a = table_points(table, stamps, 0.05, speed=0.2, rate=0.4)
    b = table_points(table, stamps, 0.05, speed=0.2, rate=0.4, at=mount())
    assert a.tobytes() == b.tobytes()
