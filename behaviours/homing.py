"""Going home and back without GPS: a route of turns and straight legs in the rows frame, and its driver.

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
from typing import Any, Literal, NamedTuple

import numpy as np

from rowpilot.core import keys
from rowpilot.behaviours.base import FAILURE, SUCCESS, Leaf, PortInformation, Status
from rowpilot.core.freshness import fresh_mask
from rowpilot.core.io import Clock
from rowpilot.behaviours.pose import Lattice, Pose
from rowpilot.core.values import Goals
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel

__all__ = ["Leg", "plan_route", "InAisle", "PlanRoute", "FollowRoute"]

_RADIANS = np.radians(np.arange(360))  # each table angle, as _blocked computed it every call


class Leg(NamedTuple):
    """A turn in place to ``heading`` (kind 'turn') or a straight line from (x0, y0) to (x1, y1) ('line')."""

    kind: str
    heading: float = 0.0
    x0: float = 0.0
    y0: float = 0.0
    x1: float = 0.0
    y1: float = 0.0
    reverse: bool = False  # a line driven backwards
    aisle: int | None = None  # a line that ends in line with this aisle: y1 follows the pitch as it is measured


def _side(x: float, lat: Lattice) -> str:
    if lat.x_lo is not None and x < lat.x_lo:
        return "lo"
    if lat.x_hi is not None and x > lat.x_hi:
        return "hi"
    return "rows"


def _facing(heading: float) -> int:
    """+1 if the heading points along +x, -1 along -x."""
    return 1 if math.cos(heading) >= 0 else -1


def plan_route(start: Pose, goal: Pose, lat: Lattice, lane: float = 0.7, goal_is_home: bool = False) -> list[Leg]:
    """The legs from ``start`` to ``goal`` through the headlands (rows frame).

    A pose in the rows is in aisle ``round(-y / pitch)`` and leaves or
    enters it along its centre line; in a headland the robot drives a lane
    ``lane`` m beyond the bed ends (or at home's x, when home lies farther
    out). A robot in an aisle keeps facing the way it faces: it drives out
    forward if it faces the headland it needs, else in reverse, and enters
    the goal's aisle so as to face the goal's heading. ``goal_is_home``: the
    goal's heading does not matter.
    """
    p = lat.pitch
    legs: list[Leg] = []
    x, y, h = start
    s_side, g_side = _side(x, lat), _side(goal.x, lat)

    def lane_x(side: str) -> float:
        end = lat.x_lo if side == "lo" else lat.x_hi
        assert end is not None
        out = -1.0 if side == "lo" else 1.0
        base = end + out * lane
        if goal_is_home and g_side == side and (goal.x - base) * out > 0:
            return goal.x  # home lies beyond the lane: drive the lane at home's x
        return base

    def line(x1: float, y1: float, heading_now: float, reverse: bool = False, aisle: int | None = None) -> float:
        """Add a straight leg to (x1, y1), with the turn onto it first; the heading it leaves the robot at."""
        nonlocal x, y
        if math.hypot(x1 - x, y1 - y) < 0.02:
            return heading_now
        along = math.atan2(y1 - y, x1 - x)
        face = math.remainder(along + (math.pi if reverse else 0.0), math.tau)
        if abs(math.remainder(face - heading_now, math.tau)) > math.radians(4):
            legs.append(Leg("turn", heading=face))
        legs.append(Leg("line", x0=x, y0=y, x1=x1, y1=y1, reverse=reverse, aisle=aisle))
        x, y = x1, y1
        return face

    if s_side == "rows":
        y_a = y  # the robot is on the aisle's centre line (Localise holds y to the lines beside it)
        if g_side == "rows" and round(-goal.y / p) == round(-y / p):
            # The same aisle: straight along it, keeping the heading.
            forward = (goal.x - x) * _facing(h) >= 0
            h = line(goal.x, y_a, h, reverse=not forward)
            if not goal_is_home and abs(math.remainder(goal.heading - h, math.tau)) > math.radians(4):
                legs.append(Leg("turn", heading=goal.heading))
            return legs
        # Out of the aisle towards the goal's headland (or the nearer end that is known).
        if g_side in ("lo", "hi"):
            side = g_side
        elif lat.x_hi is None:
            side = "lo"
        else:
            assert lat.x_lo is not None
            side = "lo" if abs(x - lat.x_lo) + abs(goal.x - lat.x_lo) <= abs(x - lat.x_hi) + abs(goal.x - lat.x_hi) else "hi"
        out = -1 if side == "lo" else 1
        forward = _facing(h) == out
        h = line(lane_x(side), y_a, h, reverse=not forward)
        s_side = side
    else:
        # In a headland: onto the lane first, unless it stands farther out already (at home).
        base = lane_x(s_side)
        out = -1.0 if s_side == "lo" else 1.0
        h = line(x if (x - base) * out >= 0 else base, y, h)
    if g_side in ("lo", "hi") and g_side != s_side:
        # Across the field through the aisle beside the robot.
        j = round(-y / p)
        h = line(x, -j * p, h)
        h = line(lane_x(g_side), -j * p, h)
        s_side = g_side
    y_goal = goal.y
    # Home is an aisle's worth of pitches away: the lane leg ends where the measured pitch puts it.
    h = line(x, y_goal, h, aisle=round(-goal.y / p) if goal_is_home else None)
    if g_side == "rows":
        # Into the aisle, facing the goal's heading: forward if that heading points into it.
        into = 1 if s_side == "lo" else -1
        forward = _facing(goal.heading) == into
        h = line(goal.x, y_goal, h, reverse=not forward)
        if not goal_is_home and abs(math.remainder(goal.heading - h, math.tau)) > math.radians(4):
            legs.append(Leg("turn", heading=goal.heading))
    else:
        h = line(goal.x, goal.y, h)
    return legs


class InAisle(Leaf):
    """Is the robot in an aisle, by the pose estimate? Between the bed ends and near an aisle's centre line.

    Reads: ``pose``, ``lattice``. Returns: SUCCESS or FAILURE.

    Args:
        margin: m the robot must be inside the bed ends.
        off_centre: m from the centre line allowed.
        max_heading: degrees from the rows allowed.
    """

    INPUT_PORTS = {"pose": PortInformation(Pose), "lattice": PortInformation(Lattice)}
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
        if lat.x_lo is not None and pose.x < lat.x_lo + self.margin:
            return FAILURE
        if lat.x_hi is not None and pose.x > lat.x_hi - self.margin:
            return FAILURE
        centre = -round(-pose.y / lat.pitch) * lat.pitch
        off_rows = abs(math.remainder(pose.heading, math.pi))
        ok = abs(pose.y - centre) <= self.off_centre and off_rows <= self.max_heading
        return SUCCESS if ok else FAILURE


class PlanRoute(Leaf):
    """Plan the route home, or back to where the robot left its aisle: write it and start at its first leg.

    With ``to: home`` the goal is ``home_x`` m along the rows from the start
    and ``home_aisle`` aisles to its right, and (``mark``) the pose now is
    remembered in ``left``. With ``to: left`` the goal is ``left``.

    Reads: ``pose``, ``lattice``, ``home_x``, ``home_aisle``, ``left``.
    Writes: ``route``, ``leg`` (0), ``left``. Returns: SUCCESS (FAILURE if
    the localiser has not seen the bed ends the route needs).

    Args:
        to: home or left.
        lane: m beyond the bed ends the headland lane runs.
    """

    INPUT_PORTS = {"pose": PortInformation(Pose), "lattice": PortInformation(Lattice),
                   "home_x": PortInformation(float), "home_aisle": PortInformation(int)}
    OUTPUT_PORTS = {"route": PortInformation(tuple), "leg": PortInformation(int), "left": PortInformation(Pose)}
    WIRING = {"pose": keys.POSE, "lattice": keys.POSE_LATTICE, "home_x": keys.HOME_X, "home_aisle": keys.HOME_AISLE,
              "route": keys.GO_HOME_ROUTE, "leg": keys.GO_HOME_LEG, "left": keys.GO_HOME_LEFT}

    def __init__(self, name: str | None = None, to: Literal["home", "left"] = "home", lane: float = 0.7) -> None:
        super().__init__(name or f"Plan route {to}")
        self.to = to
        self.lane = lane

    def update(self) -> Status:
        bb = self.bb
        pose, lat = bb.pose, bb.lattice
        if lat.x_lo is None and lat.x_hi is None:
            self.feedback_message = "no bed end seen yet"
            return Status.FAILURE
        if self.to == "home":
            goal = Pose(float(bb.home_x), -int(bb.home_aisle) * lat.pitch, 0.0)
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
    stayed there ``settle`` s (the estimate gets a scan fix meanwhile). A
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
        lateral_gain, heading_gain: line steering gains.
        turn_rate: rad/s asked while pivoting far from the heading.
        min_turning: the smallest turning goal that moves a tread past the controller's deadband.
        turn_tolerance: degrees.
        settle: s.
        slow_within: m.
        stop_distance: m kept clear ahead (or behind, reversing) of the robot model's footprint.
    """

    INPUT_PORTS = {"pose": PortInformation(Pose), "route": PortInformation(tuple), "table": PortInformation(object),
                   "stamps": PortInformation(object), "lattice": PortInformation(Lattice)}
    OUTPUT_PORTS = {"goals": PortInformation(Goals), "leg": PortInformation(int)}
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
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name or "Follow route")
        self.forward = forward
        self.lateral_gain, self.heading_gain = lateral_gain, heading_gain
        self.rate_per_turning = robot.rate_per_turning
        length, width = robot.length, robot.width
        self.turn_rate, self.min_turning = turn_rate, min_turning
        self.turn_tolerance = math.radians(turn_tolerance)
        self.settle, self.slow_within = settle, slow_within
        self.half_length, self.half_width = length / 2, width / 2
        self.stop_distance = stop_distance
        self._near = self._reach()
        self.clock: Clock | None = None
        self._settled_since: float | None = None

    def setup(self, **kwargs: Any) -> None:
        clock = kwargs.get("clock")
        if clock is None:
            raise RuntimeError(f"{self.name}: FollowRoute needs a clock bound as 'clock'")
        self.clock = clock

    def _reach(self) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """Per direction, the table distances (mm, open bounds per angle) at which a point can be in the way.

        Each angle's ray crosses the region :meth:`_blocked` tests (the box
        ahead or behind, the pivot circle) grown by 1 mm on every side, over
        an interval of distances, widened by another 1 mm: a point outside it
        is never in the way, whatever the rounding of its coordinates.
        """
        hl, hw = self.half_length, self.half_width
        xa, xb, yh = hl - 0.05 - 0.001, hl + self.stop_distance + 0.001, hw + 0.03 + 0.001
        out = {0: (np.zeros(360), np.full(360, 1000.0 * (math.hypot(hl, hw) + 0.03 + 0.001) + 1.0))}
        for direction in (1, -1):
            lo, hi = np.full(360, math.inf), np.full(360, -math.inf)
            for k in range(360):
                c, s = direction * math.cos(math.radians(k)), abs(math.sin(math.radians(k)))
                if c <= 0.0:
                    continue
                r_in, r_out = xa / c, xb / c
                if s > 0.0:
                    r_out = min(r_out, yh / s)
                if r_in < r_out:
                    lo[k], hi[k] = 1000.0 * r_in - 1.0, 1000.0 * r_out + 1.0
            out[direction] = (lo, hi)
        return out

    def _blocked(self, now: float, direction: int) -> bool:
        """Anything in the table (fresh) in the way: ahead (+1), behind (-1), or round a pivot (0)."""
        try:
            table, stamps = self.bb.table, self.bb.stamps
        except KeyError:
            return False
        t = np.asarray(table, dtype=float)
        # Fast path: most ticks nothing is near the way at all; the exact test below (about 15 numpy
        # calls) is made only over the angles whose distance could put a point in it (_reach).
        lo, hi = self._near[direction]
        near = (t > lo) & (t < hi)
        if not near.any():
            return False
        ok = near & fresh_mask(np.asarray(stamps, dtype=float), now)
        r = t[ok] / 1000.0
        a = _RADIANS[ok]
        px, py = r * np.cos(a), r * np.sin(a)
        if direction == 0:
            return bool((np.hypot(px, py) < math.hypot(self.half_length, self.half_width) + 0.03).any())
        ahead = px * direction
        return bool(((ahead > self.half_length - 0.05) & (ahead < self.half_length + self.stop_distance)
                     & (np.abs(py) < self.half_width + 0.03)).any())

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
                    break
                self._settled_since = None
                if self._blocked(now, 0):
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
            dx, dy = leg.x1 - leg.x0, leg.y1 - leg.y0
            length = math.hypot(dx, dy)
            ux, uy = dx / length, dy / length
            to_go = (leg.x1 - pose.x) * ux + (leg.y1 - pose.y) * uy
            if to_go <= 0.005:
                i += 1
                continue
            off = ux * (pose.y - leg.y0) - uy * (pose.x - leg.x0)  # m left of the line
            along = math.atan2(uy, ux)
            sign = -1 if leg.reverse else 1
            face = along + (math.pi if leg.reverse else 0.0)
            herr = math.remainder(pose.heading - face, math.tau)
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
        return Status.SUCCESS if i >= len(route) else Status.RUNNING
