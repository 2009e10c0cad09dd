"""Going home and back without GPS: the leaves over estimation/route.py's planner (and its driver).

``trees/field_go_home.yaml`` puts these together with :class:`Localise`
(behaviours/pose.py): when a go-home flag is raised in an aisle the robot
leaves the aisle towards home's headland (forward if it faces that way,
else reversing out: the shorter of the two when home is on that side),
turns along the headland lane, drives to home's aisle and on to home, and
waits while the flag is raised; then the same planner brings it back to the
pose it left, facing the way it was picking, and Picking carries on.

Where home is, the robot knows as an operator would tell it: ``home_x`` m
along the rows from the start pose and ``home_aisle`` aisles to the right
of the start aisle (``rowpilot sim`` passes the field's ``home``).
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np

from rowpilot.core import keys
from rowpilot.behaviours.base import FAILURE, SUCCESS, Leaf, PortInformation, Status
from rowpilot.core.io import Clock
from rowpilot.estimation.footprint import TableWay
from rowpilot.estimation.scan import mount
from rowpilot.estimation.localiser import Lattice, Pose
from rowpilot.estimation.route import Leg, in_aisle, leg_to_go, plan_route
from rowpilot.core.values import Goals
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel

__all__ = ["Leg", "plan_route", "InAisle", "PlanRoute", "FollowRoute"]

class InAisle(Leaf):
    """Is the robot in an aisle, by the pose estimate? Between the bed ends and near an aisle's centre line.

    Reads: ``pose``, ``lattice``. Returns: SUCCESS or FAILURE.

    Args:
        margin: m the robot must be inside the bed ends.
        off_centre: m from the centre line allowed.
        max_heading: degrees from the rows allowed.
    """

    INPUT_PORTS = {"pose": PortInformation(Pose, description="the pose estimate: x m along the rows, y m left of the start aisle, heading rad"), "lattice": PortInformation(Lattice, description="the field the localiser measured: aisle width, pitch, bed ends' x, m")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"pose": keys.POSE, "lattice": keys.POSE_LATTICE}

    def __init__(self, name: str | None = None, margin: float = 0.4, off_centre: float = 0.25,
                 max_heading: float = 25.0) -> None:
        super().__init__(name or "In an aisle?")
        self.margin, self.off_centre, self.max_heading = margin, off_centre, math.radians(max_heading)

    def update(self) -> Status:
        try:
            pose, lat = self.bb.pose, self.bb.lattice
        except KeyError:
            return FAILURE
        return SUCCESS if in_aisle(pose, lat, self.margin, self.off_centre, self.max_heading) else FAILURE


class PlanRoute(Leaf):
    """Plan the route home, or back to where the robot left its aisle: write it and start at its first leg.

    With ``to: home`` the goal is ``home_x`` m along the rows from the start
    and ``home_aisle`` aisles to its right, and (``mark``) the pose now is
    remembered in ``left``; without ``mark`` (the route home planned afresh
    on the way, after a call for help answered: the robot may have been
    moved) ``left`` stays the aisle's. With ``to: left`` the goal is ``left``.

    Reads: ``pose``, ``lattice``, ``home_x``, ``home_aisle``, ``left``.
    Writes: ``route``, ``leg`` (0), ``left``. Returns: SUCCESS (FAILURE if
    the localiser has not seen the bed ends the route needs).

    Args:
        to: home or left.
        lane: m beyond the bed ends the headland lane runs.
        mark: with ``to: home``, remember the pose now in ``left`` (the place to come back to).
    """

    INPUT_PORTS = {"pose": PortInformation(Pose, description="the pose estimate: x m along the rows, y m left of the start aisle, heading rad"), "lattice": PortInformation(Lattice, description="the field the localiser measured: aisle width, pitch, bed ends' x, m"),
                   "home_x": PortInformation(float, description="where home is: m along the rows from the start"),
                   "home_aisle": PortInformation(int, description="where home is: aisles right of the start aisle")}
    OUTPUT_PORTS = {"route": PortInformation(tuple, description="the legs planned: turns and straight lines, rows frame"),
                    "leg": PortInformation(int, description="the leg to drive first: 0"),
                    "left": PortInformation(Pose, description="the pose the robot left its aisle from (to: home)")}
    WIRING = {"pose": keys.POSE, "lattice": keys.POSE_LATTICE, "home_x": keys.HOME_X, "home_aisle": keys.HOME_AISLE,
              "route": keys.GO_HOME_ROUTE, "leg": keys.GO_HOME_LEG, "left": keys.GO_HOME_LEFT}

    def __init__(self, name: str | None = None, to: Literal["home", "left"] = "home", lane: float = 0.7,
                 mark: bool = True) -> None:
        super().__init__(name or f"Plan route {to}")
        self.to = to
        self.lane = lane
        self.mark = mark

    def update(self) -> Status:
        bb = self.bb
        pose, lat = bb.pose, bb.lattice
        if lat.x_lo is None and lat.x_hi is None:
            self.feedback_message = "no bed end seen yet"
            return Status.FAILURE
        if self.to == "home":
            goal = Pose(float(bb.home_x), -int(bb.home_aisle) * lat.pitch, 0.0)
            if self.mark:
                bb.left = pose
        else:
            goal = bb.left
        try:
            route = plan_route(pose, goal, lat, self.lane, goal_is_home=self.to == "home")
        except AssertionError:
            self.feedback_message = "the route needs a bed end not seen yet"
            return Status.FAILURE
        bb.route = tuple(route)
        bb.leg = 0
        self.feedback_message = f"{len(route)} legs to {self.to}"
        return Status.SUCCESS


class FollowRoute(Leaf):
    """Drive the route's legs in turn by the pose estimate, stopping for anything in the way.

    A turn leg pivots until the heading is within ``turn_tolerance`` and has
    stayed there ``settle`` s (the estimate gets a scan fix meanwhile); one
    of under ``steer_in`` before a line leg, where something round the pivot
    circle would hold it, is left to the line leg's steering. A
    line leg steers onto the line (``lateral_gain`` rad/s per m off it,
    ``heading_gain`` per rad), forward or in reverse, slowing over the last
    ``slow_within`` m, until the point is reached. Table points within
    ``stop_distance`` of the footprint in the way it moves (or within the
    pivot circle, turning) stop it until they go.

    Reads: ``pose``, ``route``, ``leg``, ``table``, ``stamps``, ``lattice``
    (a leg that ends in line with an aisle ends where the pitch measured
    now puts it), the clock.
    Writes: ``goals``, ``leg``. Returns: SUCCESS when the last leg is done,
    RUNNING while legs remain (the field mission's parallel root ticks
    ObstacleStop and MotorsOut after it all the same).

    Args:
        forward: forward goal on a line, 0..1.
        lateral_gain: rad/s of turn per m off the line.
        heading_gain: rad/s of turn per rad of heading off the line.
        turn_rate: rad/s asked while pivoting far from the heading.
        min_turning: the smallest turning goal that moves a tread past the controller's deadband.
        turn_tolerance: degrees.
        settle: s.
        slow_within: m.
        stop_distance: m kept clear ahead (or behind, reversing) of the robot model's footprint.
        steer_in: degrees; a turn leg this small, before a line leg, blocked by something round the
            pivot circle (plants beside, in an aisle), is left to the line leg's steering.
    """

    INPUT_PORTS = {"pose": PortInformation(Pose, description="the pose estimate: x m along the rows, y m left of the start aisle, heading rad"),
                   "route": PortInformation(tuple, description="the legs to drive (PlanRoute's)"),
                   "table": PortInformation(object, description="the LIDAR table: mm per whole degree, CCW"),
                   "stamps": PortInformation(object, description="clock time each table angle was refreshed, s"),
                   "lattice": PortInformation(Lattice, description="the field the localiser measured: aisle width, pitch, bed ends' x, m")}
    OUTPUT_PORTS = {"goals": PortInformation(Goals, description="the goals it asks: turning -1..1, forward -1..1"),
                    "leg": PortInformation(int, description="the leg being driven")}
    WIRING = {"pose": keys.POSE, "route": keys.GO_HOME_ROUTE, "leg": keys.GO_HOME_LEG, "goals": keys.GOALS,
              "table": keys.LIDAR_TABLE, "stamps": keys.LIDAR_STAMPS, "lattice": keys.POSE_LATTICE}

    def __init__(
        self,
        name: str | None = None,
        forward: float = 1.0,
        lateral_gain: float = 3.0,
        heading_gain: float = 1.5,
        turn_rate: float = 0.4,
        min_turning: float = 0.2,
        turn_tolerance: float = 2.0,
        settle: float = 0.5,
        slow_within: float = 0.4,
        stop_distance: float = 0.25,
        steer_in: float = 10.0,
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name or "Follow route")
        self.steer_in = math.radians(steer_in)
        self.forward = forward
        self.lateral_gain, self.heading_gain = lateral_gain, heading_gain
        self.rate_per_turning = robot.rate_per_turning
        length, width = robot.length, robot.width
        self.turn_rate, self.min_turning = turn_rate, min_turning
        self.turn_tolerance = math.radians(turn_tolerance)
        self.settle, self.slow_within = settle, slow_within
        self.half_length, self.half_width = length / 2, width / 2
        self.stop_distance = stop_distance
        self.way = TableWay(self.half_length, self.half_width, stop_distance, mount(robot.lidar.offset, robot.lidar.yaw))
        self.clock: Clock | None = None
        self._settled_since: float | None = None

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def _blocked(self, now: float, direction: int) -> bool:
        """Anything in the table (fresh) in the way: ahead (+1), behind (-1), or round a pivot (0)."""
        try:
            table, stamps = self.bb.table, self.bb.stamps
        except KeyError:
            return False
        return self.way.blocked(table, stamps, now, direction)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        bb = self.bb
        now = self.clock()
        route, i, pose = bb.route, int(bb.leg), bb.pose
        while i < len(route):
            leg = route[i]
            if leg.kind == "turn":
                err = math.remainder(leg.heading - pose.heading, math.tau)
                if abs(err) <= self.turn_tolerance:
                    if self._settled_since is None:
                        self._settled_since = now
                    if now - self._settled_since >= self.settle:
                        i += 1
                        self._settled_since = None
                        continue
                    bb.goals = Goals(0.0, 0.0)
                    self.feedback_message = f"leg {i}: turned, settling"
                    break
                self._settled_since = None
                if self._blocked(now, 0):
                    if abs(err) <= self.steer_in and i + 1 < len(route) and route[i + 1].kind == "line":
                        # A few degrees to turn with plants round the pivot circle (an aisle): the
                        # line leg's steering takes them in while it drives (a pivot would wait forever).
                        i += 1
                        continue
                    bb.goals = Goals(0.0, 0.0)
                    self.feedback_message = "waiting: something beside the robot"
                    break
                rate = max(-self.turn_rate, min(self.turn_rate, 1.5 * err))
                turning = rate / self.rate_per_turning
                if abs(turning) < self.min_turning:
                    turning = math.copysign(self.min_turning, err)
                bb.goals = Goals(turning, 0.0)
                self.feedback_message = f"leg {i}: turn, {math.degrees(err):+.1f} deg to go"
                break
            if leg.aisle is not None:
                try:
                    pitch = bb.lattice.pitch
                except KeyError:
                    pitch = None
                if pitch:
                    leg = leg._replace(y1=-leg.aisle * pitch)
            to_go, off, herr = leg_to_go(leg, pose)  # m to go, m left of the line, rad off the way it faces
            if to_go <= 0.005:
                i += 1
                continue
            sign = -1 if leg.reverse else 1
            if self._blocked(now, sign):
                bb.goals = Goals(0.0, 0.0)
                self.feedback_message = f"leg {i}: waiting, something in the way"
                break
            # Forward: turn right when left of the line; reversing, the tail leads: the other way.
            rate = -self.lateral_gain * off - self.heading_gain * herr  # the same law reversing: herr is from the way it faces
            turning = max(-0.6, min(0.6, rate / self.rate_per_turning))
            speed = self.forward * min(1.0, max(0.4, to_go / self.slow_within))
            bb.goals = Goals(turning, sign * speed)
            self.feedback_message = f"leg {i}: line, {to_go:.2f} m to go, {off * 100:+.0f} cm off"
            break
        bb.leg = i
        if i >= len(route):
            self.feedback_message = "there"
            return Status.SUCCESS
        return Status.RUNNING
