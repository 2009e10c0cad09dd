"""The leaves of the trip home (over estimation/route.py's planner): InAisle, PlanRoute, FollowRoute."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.core import keys
from rowpilot.behaviours.homing import FollowRoute, InAisle, PlanRoute
from rowpilot.estimation.localiser import Lattice, Pose
from rowpilot.estimation.route import Leg, plan_route
from rowpilot.behaviours.testing import LeafHarness, Status

LAT = Lattice(aisle_width=0.9, pitch=1.7, x_lo=-0.5, x_hi=9.5)
HOME = Pose(-1.5, 0.0, 0.0)  # default.yaml: 1 m beyond the start-side bed ends, in line with aisle 0


def kinds(legs: list[Leg]) -> list[str]:
    return [("R" if leg.reverse else "L") if leg.kind == "line" else "T" for leg in legs]


def test_in_aisle() -> None:
    def check(pose: Pose, lat: Lattice = LAT) -> Status:
        return LeafHarness(InAisle(), {keys.POSE: pose, keys.POSE_LATTICE: lat}).tick()

    assert check(Pose(5.0, -1.72, math.pi + 0.1)) == Status.SUCCESS
    assert check(Pose(-0.3, -1.7, 0.0)) == Status.FAILURE  # in the headland
    assert check(Pose(9.3, -1.7, 0.0)) == Status.FAILURE  # too near the far end
    assert check(Pose(5.0, -1.2, 0.0)) == Status.FAILURE  # between aisles
    assert check(Pose(5.0, 0.0, 1.0)) == Status.FAILURE  # across the rows
    assert check(Pose(25.0, 0.0, 0.0), LAT._replace(x_hi=None)) == Status.SUCCESS  # far end not seen yet


def test_plan_route_home_remembers_where_it_left() -> None:
    here = Pose(5.0, -3.4, 0.0)
    h = LeafHarness(PlanRoute(to="home"), {keys.POSE: here, keys.POSE_LATTICE: LAT, keys.HOME_X: -1.5,
                                          keys.HOME_AISLE: 0, keys.GO_HOME_LEG: 3})
    assert h.tick() == Status.SUCCESS
    assert h.get(keys.GO_HOME_LEFT) == here and h.get(keys.GO_HOME_LEG) == 0
    assert kinds(list(h.get(keys.GO_HOME_ROUTE))) == ["R", "T", "L"]
    h.set_key(keys.POSE_LATTICE, Lattice(0.9, 1.7, None, None))
    assert h.tick() == Status.FAILURE  # no bed end seen: no lane to plan



def test_plan_route_home_afresh_on_the_way_keeps_the_place_it_left() -> None:
    left = Pose(5.0, -3.4, 0.0)
    h = LeafHarness(PlanRoute(to="home", mark=False), {keys.POSE: Pose(-0.7, -2.0, 1.6), keys.POSE_LATTICE: LAT,
                                                       keys.HOME_X: -1.5, keys.HOME_AISLE: 0, keys.GO_HOME_LEFT: left,
                                                       keys.GO_HOME_LEG: 2})
    assert h.tick() == Status.SUCCESS
    assert h.get(keys.GO_HOME_LEFT) == left and h.get(keys.GO_HOME_LEG) == 0  # the aisle's place, not the lane's
    first = h.get(keys.GO_HOME_ROUTE)[0]
    assert first.kind == "turn" or (first.x0, first.y0) == (-0.7, -2.0)  # planned from where it stands now

def follow(route: list[Leg], pose: Pose, table: np.ndarray | None = None, t: float = 10.0, lattice: Lattice = LAT):
    clock = lambda: t  # noqa: E731
    bb = {keys.POSE: pose, keys.GO_HOME_ROUTE: tuple(route), keys.GO_HOME_LEG: 0, keys.POSE_LATTICE: lattice,
          keys.LIDAR_TABLE: np.zeros(360, dtype=np.int32) if table is None else table,
          keys.LIDAR_STAMPS: np.full(360, t)}
    h = LeafHarness(FollowRoute(), bb, bindings={"clock": clock})
    return h, h.tick()


def test_follow_route_steers_onto_a_line_forward_and_in_reverse() -> None:
    line = Leg("line", x0=0.0, y0=0.0, x1=5.0, y1=0.0)
    h, status = follow([line], Pose(1.0, 0.05, 0.0))  # 5 cm left of the line
    goals = h.get(keys.GOALS)
    assert status == Status.RUNNING and goals.forward == 1.0 and goals.turning < 0  # not there yet; steer right
    back = line._replace(reverse=True)
    h, _ = follow([back], Pose(1.0, 0.05, math.pi))  # facing -x, backing along +x, 5 cm left
    goals = h.get(keys.GOALS)
    assert goals.forward == -1.0 and goals.turning < 0  # tail leads: turning right swings the tail right
    h, _ = follow([line], Pose(4.9, 0.0, 0.0))
    assert 0.2 < h.get(keys.GOALS).forward < 1.0  # slows over the last 0.4 m


def test_follow_route_moves_to_the_next_leg_and_succeeds_at_the_end() -> None:
    route = [Leg("line", x0=0.0, y0=0.0, x1=1.0, y1=0.0), Leg("turn", heading=math.pi / 2)]
    h, status = follow(route, Pose(1.001, 0.0, 0.0))
    assert status == Status.RUNNING and h.get(keys.GO_HOME_LEG) == 1
    assert h.get(keys.GOALS).turning > 0 and h.get(keys.GOALS).forward == 0.0  # pivots left
    h, status = follow(route[1:], Pose(1.0, 0.0, math.pi / 2 - 0.01))
    assert status == Status.RUNNING and h.get(keys.GOALS) == (0.0, 0.0)  # within tolerance: settles first
    leaf = h.leaf
    assert isinstance(leaf, FollowRoute)
    leaf.clock = lambda: 10.6
    assert h.tick() == Status.SUCCESS


def test_follow_route_waits_for_something_in_the_way() -> None:
    table = np.zeros(360, dtype=np.int32)
    table[0] = 450  # 15 cm ahead of the front
    line = Leg("line", x0=0.0, y0=0.0, x1=5.0, y1=0.0)
    h, _ = follow([line], Pose(1.0, 0.0, 0.0), table)
    assert h.get(keys.GOALS) == (0.0, 0.0)
    h, _ = follow([line._replace(reverse=True)], Pose(1.0, 0.0, math.pi), table)  # behind it when reversing:
    assert h.get(keys.GOALS).forward == -1.0  # ahead does not matter


def test_a_lane_leg_to_home_s_aisle_ends_where_the_measured_pitch_puts_it() -> None:
    legs = plan_route(Pose(5.0, 0.0, math.pi), Pose(-1.5, -3.4, 0.0), LAT, goal_is_home=True)  # home: aisle 2
    along = legs[-1]
    assert along.aisle == 2 and along.y1 == pytest.approx(-3.4)
    h, status = follow([along], Pose(-1.5, -3.7, -math.pi / 2))
    assert status == Status.SUCCESS  # by the pitch planned with, it is past aisle 2
    h, status = follow([along], Pose(-1.5, -3.7, -math.pi / 2), lattice=LAT._replace(pitch=1.9))
    assert status == Status.RUNNING and h.get(keys.GOALS).forward > 0.2  # measured since: 0.1 m to go


def test_a_small_turn_held_by_plants_beside_is_left_to_the_line_legs_steering() -> None:
    table = np.zeros(360, dtype=np.int32)
    table[85:96] = 400  # a plant line 0.4 m to the left, inside the pivot circle (an aisle)
    table[265:276] = 400
    back = Leg("line", x0=0.0, y0=0.0, x1=-3.0, y1=0.0, reverse=True)
    h, _ = follow([Leg("turn", heading=0.0), back], Pose(0.0, 0.0, math.radians(5.0)), table)
    assert h.get(keys.GO_HOME_LEG) == 1 and h.get(keys.GOALS).forward < 0  # reverses, steering the 5 deg in
    h, _ = follow([Leg("turn", heading=0.0), back], Pose(0.0, 0.0, math.radians(30.0)), table)
    assert h.get(keys.GO_HOME_LEG) == 0 and h.get(keys.GOALS) == (0.0, 0.0)  # a real pivot waits for room
    h, _ = follow([Leg("turn", heading=0.0)], Pose(0.0, 0.0, math.radians(5.0)), table)
    assert h.get(keys.GOALS) == (0.0, 0.0)  # the last leg: the heading asked is the point, it waits
