"""Going home and back without GPS: a route of turns and straight legs in the rows frame.

The planner of ``trees/field_go_home.yaml`` (its leaves: behaviours/homing.py):
from a pose in an aisle the robot leaves the aisle towards the goal's
headland (forward if it faces that way, else reversing out), turns along the
headland lane, drives to the goal's aisle and into it; the same planner
brings it back. Poses and the lattice are the localiser's
(``estimation/localiser.py``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from rowpilot.estimation.localiser import Lattice, Pose

__all__ = ["Leg", "plan_route", "in_aisle", "leg_to_go"]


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


def in_aisle(pose: Pose, lat: Lattice, margin: float, off_centre: float, max_heading: float) -> bool:
    """Between the bed ends (``margin`` m inside), within ``off_centre`` m of an aisle's centre line, along the rows."""
    if lat.x_lo is not None and pose.x < lat.x_lo + margin:
        return False
    if lat.x_hi is not None and pose.x > lat.x_hi - margin:
        return False
    centre = -round(-pose.y / lat.pitch) * lat.pitch
    off_rows = abs(math.remainder(pose.heading, math.pi))
    return abs(pose.y - centre) <= off_centre and off_rows <= max_heading


def leg_to_go(leg: Leg, pose: Pose) -> tuple[float, float, float]:
    """A line leg seen from ``pose``: (m to go along it, m left of it, heading error rad against the way it faces)."""
    dx, dy = leg.x1 - leg.x0, leg.y1 - leg.y0
    length = math.hypot(dx, dy)
    ux, uy = dx / length, dy / length
    to_go = (leg.x1 - pose.x) * ux + (leg.y1 - pose.y) * uy
    off = ux * (pose.y - leg.y0) - uy * (pose.x - leg.x0)
    face = math.atan2(uy, ux) + (math.pi if leg.reverse else 0.0)
    return to_go, off, math.remainder(pose.heading - face, math.tau)
