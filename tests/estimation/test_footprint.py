"""The footprint against the scan points: the strip ahead, an arc's sweep, a pivot's, the table's way (estimation/footprint.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.estimation.scan import mount
from rowpilot.estimation.footprint import TableWay, arc_distance, path_distance, pivot_clearance, pivot_distance
from tests.support.field_points import field_lines, segment_points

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


def test_an_arc_measures_the_travel_to_a_post_on_it() -> None:
    # A post on the arc of radius 1 m to the left, 1.2 m along it: out of the straight strip, on the arc.
    r, a = 1.0, 1.2
    pts = post(r * math.sin(a), r * (1 - math.cos(a)), 0.02)
    assert math.isinf(path_distance(pts, 0.3, 0.29, 1.2))
    d = arc_distance(pts, 1 / r, 0.3, 0.25, 0.04, 1.2)
    assert r * a - 0.3 - 0.1 <= d <= r * a - 0.3  # the front meets it a little before its middle is there
    assert math.isinf(arc_distance(pts, -1 / r, 0.3, 0.25, 0.04, 1.2))  # the other way: nowhere near it


def test_a_tight_arc_sees_its_swinging_tail() -> None:
    # Something 2 cm beside the right side near the tail: driving straight passes it, a tight left arc
    # swings the tail (the outer side) into it.
    pts = post(-0.25, -0.275, 0.005)
    assert math.isinf(arc_distance(pts, 0.0, 0.3, 0.25, 0.04, 0.43))
    assert arc_distance(pts, 1 / 0.3, 0.3, 0.25, 0.04, 0.43) < 0.3


def test_a_pivot_keeps_the_margin_off_its_front_and_back_edges_too() -> None:
    # Real field 178: a plant line's end at the front-left corner, the nearest point seen 4 cm before the
    # front edge and 2 cm outside the side. Pivoting right, the corner sweeps across it at once; the body
    # alone (no margin ahead of the front edge) would pass it by.
    post = np.array([[0.341], [0.272]])
    assert pivot_distance(post, -1.0, 0.30, 0.25, 0.04, 0.35) < 0.05
    assert pivot_distance(post, 1.0, 0.30, 0.25, 0.04, 0.35) == math.inf  # turning left swings away from it
    assert pivot_distance(post, -1.0, 0.30, 0.25, 0.0, 0.35) == math.inf  # no margin: only the body counts
    behind = -post  # the same at the back-right corner
    assert pivot_distance(behind, -1.0, 0.30, 0.25, 0.04, 0.35) < 0.05


def test_the_table_way_ahead_behind_and_round_a_pivot() -> None:
    way = TableWay(0.3, 0.25, 0.25)
    table = np.full(360, 3000, dtype=np.int32)
    stamps = np.zeros(360)
    assert not any(way.blocked(table, stamps, 0.1, d) for d in (-1, 0, 1))
    table[0] = 450  # 15 cm ahead of the front
    assert way.blocked(table, stamps, 0.1, 1) and not way.blocked(table, stamps, 0.1, -1)
    assert not way.blocked(table, np.full(360, -5.0), 0.1, 1)  # a stale reading is nothing
    table[0], table[90] = 3000, 350  # beside the robot, inside the pivot circle
    assert way.blocked(table, stamps, 0.1, 0) and not way.blocked(table, stamps, 0.1, 1)



def test_the_table_way_of_a_sensor_mounted_backwards_ahead_of_the_centre() -> None:
    # the LIDAR 0.25 m ahead, facing backwards: a post 0.15 m ahead of the front is 0.2 m from it, at its 180
    way = TableWay(0.3, 0.25, 0.25, mount((0.25, 0.0), 180.0))
    table = np.full(360, 3000, dtype=np.int32)
    stamps = np.zeros(360)
    assert not any(way.blocked(table, stamps, 0.1, d) for d in (-1, 0, 1))
    table[180] = 200
    assert way.blocked(table, stamps, 0.1, 1) and not way.blocked(table, stamps, 0.1, -1)
    assert not TableWay(0.3, 0.25, 0.25).blocked(table, stamps, 0.1, 1)  # read as at the centre: behind
    table[180], table[0] = 3000, 750  # 0.5 m behind the centre: 0.2 m behind the back
    assert way.blocked(table, stamps, 0.1, -1) and not way.blocked(table, stamps, 0.1, 1)
