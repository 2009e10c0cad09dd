"""The headland turn's leaves: track the headland frame, and one leaf a phase (trees/field_turn.yaml).

Out of one aisle, along the bed ends, into the next, steered by the scan.
The estimation is :mod:`rowpilot.estimation.headland`'s (the pose in a
frame fixed to the bed ends, a map of the plant lines across, the next
aisle); these leaves are its adapters:

- ``TrackHeadland`` every tick of the turn: starts the frame at a row end,
  predicts it by the goals, corrects it by each scan's lines, plans the next
  aisle; writes ``/turn/pose`` and ``/turn/map``.
- ``PivotTo`` turns on the spot to face along the headland or into the
  next aisle (PIVOT_OUT, PIVOT_IN).
- ``PassObstacle`` chooses the lane along the headland: the usual one, or
  one that passes an obstacle ahead when the headland has room (CROSS).
- ``DriveLane`` drives along that lane to the next aisle's middle (CROSS).
- ``LastAisle`` tells the field's end: no next aisle where one would be seen.
- ``EndClear`` tells whether that end is sure: the bed ends measured, the
  view along the headland clear (else the tree calls for help).
- ``EnterAisle`` drives into the next aisle on its plant lines (ENTER).

Which runs when is the tree's: a switch on ``/turn/phase``, so a technician
changes what the robot does in a headland by editing YAML.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np

from rowpilot.core import keys
from rowpilot.behaviours.base import FAILURE, RUNNING, SUCCESS, Leaf, PortInformation, Status
from rowpilot.core.io import Clock
from rowpilot.core.values import Goals, Help
from rowpilot.estimation.headland import (
    MAX_AISLE, MIN_AISLE, HeadlandFrame, HeadlandMap, HeadlandPose, beyond_bed_ends, ends_beyond, next_line_in_sight,
    plan_lane, view_blocked,
)
from rowpilot.estimation.localiser import Lattice
from rowpilot.estimation.pivot import PivotControl
from rowpilot.estimation.pivot_place import pivot_place
from rowpilot.estimation.plantlines import AisleFit, PlantLines
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel
from rowpilot.estimation.steering import (
    HEADING_GAIN, LATERAL_GAIN, MIN_PIVOT_RATE, PIVOT_RATE, approach_rate, pivot_rate, steer_rate,
)

__all__ = ["TrackHeadland", "PivotTo", "PassObstacle", "DriveLane", "LastAisle", "EndClear", "OffNextAisle", "EnterAisle",
           "TurnBack",
           "OuterStart"]

#: The forward goal along the headland and into an aisle.
CRUISE = 0.8
_STOP = Goals(0.0, 0.0)

_POSE = PortInformation(HeadlandPose, description="the robot in the headland frame: s m out of the bed ends, "
                                                  "c m left of the aisle left, heading psi rad")
_MAP = PortInformation(HeadlandMap, description="the turn's map: the side turned to, plant lines across, the next aisle")
_GOALS = PortInformation(Goals, description="the goals it asks: turning -1..1, forward -1..1")
_BLOCKED = PortInformation(bool, description="ObstacleStop stopped the motion asked (last tick)")
_AHEAD = PortInformation(float, description="m from the front to the nearest point straight ahead (inf: none)")




class TrackHeadland(Leaf):
    """Keep the robot's pose in the headland frame and the map of plant lines, every tick of a turn.

    At phase START the frame is made from the row fit (the lines are then
    behind the robot) and the side from ``next_turn`` (+1 right, -1 left, as
    the original's); every tick after it is predicted by the goals asked
    last tick and, at each new scan, corrected by its plant lines, and the
    next aisle planned from the map (estimation/headland.py).

    A ``back`` written (TurnBack's: the field's end on this side) turns the
    frame to the other side, past that many aisles, and is cleared. A
    ``skip`` written (KeepSkip's, at a put-back during a turn back) makes the
    next frame pass over that many aisles on its side, and is cleared. The
    lines across of every turn are remembered in the localiser's rows frame
    (in pitches of its lattice, which it rescales ``y`` by), so a turn
    knows when an earlier one saw an aisle beyond what it sees
    (``map.more``, EndClear's). Each scan also counts for or against open
    ground beyond the bed on the side away from the turn
    (``map.open_behind``, OuterStart's).

    When the row's two line ends disagree (a crate over a bed end in line
    with a plant line carries one on), the bed end is the one that agrees
    with the localiser's bed end on this side (``estimate``, ``lattice``).

    Reads: ``phase``, ``fit``, ``lines``, ``goals``, ``next_turn``, ``lane``
    (where the frame starts when no line is left beside), ``estimate`` and
    ``lattice`` (the localiser's), ``aisle`` (the localiser's, kept in the map with its heading as the turn
    began), ``points``, ``back``, ``skip``, the clock bound as ``clock``. Writes: ``pose``, ``map``, ``back`` and
    ``skip`` (None once applied). Returns: SUCCESS.
    """

    INPUT_PORTS = {
        "phase": PortInformation(str, description="the turn's phase: START makes a new frame"),
        "fit": PortInformation(AisleFit, description="the aisle's plant lines, at the row end"),
        "lines": PortInformation(PlantLines, description="the plant lines of the last scan (FitRows')"),
        "goals": PortInformation(Goals, description="the goals of the last tick, for the prediction"),
        "next_turn": PortInformation(int, description="the side to turn to: +1 right, -1 left"),
            "lane": PortInformation(float, description="m from the bed ends to the middle of the headland lane"),
        "estimate": PortInformation(tuple, description="the localiser's pose, rows frame (x along the rows)"),
        "lattice": PortInformation(Lattice, description="the localiser's pitch and bed ends' x (None: unseen)"),
        "points": PortInformation(np.ndarray, description="the scan points, robot frame, m (open ground looked for)"),
        "aisle": PortInformation(int, description="the localiser's aisle (kept in the map: the aisle the turn left)"),
    }
    OUTPUT_PORTS = {"pose": _POSE, "map": _MAP,
                    "back": PortInformation(int, description="turn to the other side past this many aisles "
                                                             "(TurnBack's); cleared once applied"),
                    "skip": PortInformation(int, description="the next turn passes over this many aisles on its "
                                                             "side (KeepSkip's); cleared once applied")}
    WIRING = {"phase": keys.TURN_PHASE, "fit": keys.ROW_FIT, "lines": keys.ROW_LINES, "goals": keys.GOALS,
              "next_turn": keys.NEXT_TURN, "lane": keys.FIELD_LANE, "estimate": keys.POSE, "lattice": keys.POSE_LATTICE,
              "points": keys.SCAN_POINTS, "aisle": keys.POSE_AISLE, "pose": keys.TURN_POSE, "map": keys.TURN_MAP,
              "back": keys.TURN_BACK, "skip": keys.TURN_SKIP}

    def __init__(self, name: str | None = None, robot: RobotModel = DEFAULT_ROBOT) -> None:
        super().__init__(name or "Track headland")
        self.frame = HeadlandFrame(robot)
        self.clock: Clock | None = None
        self._last: float | None = None
        self._scan: float | None = None
        self._said: float | None = -math.inf

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        bb, frame = self.bb, self.frame
        now = self.clock()
        if bb.phase == "START":
            estimate = self.read("estimate", None)
            frame.start(bb.fit, bb.next_turn, self.read("lane", 0.5), now,
                        beyond_bed_ends(estimate, self.read("lattice", None)),
                        out=None if estimate is None else float(estimate[2]), aisle=self.read("aisle", None),
                        skip=self.read("skip", 0))
            bb.skip = None
            self._scan = None
        elif self._last is not None:
            frame.predict(self.read("goals", _STOP), min(max(now - self._last, 0.0), 0.2))
        self._last = now
        back = self.read("back", None)
        if back is not None:
            frame.turn_back(back, now)
            bb.back = None
            bb.map = frame.map
        found = self.read("lines", None)
        if found is not None and found.time != self._scan:
            self._scan = found.time
            frame.correct(found)
            frame.look_behind(self.read("points", None))
            lattice = self.read("lattice", None)  # the memory is kept in its pitches: the localiser rescales y by them
            frame.remember(self.read("estimate", None), self.read("points", None),
                           pitch=lattice.pitch if lattice is not None and lattice.pitch > 0 else 1.0)
            bb.map = frame.map
        elif bb.phase == "START":
            bb.map = frame.map
        bb.pose = pose = frame.pose
        if self._scan != self._said:  # the message once a scan (formatting it every tick costs)
            self._said = self._scan
            target = frame.target
            self.feedback_message = (f"s {pose.s:+.2f} c {pose.c:+.2f} psi {math.degrees(pose.psi):+.0f} deg, "
                                     f"target {'-' if target is None else f'{target:+.2f}'}")
        return SUCCESS


class PivotTo(Leaf):
    """Turn on the spot to a heading of the headland frame, closed loop on the scan: along the headland, or into the next aisle.

    ``to: along`` faces along the bed ends towards the next aisle (PIVOT_OUT),
    ``to: into`` faces into the aisles, the way back (PIVOT_IN). The control
    is :class:`~rowpilot.estimation.pivot.PivotControl`'s, on the headland
    frame's pose (corrected by every scan's plant lines): the turn rate grows
    while the scans show the heading stalled, the drift from where the pivot
    began (each scan's points laid on the pivot's first scan's, a drift
    counted once consecutive scans and the odometry agree on it) is driven
    back along the heading (unless ObstacleStop stopped that drive back: it
    turns on, the slide bound still counting), and the pivot is done only
    once a scan made after the heading came within ``tolerance`` confirms it. When
    ObstacleStop holds the pivot (``blocked``), it creeps out into the
    headland at ``creep`` (0: it waits): on, facing out of the field, when
    there is room ahead (``ahead``: the row ended early beside a crate);
    back, facing the beds (ObstacleStop judges the way behind), for
    ``creep_s`` before the pivot is tried again; the place it holds is then
    where the creep ended.

    A pivot that slides more than ``slide`` m from its place (a slope, the
    ground giving way) stops: FAILURE, and the tree calls for help. It stays
    failed for this turn (``map.started``) until a call for help ends
    (``help`` cleared: answered, the robot put back), then pivots afresh from
    where the robot is; so it does after a gap of more than ``resume_after``
    s between two of its ticks with no call standing (another module held
    the robot meanwhile).

    Reads: ``pose``, ``map``, ``lines`` (the time of the scan the pose was
    corrected by), ``points`` and ``time`` (the scan the drift is measured
    on), ``blocked``, ``ahead``, ``help``, the clock bound as
    ``clock``. Writes: ``goals``. Returns: RUNNING while turning, SUCCESS
    (goals 0) once faced, FAILURE (goals 0) once slid.

    Args:
        to: along (the headland) or into (the next aisle).
        tolerance: degrees; the pivot is done within it.
        fastest: rad/s, the fastest pivot asked (before a stall's boost).
        slowest: rad/s, the slowest (below it one tread stays in the controller's deadband).
        creep: the forward goal (on, or back facing the beds) to creep out at while a pivot is blocked (0: wait).
        creep_s: s a creep goes on, once blocked, before the pivot is tried again.
        room: m clear ahead that creeping on needs.
        slide: m the robot may drift from where the pivot began before it stops and fails.
        resume_after: s without a tick (another module had the robot) after which the pivot starts afresh.
        match_steps: the scan match's steps a tick (each one ICP iteration or a block of the reference,
            bounded in points: ``estimation/scanmatch.py``), so that no tick pays for a whole match; a
            scan's drift is measured some ticks after it came (carried from then by the odometry).
    """

    INPUT_PORTS = {"pose": _POSE, "map": _MAP, "blocked": _BLOCKED, "ahead": _AHEAD,
                   "lines": PortInformation(PlantLines, description="the plant lines of the last scan (FitRows')"),
                   "points": PortInformation(np.ndarray, description="the scan points, robot frame, m"),
                   "time": PortInformation(float, description="clock time of the points, s"),
                   "help": PortInformation(Help, description="the call for help standing, or None")}
    OUTPUT_PORTS = {"goals": _GOALS}
    WIRING = {"pose": keys.TURN_POSE, "map": keys.TURN_MAP, "blocked": keys.OBSTACLE_BLOCKED,
              "ahead": keys.OBSTACLE_AHEAD, "lines": keys.ROW_LINES, "points": keys.SCAN_POINTS,
              "time": keys.SCAN_TIME, "help": keys.HELP, "goals": keys.GOALS}

    def __init__(self, name: str | None = None, to: Literal["along", "into"] = "along", tolerance: float = 1.72,
                 fastest: float = PIVOT_RATE, slowest: float = MIN_PIVOT_RATE, creep: float = 0.0, room: float = 0.45,
                 slide: float = 0.3, match_steps: int = 2, creep_s: float = 1.0, resume_after: float = 1.0,
                 robot: RobotModel = DEFAULT_ROBOT) -> None:
        super().__init__(name or f"Pivot {to}")
        if (not 0 < slowest <= fastest or tolerance <= 0 or not 0 <= creep <= 1 or slide <= 0 or match_steps < 1
                or creep_s < 0):
            raise ValueError("need 0 < slowest <= fastest, tolerance > 0, creep in 0..1, slide > 0, match_steps >= 1, "
                             "creep_s >= 0")
        self.quarter = 1.0 if to == "along" else 2.0  # quarter turns from +s, towards the turn side
        self.creep, self.room, self.creep_s = creep, room, creep_s
        self.control = PivotControl(robot, math.radians(tolerance), fastest, slowest, slide=slide, budget=match_steps)
        self.clock: Clock | None = None
        self._turn: float | None = None  # map.started of the pivot under way (None: none)
        self._slid = False
        self._calling = False
        self._points_at: float | None = None  # clock time of the last scan observed
        self._creep_until: float | None = None  # clock time a creep goes on until (None: not creeping)
        self.resume_after = resume_after
        self._ticked: float | None = None  # clock time of the last tick

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        bb = self.bb
        now, pose, turn = self.clock(), bb.pose, bb.map
        calling = self.read("help", None) is not None
        answered, self._calling = self._calling and not calling, calling
        # Not ticked for a while (another module had the robot: the recovery's call for help, answered by
        # taking the crate away): the pivot starts afresh from here; its patience had counted the wait
        # (real field 21: "slid" the tick it came back, 60 s later).
        away = self._ticked is not None and now - self._ticked > self.resume_after and not calling
        self._ticked = now
        if turn.started != self._turn or answered or away:
            self._turn, self._slid, self._creep_until = turn.started, False, None
            self.control.start(pose, now)
        if self._slid:
            bb.goals = _STOP
            self.feedback_message = "slid: waiting for the call to be answered"
            return FAILURE
        heading = turn.side * self.quarter * math.pi / 2
        blocked = self.read("blocked", False)
        creeping = self._creep_until is not None and now < self._creep_until
        if (self.creep and (blocked or creeping)
                and abs(math.remainder(heading - pose.psi, math.tau)) > self.control.tolerance):
            # The pivot would touch something (plants missing to the bed end made the row end early,
            # a crate beside, ragged bed ends): creep out into the headland until there is room to turn,
            # on when facing out, back when facing the beds (creeping on then took it nearer them: real
            # field 176); the place to hold is then here. Backing, ObstacleStop judges the way behind.
            # A creep goes on for creep_s before the pivot is tried again: tried every other tick, the
            # treads' ramps never evened out after the one turning tick let through, and the straight
            # creep turned the robot 40 degrees into the crate it was creeping past (real field 83).
            out = math.cos(pose.psi) >= 0.0  # +s, the frame's out of the field, lies ahead
            if not out or self.read("ahead", math.inf) > self.room:
                if blocked:
                    self._creep_until = now + self.creep_s
                self.control.hold_here()
                bb.goals = Goals(0.0, self.creep if out else -self.creep)
                self.feedback_message = "blocked: creeping on" if out else "blocked: backing out"
                return RUNNING
        self._creep_until = None
        at = self.read("time", None)
        if at is not None and at != self._points_at:
            self._points_at = at
            points = self.read("points", None)
            if points is not None:
                self.control.observe(points, pose.psi)
        found = self.read("lines", None)
        scan = found.time if found is not None and found.found else None
        step = self.control.step(pose, heading, now, scan, blocked=self.read("blocked", False))
        if step.state == "slid":
            self._slid = True
            bb.goals = _STOP
            self.feedback_message = f"slid {step.drift:.2f} m from where the pivot began"
            return FAILURE
        if step.state == "faced":
            self._turn = None  # done: a pivot asked again starts afresh
            bb.goals = _STOP
            self.feedback_message = "faced"
            return SUCCESS
        bb.goals = step.goals
        self.feedback_message = (f"{math.degrees(step.error):+.0f} deg to turn, {step.state}, drift {step.drift:.2f} m"
                                 + (f", boost {step.boost:.2f}" if step.boost > 1 else ""))
        return RUNNING


class PassObstacle(Leaf):
    """Choose the lane along the headland: the usual one, or one that passes what stands on it with room.

    The lane comes from the free corridors across the headland over the
    stretch the footprint is about to sweep, from its tail to 1.6 m ahead
    (:func:`~rowpilot.estimation.headland.plan_lane`): an obstacle ahead or
    beside, a ragged bed end reaching out, or both, are passed on whichever
    side has room between them, the bed ends (``min_lane``) and the
    headland's edge (``headland``: the field's, as declared; the simulator
    tells the field file's), ``clearance`` m off them where the gap allows, in
    a narrower gap's middle when the footprint keeps ``tight`` m either side;
    with room nowhere the lane stays and ObstacleStop holds the robot until
    the way clears. A detour is kept until the robot's middle is past what
    made it, looked at afresh every scan, through the one turn
    (``map.started``). Within ``place_within`` m of the next aisle's middle
    the lane ends where the pivot into the aisle has room
    (:func:`~rowpilot.estimation.pivot_place.pivot_place`): the lane itself
    when its pivot's sweep is clear, else the clear place nearest it within
    ``place_span`` (a crate just beyond the aisle's mouth held the pivot a
    few cm from room); none clear, the lane stays (ObstacleStop holds the
    pivot, the recovery calls).

    Reads: ``pose``, ``map``, ``points``, ``time``, ``headland``, ``lane``.
    Writes: ``lane_now`` (m from the bed ends to drive at). Returns: SUCCESS.

    Args:
        min_lane: m; the nearest lane to the bed ends a detour may take (footprint half width + clearance).
        clearance: m kept between the footprint and an obstacle it passes, where the gap allows.
        tight: m the footprint keeps from the obstacle and the headland's edge in a narrower gap.
        edge: m kept from the headland's edge, where the gap allows.
        place_within: m before the next aisle's middle from which the pivot's place is planned (0: never).
        place_span: m either side of the lane the pivot's place may move.
        margin: m the pivot's footprint is grown by (ObstacleStop's margin).
        stop_gap: m clear ahead of the footprint that driving to the pivot's place needs (ObstacleStop's).
    """

    INPUT_PORTS = {
        "pose": _POSE, "map": _MAP,
        "points": PortInformation(np.ndarray, description="the scan points, robot frame, m"),
        "time": PortInformation(float, description="clock time of the points, s"),
        "headland": PortInformation(float, description="m of headland beyond the bed ends a detour may use"),
        "lane": PortInformation(float, description="m from the bed ends to the middle of the usual lane"),
    }
    OUTPUT_PORTS = {"lane_now": PortInformation(float, description="m from the bed ends to drive along, this tick")}
    WIRING = {"pose": keys.TURN_POSE, "map": keys.TURN_MAP, "points": keys.SCAN_POINTS, "time": keys.SCAN_TIME,
              "headland": keys.FIELD_HEADLAND, "lane": keys.FIELD_LANE,
              "lane_now": keys.TURN_LANE}

    def __init__(self, name: str | None = None, min_lane: float = 0.4, clearance: float = 0.15, tight: float = 0.08,
                 edge: float = 0.1, place_within: float = 1.2, place_span: float = 0.15, margin: float = 0.04,
                 stop_gap: float = 0.3, robot: RobotModel = DEFAULT_ROBOT) -> None:
        super().__init__(name or "Pass an obstacle")
        if (min_lane <= 0 or clearance < 0 or not 0 <= tight <= clearance or edge < 0 or place_within < 0
                or place_span < 0 or margin < 0 or stop_gap < 0):
            raise ValueError("need min_lane > 0, clearance >= 0, 0 <= tight <= clearance, edge >= 0, "
                             "place_within >= 0, place_span >= 0, margin >= 0 and stop_gap >= 0")
        self.min_lane, self.clearance, self.half_width = min_lane, clearance, robot.half_width
        self.tight, self.edge, self.half_length = tight, edge, robot.front
        self.place_within, self.place_span, self.margin, self.stop_gap = place_within, place_span, margin, stop_gap
        self._turn: float | None = None
        self._lane = 0.5
        self._until: float | None = None
        self._scan: float | None = None
        self._place: float | None = None  # the pivot's place chosen (None: none, or none clear)
        self._place_for: float | None = None  # the lane it was chosen from

    def update(self) -> Status:
        bb = self.bb
        lane, turn = self.read("lane", 0.5), bb.map
        if turn.started != self._turn:  # a new turn: the usual lane
            self._turn, self._lane, self._until, self._scan = turn.started, lane, None, None
            self._place = self._place_for = None
        t = bb.time
        new_scan = t != self._scan
        pose = bb.pose
        self._lane, self._until = plan_lane(
            pose, turn.side, bb.points, lane, self._lane, self._until, self.read("headland", 1.5),
            self.half_width, self.clearance, self.min_lane, new_scan=new_scan,
            tight=self.tight, edge=self.edge, half_length=self.half_length)
        self._scan = t
        self.feedback_message = "usual lane" if self._until is None else f"passing at {self._lane:.2f} m"
        drive = self._lane
        if turn.target is not None and -0.1 <= turn.side * (turn.target - pose.c) <= self.place_within:
            if new_scan or self._place_for != self._lane:
                # the place kept only while the lane it was planned from stays (a detour chosen meanwhile
                # plans afresh: the place must not lead back to what the detour passes)
                kept = self._place if self._place_for == self._lane else None
                self._place = pivot_place(pose, turn.side, turn.target, bb.points, self._lane, kept,
                                          self.half_length, self.half_width, self.margin, self.stop_gap,
                                          self.place_span)
                self._place_for = self._lane
            if self._place is None:
                self.feedback_message += "; no room to pivot in at the next aisle"
            elif abs(self._place - self._lane) > 1e-9:
                drive = self._place
                self.feedback_message += f"; pivoting in at {drive:.2f} m, where it has room"
        else:
            self._place = self._place_for = None
        bb.lane_now = drive
        return SUCCESS


class DriveLane(Leaf):
    """Drive along the headland lane to the next aisle's middle.

    It holds the lane (``lane_now`` m from the bed ends): heading towards the
    beds when beyond it, out into the headland when short of it, up to
    straight out to step past an obstacle; far off the heading wanted it
    turns on the spot first. It slows over the last quarter metre. When
    ObstacleStop holds that pivot (``blocked``: something beside is in its
    sweep) while the robot faces along the lane, it creeps on along it at
    ``creep`` for ``creep_s`` before the pivot is tried again: the way on is
    ObstacleStop's to judge, and past what held it the pivot has room (a
    robot squeezed between a bed end and a crate stood there till a call).

    With no next aisle planned (no line seen beyond the aisle's own on the
    turn side) it drives on along the lane at ``search`` to look for one:
    standing, it would see nothing new, and LastAisle counts only the scans
    of a robot that moves along the headland.

    Reads: ``pose``, ``map`` (the side, the next aisle), ``lane_now``,
    ``blocked``, the clock bound as ``clock``. Writes: ``goals``. Returns: RUNNING until the robot's middle is within
    ``tolerance`` of the next aisle's, then SUCCESS (goals 0).

    Args:
        cruise: the forward goal along the lane, 0..1.
        tolerance: m; the crossing is done within it of the next aisle's middle.
        fastest: rad/s, the fastest pivot asked when far off the heading.
        slowest: rad/s, the slowest pivot asked.
        search: the forward goal along the lane while no next aisle is planned, 0..1.
        creep: the forward goal to creep on at while a pivot is held (0: wait).
        creep_s: s a creep goes on, once held, before the pivot is tried again.
        along: degrees; the robot creeps only when facing along the lane within it.
    """

    INPUT_PORTS = {"pose": _POSE, "map": _MAP, "blocked": _BLOCKED,
                   "lane_now": PortInformation(float, description="m from the bed ends to drive along")}
    OUTPUT_PORTS = {"goals": _GOALS}
    WIRING = {"pose": keys.TURN_POSE, "map": keys.TURN_MAP, "lane_now": keys.TURN_LANE, "blocked": keys.OBSTACLE_BLOCKED,
              "goals": keys.GOALS}

    def __init__(self, name: str | None = None, cruise: float = CRUISE, tolerance: float = 0.01,
                 fastest: float = PIVOT_RATE, slowest: float = MIN_PIVOT_RATE, search: float = 0.4,
                 creep: float = 0.4, creep_s: float = 1.0, along: float = 30.0,
                 robot: RobotModel = DEFAULT_ROBOT) -> None:
        super().__init__(name or "Drive the lane")
        if (not 0 < cruise <= 1 or tolerance <= 0 or not 0 < slowest <= fastest or not 0 < search <= 1
                or not 0 <= creep <= 1 or creep_s < 0 or not 0 <= along < 90):
            raise ValueError("need cruise in (0, 1], tolerance > 0, 0 < slowest <= fastest, search in (0, 1], "
                             "creep in 0..1, creep_s >= 0, along in 0..90")
        self.cruise, self.tolerance, self.fastest, self.slowest = cruise, tolerance, fastest, slowest
        self.search, self.creep, self.creep_s, self.along = search, creep, creep_s, math.radians(along)
        self.robot = robot
        self.clock: Clock | None = None
        self._creep_until: float | None = None  # clock time a creep goes on until (None: not creeping)

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def initialise(self) -> None:
        self._creep_until = None

    def update(self) -> Status:
        bb = self.bb
        pose, turn = bb.pose, bb.map
        side = turn.side
        if turn.target is None:
            togo = math.inf
            self.feedback_message = "no next aisle planned yet: looking along the lane"
        else:
            togo = side * (turn.target - pose.c)
            self.feedback_message = f"{togo:.2f} m to the next aisle"
        if togo <= self.tolerance:
            bb.goals = _STOP
            self.feedback_message = "at the next aisle"
            return SUCCESS
        lane = self.read("lane_now", 0.5)
        want = side * (math.pi / 2 + max(-math.pi / 2, min(0.5, 3.0 * (pose.s - lane))))
        # The frame's psi is not wrapped (a turn back pivots through pi): the error is, or a robot facing
        # the lane at psi = 3/2 pi would turn a whole turn the other way (MuJoCo terrain_across_6).
        err = math.remainder(want - pose.psi, math.tau)
        if abs(err) > 0.3:  # far off the heading wanted: turn on the spot first
            assert self.clock is not None, "setup() binds the clock"
            now = self.clock()
            facing = abs(math.remainder(side * math.pi / 2 - pose.psi, math.tau)) < self.along
            if self.creep and facing and self.read("blocked", False) and (
                    self._creep_until is None or now >= self._creep_until):
                self._creep_until = now + self.creep_s
            if self._creep_until is not None and now < self._creep_until and facing:
                bb.goals = Goals(0.0, self.creep)
                self.feedback_message += ": the pivot held, creeping on"
                return RUNNING
            bb.goals = Goals(self.robot.turning_for(pivot_rate(err, self.fastest, self.slowest)), 0.0)
            return RUNNING
        if turn.target is None:
            bb.goals = Goals(self.robot.turning_for(1.5 * err), self.search)
            return RUNNING
        forward = max(0.3, min(self.cruise, togo / 0.25 * self.cruise))
        bb.goals = Goals(self.robot.turning_for(1.5 * err), forward)
        return RUNNING


class LastAisle(Leaf):
    """Test for the field's end: the next aisle's line missing where it would be seen, scan after scan.

    A next line would lie within 1.5 m beyond the last line seen on the turn
    side; once that place is within ``sight`` m of the LIDAR and
    ``end_votes`` scans in a row find no next aisle, this was the last aisle.
    A scan votes only once the robot has moved ``step`` m along the headland
    towards the next aisle since the last vote (``pose.c``, the headland
    frame's odometry corrected by the lines): a robot that stands (pivoting
    towards its lane, held by an obstacle) sees nothing new, and sparse
    single plants at a grazing angle 2 m off can stay unseen from one place
    for many scans. Such a scan neither votes nor starts the count again.
    A scan with plant points where the next aisle's lines would end
    (``ends_beyond``: dense plants seen end on show too few for a line)
    starts it again. The count starts again at each turn (``map.started``) and after a gap of
    more than ``max_gap`` s between two of its ticks (another phase or
    module ran).

    Reads: ``pose``, ``map``, ``time``, ``points``, the clock bound as ``clock``.
    Returns: SUCCESS at the field's end, else FAILURE.

    Args:
        sight: m within which a plant line is surely seen (the LIDAR reaches 3 m).
        end_votes: scans in a row that must miss the next aisle.
        max_gap: s; a longer gap between two of its ticks starts the count again.
        step: m along the headland the robot must move between two votes (0: every scan votes).
    """

    INPUT_PORTS = {"pose": _POSE, "map": _MAP,
                   "time": PortInformation(float, description="clock time of the scan points, s: one vote a scan"),
                   "points": PortInformation(np.ndarray, description="the scan points, robot frame, m")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"pose": keys.TURN_POSE, "map": keys.TURN_MAP, "time": keys.SCAN_TIME, "points": keys.SCAN_POINTS}

    def __init__(self, name: str | None = None, sight: float = 2.6, end_votes: int = 20, max_gap: float = 0.2,
                 step: float = 0.01) -> None:
        super().__init__(name or "Last aisle?")
        if sight <= 0 or end_votes < 1 or max_gap <= 0 or step < 0:
            raise ValueError("need sight > 0, end_votes >= 1, max_gap > 0 and step >= 0")
        self.sight, self.end_votes, self.max_gap, self.step = sight, end_votes, max_gap, step
        self.clock: Clock | None = None
        self._votes = 0
        self._turn: float | None = None
        self._tick: float | None = None
        self._scan: float | None = None
        self._at: float | None = None  # pose.c at the last vote (or where the count started)

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        bb = self.bb
        now, turn = self.clock(), bb.map
        pose = bb.pose
        if turn.started != self._turn or self._tick is None or now - self._tick > self.max_gap:
            self._votes, self._turn, self._at = 0, turn.started, pose.c
        self._tick = now
        t = bb.time
        if t != self._scan:
            self._scan = t
            if turn.found or not next_line_in_sight(pose, turn, self.sight) or \
                    ends_beyond(pose, turn, self.read("points", None)):
                self._votes, self._at = 0, pose.c
            elif self._at is None or turn.side * (pose.c - self._at) >= self.step:
                self._votes, self._at = self._votes + 1, pose.c
            # else: not moved on since the last vote; this scan shows nothing new
        self.feedback_message = f"{self._votes} of {self.end_votes} scans without a next aisle"
        return SUCCESS if self._votes >= self.end_votes else FAILURE


class EndClear(Leaf):
    """Test whether the field's end LastAisle found is sure: the bed ends measured and the view clear.

    No next aisle seen is the field's end only when the robot could have
    seen one. It could not when:

    - the row's two line ends disagreed at the turn's start (``map.doubtful``:
      a crate over a bed end carries a plant line on) and the localiser knows
      no bed end here to tell which was the bed end;
    - the turn's frame and the localiser disagree by more than ``tolerance``
      m on how far out of the bed ends the robot is (the lane not where the
      turn thinks: the next aisle's lines may lie beyond the LIDAR's sight);

    each of these two only while the scans of this turn have not measured
    the bed ends themselves: ``measured`` scans whose plant lines' ends
    agreed there (``map.ends_seen``, three or more ends together) outweigh
    the row's first two ends and the localiser's dead-reckoned ``x`` (which
    a curved field's rows, bending away from its straight lines, can carry
    metres off);
    - something stands in the headland between the robot and where the next
      line would be (``view_blocked``: a crate, a person) and may hide it;
    - an earlier turn of the mission saw the lines of an aisle beyond the
      last line this turn has seen (``map.more``: the field's evidence says
      it goes on).

    Reads: ``pose``, ``map``, ``points``, ``lane``, ``estimate`` and
    ``lattice`` (the localiser's). Returns: SUCCESS when the end is sure,
    FAILURE when it is not (the feedback message says why).

    Args:
        tolerance: m; the turn's frame and the localiser may differ by this much along the rows.
        min_points: scan points in the headland's view that make it blocked.
        measured: scans of the turn whose line ends agreed that make its bed ends measured (0: never).
    """

    INPUT_PORTS = {"pose": _POSE, "map": _MAP,
                   "points": PortInformation(np.ndarray, description="the scan points, robot frame, m"),
                   "lane": PortInformation(float, description="m from the bed ends to the middle of the usual lane"),
                   "estimate": PortInformation(tuple, description="the localiser's pose, rows frame (x along the rows)"),
                   "lattice": PortInformation(Lattice, description="the localiser's bed ends' x (None: unseen)")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"pose": keys.TURN_POSE, "map": keys.TURN_MAP, "points": keys.SCAN_POINTS, "lane": keys.FIELD_LANE,
              "estimate": keys.POSE, "lattice": keys.POSE_LATTICE}

    def __init__(self, name: str | None = None, tolerance: float = 0.3, min_points: int = 5, measured: int = 3,
                 robot: RobotModel = DEFAULT_ROBOT) -> None:
        super().__init__(name or "The field's end sure?")
        if tolerance <= 0 or min_points < 1 or measured < 0:
            raise ValueError("need tolerance > 0, min_points >= 1 and measured >= 0")
        self.tolerance, self.min_points, self.half_width = tolerance, min_points, robot.half_width
        self.measured = measured

    def update(self) -> Status:
        bb = self.bb
        pose, turn = bb.pose, bb.map
        if turn.more:
            self.feedback_message = "an earlier turn saw an aisle beyond the last line seen here"
            return FAILURE
        measured = 0 < self.measured <= turn.ends_seen  # the scans saw the bed ends: the frame's s is theirs
        beyond = None if measured else beyond_bed_ends(self.read("estimate", None), self.read("lattice", None))
        if not measured and beyond is None and turn.doubtful:
            self.feedback_message = "the row's line ends disagreed and no bed end is known here"
            return FAILURE
        if beyond is not None and abs(beyond - pose.s) > self.tolerance:
            self.feedback_message = f"the bed ends unclear: {pose.s:.2f} m out by the turn, {beyond:.2f} m by the localiser"
            return FAILURE
        points = self.read("points", None)
        n = 0 if points is None else view_blocked(pose, turn, points, self.read("lane", 0.5),
                                                  half_width=self.half_width, min_points=self.min_points)
        if n:
            self.feedback_message = f"the view along the headland blocked ({n} points)"
            return FAILURE
        self.feedback_message = "sure"
        return SUCCESS


class OffNextAisle(Leaf):
    """Test whether the next aisle's middle lies more than ``widths`` aisle widths on along the lane from the robot.

    The lane was driven to the next aisle's middle, but the map re-plans it
    at every scan: a line seen in the aisle's mouth while pivoting in is an
    object there, and the next aisle becomes the one beyond, a pitch along
    the lane. Pivoting in or entering there, the robot would drive across
    the bed ends (real field 100: 530 s of driving in and backing out, or
    before it circles). The tree then goes back to the lane
    (``trees/field_turn.yaml``: PIVOT_IN and ENTER, back to CROSS). Only on
    along the lane: ``DriveLane`` is done at a middle it has passed, so a
    middle re-planned behind the robot would send it to the lane and back
    tick after tick (real fields 8, 15, 91 and 143 stood so until the field
    watch called); there the entry steers for it.

    Reads: ``pose``, ``map`` (``side``, ``target``, ``width``). Returns:
    SUCCESS when the next aisle's middle is more than ``widths * map.width``
    on along the lane (towards ``map.side``), FAILURE nearer, behind, or
    with no next aisle planned.

    Args:
        widths: the share of the aisle's width the robot's middle may be off the next aisle's.
    """

    INPUT_PORTS = {"pose": _POSE, "map": _MAP}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"pose": keys.TURN_POSE, "map": keys.TURN_MAP}

    def __init__(self, name: str | None = None, widths: float = 0.5) -> None:
        super().__init__(name or "Off the next aisle?")
        if widths <= 0:
            raise ValueError("need widths > 0")
        self.widths = widths

    def update(self) -> Status:
        pose, turn = self.read("pose"), self.read("map")
        if pose is None or turn is None or turn.target is None:
            self.feedback_message = "no next aisle planned"
            return FAILURE
        on = turn.side * (turn.target - pose.c)
        self.feedback_message = f"the next aisle's middle {on:.2f} m on along the lane"
        return SUCCESS if on > self.widths * turn.width else FAILURE


class EnterAisle(Leaf):
    """Drive into the next aisle: on its plant lines once the row fit sees them, else on the headland pose.

    At the aisle's mouth the row fit measures the aisle's middle and
    direction directly, where the pose (from a map of line positions made
    across the headland, biased by single plants' canopies) can be a dozen
    cm off. When ObstacleStop still stops the way in (``blocked``: a bed end
    in the path asked), it turns on the spot to face the aisle, then drives
    in again; when it already faces it, or the turn on the spot would
    touch, it backs out to the lane and tries again. It keeps that mode from
    ``initialise`` while it runs (``NEEDS_RUNNING``).

    Reads: ``pose``, ``map``, ``fit``, ``blocked``, ``lane``. Writes:
    ``goals``. Returns: RUNNING until the robot's middle is ``depth`` m
    inside the bed ends, then SUCCESS (driving on, as it was).

    Args:
        cruise: the forward goal into the aisle, 0..1 (backing out at half of it).
        depth: m inside the bed ends the robot's middle must reach.
        tolerance: degrees; facing the aisle is done within it.
        min_aisle: m; the row fit's lines closer than this are no aisle.
        max_aisle: m; nor are lines farther apart than this.
        lateral_gain: rad/s per m off the aisle's middle.
        heading_gain: rad/s per rad of heading error.
    """

    NEEDS_RUNNING = True

    INPUT_PORTS = {"pose": _POSE, "map": _MAP,
                   "fit": PortInformation(AisleFit, description="the aisle's plant lines, as the row fit sees them"),
                   "blocked": _BLOCKED,
                   "lane": PortInformation(float, description="m from the bed ends to back out to")}
    OUTPUT_PORTS = {"goals": _GOALS}
    WIRING = {"pose": keys.TURN_POSE, "map": keys.TURN_MAP, "fit": keys.ROW_FIT, "blocked": keys.OBSTACLE_BLOCKED,
              "lane": keys.FIELD_LANE, "goals": keys.GOALS}

    def __init__(self, name: str | None = None, cruise: float = CRUISE, depth: float = 0.1, tolerance: float = 1.72,
                 min_aisle: float = MIN_AISLE, max_aisle: float = MAX_AISLE, lateral_gain: float = LATERAL_GAIN,
                 heading_gain: float = HEADING_GAIN, robot: RobotModel = DEFAULT_ROBOT) -> None:
        super().__init__(name or "Enter the aisle")
        if not 0 < cruise <= 1 or depth < 0 or not 0 < min_aisle < max_aisle:
            raise ValueError("need cruise in (0, 1], depth >= 0, 0 < min_aisle < max_aisle")
        self.cruise, self.depth, self.tolerance = cruise, depth, math.radians(tolerance)
        self.min_aisle, self.max_aisle = min_aisle, max_aisle
        self.lateral_gain, self.heading_gain = lateral_gain, heading_gain
        self.robot = robot
        self.initialise()

    def initialise(self) -> None:
        self._mode = "drive"  # drive in, face the aisle on the spot, or back off
        self._faced = False  # the last turn on the spot faced the aisle, and driving in was stopped after it

    def _pivot(self, psi: float, heading: float) -> Goals | None:
        err = math.remainder(heading - psi, math.tau)  # psi is not wrapped (DriveLane)
        if abs(err) <= self.tolerance:
            return None
        return Goals(self.robot.turning_for(pivot_rate(err)), 0.0)

    def update(self) -> Status:
        bb = self.bb
        pose, turn = bb.pose, bb.map
        if turn.target is None:
            bb.goals = _STOP
            self.feedback_message = "no next aisle planned yet"
            return RUNNING
        blocked = self.read("blocked", False)
        if self._mode == "drive" and blocked:
            self._mode = "back" if self._faced else "face"
            self._faced = False
        elif self._mode == "face" and blocked:
            self._mode = "back"
        elif self._mode == "back" and (blocked or pose.s >= self.read("lane", 0.5)):
            self._mode = "face"
        self.feedback_message = self._mode
        if self._mode == "back":
            bb.goals = Goals(0.0, -0.5 * self.cruise)
            return RUNNING
        fit = self._aisle_ahead()
        side = turn.side
        if self._mode == "face":
            if fit is not None:
                want = pose.psi + fit.heading + math.atan(fit.middle() or 0.0)  # a metre into the aisle, on its middle
            else:
                aim = math.atan2(turn.target - pose.c, -1.0)  # along -s, a metre into the aisle
                want = side * math.pi + math.remainder(aim - side * math.pi, 2 * math.pi)
            goals = self._pivot(pose.psi, want)
            if goals is not None:
                bb.goals = goals
                return RUNNING
            self._mode, self._faced = "drive", True
        if fit is not None:
            rate = steer_rate(fit, self.lateral_gain, self.heading_gain)
        else:
            # The new pass runs along -s; its left is -c.
            y = pose.c - turn.target  # the target's offset to the robot's left in the new pass
            rate = approach_rate(y, math.remainder(pose.psi - side * math.pi, math.tau), self.lateral_gain,
                                 self.heading_gain)
        bb.goals = Goals(self.robot.turning_for(rate), self.cruise)
        return SUCCESS if pose.s <= -self.depth else RUNNING

    def _aisle_ahead(self) -> AisleFit | None:
        """The row fit, when it shows the aisle being entered: both plant lines, an aisle's width apart, running on ahead."""
        fit = self.read("fit", None)
        if fit is None or fit.left is None or fit.right is None or fit.left_end is None or fit.right_end is None:
            return None
        if not self.min_aisle <= fit.left - fit.right <= self.max_aisle or min(fit.left_end, fit.right_end) < 0.5:
            return None
        if abs(fit.heading) > 0.5 or abs(fit.middle() or 0.0) > 0.5 * (fit.left - fit.right):
            return None  # not the aisle ahead, or not one the robot is in front of
        return fit


class TurnBack(Leaf):
    """Turn back along the headland for the aisles the other side of the start aisle.

    The field's end was found on the side the robot first turned to (it
    started in a middle or an outer aisle): every aisle from the start aisle
    to here is done, so the next is the one beyond the start aisle on the
    other side. Asks TrackHeadland (``back``) to turn its frame to the other
    side past the aisles done but the one just ended, and flips
    ``next_turn`` (the sweep goes the other way now: the turns after the
    next alternate from the other side). Once a mission: ``turned_back``.

    At the field's end the second time, or the first when OuterStart set
    ``turned_back`` (an outer start shown), it says why the mission ends
    (``end``): the field's end on both sides; a trip back that found no
    aisle beyond the start aisle (no aisle done since it turned back); or
    the field's end on the side turned to, started in an outer aisle.

    Reads: ``done`` (aisles driven to their end), ``turned_back``.
    Writes: ``back``, ``next_turn``, ``turned_back``; ``end`` at the end.
    Returns: FAILURE when it has turned back before (the field's end on both
    sides: the field is done), else SUCCESS.
    """

    INPUT_PORTS = {"done": PortInformation(int, description="aisles driven to their end")}
    OUTPUT_PORTS = {"back": PortInformation(int, description="aisles the turn passes over on the other side"),
                    "next_turn": PortInformation(int, description="the turn at the next row end, flipped"),
                    "turned_back": PortInformation(bool, description="the robot turned back once"),
                    "end": PortInformation(str, description="why the mission ends, at the field's end")}
    WIRING = {"done": keys.AISLES_DONE, "back": keys.TURN_BACK, "next_turn": keys.NEXT_TURN,
              "turned_back": keys.TURNED_BACK, "end": keys.FIELD_END}

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name or "Turn back")
        self._back_at: int | None = None  # aisles done when it turned back (None: it has not)

    def update(self) -> Status:
        bb = self.bb
        done = int(self.read("done", 1))
        if self.read("turned_back", False):
            if self._back_at is None:
                bb.end = f"the field's end on the side turned to after {done} aisles; the start aisle an outer one " \
                         "(open ground seen beyond its outer bed)"
            elif done == self._back_at:
                bb.end = f"the trip back found no aisle beyond the start aisle: the field's end on both sides, " \
                         f"{done} aisles"
            else:
                bb.end = f"the field's end on both sides, {done} aisles"
            self.feedback_message = f"turned back before: {bb.end}"
            return FAILURE
        skip = max(0, done - 1)
        bb.back = skip
        bb.next_turn = -bb.next_turn
        bb.turned_back = True
        self._back_at = done
        self.feedback_message = f"turning back past {skip} aisles done"
        return SUCCESS


class OuterStart(Leaf):
    """Test, on the first turn, whether the start aisle is the outer one away from the turn side: on evidence only.

    An outer start needs positive evidence: the first turn's map shows the
    start aisle's outer bed (one line beyond the aisle's own on the side away
    from the turn, and no other) and ``votes`` scans or more saw open
    ground where the next aisle's far line would be, an aisle width beyond
    it, none seeing anything there (``map.open_behind``, counted by
    TrackHeadland). Nothing seen is no evidence: lines two metres off are
    often missed (single plants, a gap, the LIDAR's reach), and the robot
    then turns back at the field's end once (TurnBack), where a trip back
    that finds no aisle ends the mission saying so. A needless trip costs
    time; a missed side of the field is not picked and nothing is said. Only
    the first turn (``done`` is 1) judges it: later turns are far from the
    start aisle.

    Reads: ``map``, ``done``. Returns: SUCCESS when it is the first turn and
    the start aisle is shown to be outer, else FAILURE.

    Args:
        margin: m beyond the aisle's half width within which a line is the aisle's own.
        min_aisle: m; two lines closer are an object's sides, not an aisle.
        max_aisle: m; two lines farther apart are not one aisle's.
        votes: scans that must have seen open ground beyond the outer bed.
    """

    INPUT_PORTS = {"map": _MAP, "done": PortInformation(int, description="aisles driven to their end")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"map": keys.TURN_MAP, "done": keys.AISLES_DONE}

    def __init__(self, name: str | None = None, margin: float = 0.15, min_aisle: float = MIN_AISLE,
                 max_aisle: float = MAX_AISLE, votes: int = 10) -> None:
        super().__init__(name or "Started in an outer aisle?")
        if votes < 1:
            raise ValueError("need votes >= 1")
        self.margin, self.min_aisle, self.max_aisle, self.votes = margin, min_aisle, max_aisle, votes

    def update(self) -> Status:
        turn = self.read("map", None)
        if turn is None or int(self.read("done", 0)) != 1:
            return FAILURE
        own = 0.5 * turn.width + self.margin
        behind = sorted(-turn.side * c for c in turn.lines if -turn.side * c > own)
        # an aisle there: two lines an aisle apart (an outer bed alone shows one line beyond the aisle's own)
        aisles = sum(self.min_aisle <= far - near <= self.max_aisle for near, far in zip(behind, behind[1:]))
        outer = len(behind) == 1 and turn.open_behind >= self.votes  # the outer bed's line alone, open beyond it
        self.feedback_message = (f"{len(behind)} lines, {aisles} corridors beyond the start aisle the other way, "
                                 f"open ground beyond in {turn.open_behind} scans: "
                                 + ("an outer start" if outer else "not shown outer, the other side later"))
        return SUCCESS if outer else FAILURE
