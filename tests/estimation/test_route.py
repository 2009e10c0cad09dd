"""The route home and back: turns and straight legs through the headlands (estimation/route.py)."""

from __future__ import annotations

import math

import pytest

from rowpilot.estimation.localiser import Lattice, Pose
from rowpilot.estimation.route import Leg, in_aisle, leg_to_go, plan_route

LAT = Lattice(aisle_width=0.9, pitch=1.7, x_lo=-0.5, x_hi=9.5)
HOME = Pose(-1.5, 0.0, 0.0)  # default.yaml: 1 m beyond the start-side bed ends, in line with aisle 0


def kinds(legs: list[Leg]) -> list[str]:
    return [("R" if leg.reverse else "L") if leg.kind == "line" else "T" for leg in legs]


def test_facing_away_from_home_it_reverses_out_then_drives_the_headland() -> None:
    legs = plan_route(Pose(5.0, -3.4, 0.0), HOME, LAT, goal_is_home=True)  # aisle 2, facing the far end
    assert kinds(legs) == ["R", "T", "L"]
    out, turn, along = legs
    assert (out.x0, out.y0, out.x1, out.y1) == pytest.approx((5.0, -3.4, -1.5, -3.4))  # the lane at home's x
    assert turn.heading == pytest.approx(math.pi / 2)  # to the left, towards aisle 0
    assert (along.x1, along.y1) == pytest.approx((-1.5, 0.0))


def test_facing_home_it_drives_out_forward() -> None:
    legs = plan_route(Pose(5.0, -3.4, math.pi), HOME, LAT, goal_is_home=True)
    assert kinds(legs) == ["L", "T", "L"]
    assert legs[1].heading == pytest.approx(math.pi / 2)


def test_home_in_its_own_aisle_is_one_leg_and_a_lane_nearer_than_home() -> None:
    legs = plan_route(Pose(4.0, 0.01, 0.0), HOME, LAT, goal_is_home=True)
    assert kinds(legs) == ["R"] and (legs[0].x1, legs[0].y1) == pytest.approx((-1.5, 0.01))  # along its centre line
    near = Pose(-0.7, 0.0, 0.0)  # home closer to the bed ends than the 0.7 m lane
    legs = plan_route(Pose(4.0, -1.7, 0.0), near, LAT, goal_is_home=True)
    assert legs[0].x1 == pytest.approx(-1.2)  # the lane, 0.7 m out
    assert (legs[-1].x1, legs[-1].y1) == pytest.approx((-0.7, 0.0))  # then on to home


def test_back_to_where_it_left_facing_the_way_it_picked() -> None:
    left = Pose(5.0, -3.4, 0.02)
    at_home = Pose(-1.5, 0.0, math.pi / 2)
    legs = plan_route(at_home, left, LAT)
    assert kinds(legs) == ["T", "L", "T", "L"]  # along the lane, turn into aisle 2, drive in to x = 5
    assert legs[0].heading == pytest.approx(-math.pi / 2)
    assert legs[2].heading == pytest.approx(0.0)
    assert (legs[3].x1, legs[3].y1) == pytest.approx((5.0, -3.4)) and not legs[3].reverse
    # Left facing home (picking towards the start side): it backs in, so it faces the same way again.
    legs = plan_route(at_home, Pose(5.0, -3.4, math.pi), LAT)
    assert legs[-1].reverse and legs[-2].heading == pytest.approx(math.pi)


def test_home_across_the_field_goes_through_an_aisle() -> None:
    far_home = Pose(10.5, -1.7, 0.0)
    legs = plan_route(Pose(-1.2, -1.7, math.pi / 2), far_home, LAT, goal_is_home=True)
    xs = [leg.x1 for leg in legs if leg.kind == "line"]
    assert xs[-1] == pytest.approx(10.5) and max(xs) == pytest.approx(10.5)


def test_in_aisle_is_between_the_bed_ends_on_a_centre_line_along_the_rows() -> None:
    assert in_aisle(Pose(5.0, -1.7, math.pi), LAT, 0.4, 0.25, math.radians(25))
    assert not in_aisle(Pose(9.3, -1.7, 0.0), LAT, 0.4, 0.25, math.radians(25))  # too near the far end
    assert not in_aisle(Pose(5.0, -0.9, 0.0), LAT, 0.4, 0.25, math.radians(25))  # over a bed
    assert not in_aisle(Pose(5.0, 0.0, 1.0), LAT, 0.4, 0.25, math.radians(25))  # across the rows


def test_a_leg_seen_from_a_pose_forward_and_reversing() -> None:
    line = Leg("line", x0=0.0, y0=0.0, x1=5.0, y1=0.0)
    assert leg_to_go(line, Pose(1.0, 0.05, 0.1)) == pytest.approx((4.0, 0.05, 0.1))
    back = line._replace(reverse=True)  # driven tail first: facing -x
    assert leg_to_go(back, Pose(1.0, 0.05, math.pi - 0.1)) == pytest.approx((4.0, 0.05, -0.1))
