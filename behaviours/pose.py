"""Localise: where the robot is without GPS, a thin adapter over estimation/localiser.py.

The pose is dead-reckoned from the motor commands written and corrected by
the plant lines the one finder found in each scan (``/rows/lines``); the
module docstring of :mod:`rowpilot.estimation.localiser` says how.
"""

from __future__ import annotations

import math
from typing import Any

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.core.freshness import STALE_AFTER
from rowpilot.core.io import Clock
from rowpilot.core.values import MotorCommand, PutIn
from rowpilot.estimation.headland import HeadlandMap
from rowpilot.estimation.localiser import Lattice, Localiser, Pose
from rowpilot.estimation.plantlines import PlantLines
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel

__all__ = ["Pose", "Lattice", "Localise"]


class Localise(Leaf):
    """Dead reckoning from the motor commands, corrected from the plant lines of each scan.

    Each tick integrates the motor command written last tick (it drove the
    robot since) over the bound clock's time step, through the robot
    model's motor mapping inverted. Each new scan's lines (``lines``, the
    one finder's) correct the heading, ``y`` against the lattice of plant
    lines and, where they end together near the robot, ``x`` against the
    bed ends (estimation/localiser.py).

    The pitch (aisle middle to aisle middle) is measured where a headland
    turn's map (``turn``) has seen both lines of the aisle beyond: from an
    aisle's mouth a LIDAR seldom sees the four lines of two whole aisles the
    lattice's own measurement needs (single plants, a narrow headland), and
    a wrong pitch puts the aisles beyond the start in the wrong place.

    A call for help answered (``answers`` changed: the operator may have
    moved the robot) makes the localiser find its pose afresh on the
    lattice (``Localiser.moved``, told where the rows ran in the last scan
    before, and the aisle the call asked to be put in, ``put_in``, when it
    named one for this answer); the scans of the first ``settle`` s after
    it still hold points from before a move and fix nothing.

    Reads: ``command``, ``lines``, ``turn`` (optional), ``answers``, ``put_in`` (optional), the clock bound as
    ``clock``.
    Writes: ``pose`` (Pose in the rows frame), ``lattice`` (Lattice),
    ``aisle`` (the nearest aisle's index, 0 = start aisle, counting to the
    right). Returns: SUCCESS (RUNNING-free: it never holds the tree).

    Args:
        pitch: m, aisle centre to aisle centre, until measured in a headland.
        heading_gain: fraction of the heading error a scan measures that it corrects.
        lateral_gain: fraction of the error across the rows a scan measures that it corrects.
        along_gain: fraction of the error along the rows (against a bed end) a scan measures that it corrects.
        end_reach: m; bed ends farther along than this are not used (sparse points there).
        min_points: points a plant line needs to correct the pose.
        min_span: m a plant line must span along the rows to correct the pose.
        settle: s after an answer whose scans fix nothing (the LIDAR freshness window).
    """

    INPUT_PORTS = {
        "command": PortInformation(MotorCommand, description="the servo command written last tick (left, right)"),
        "lines": PortInformation(PlantLines, description="the plant lines of the last scan (FitRows')"),
        "turn": PortInformation(HeadlandMap, description="the headland turn's map (TrackHeadland's): the pitch it measured"),
        "answers": PortInformation(int, description="calls for help answered since the start (the robot may have been moved)"),
        "put_in": PortInformation(PutIn, description="the aisle a call asked the operator to put the robot in (AskToPutIn)"),
    }
    OUTPUT_PORTS = {
        "pose": PortInformation(Pose, description="x m along the rows, y m left of the start aisle, heading rad"),
        "lattice": PortInformation(Lattice, description="aisle width and pitch, m, and the bed ends' x (None: unseen)"),
        "aisle": PortInformation(int, description="the nearest aisle: 0 the start aisle, counting to the right"),
    }
    WIRING = {"command": keys.MOTORS, "lines": keys.ROW_LINES, "turn": keys.TURN_MAP, "answers": keys.HELP_ANSWERS,
              "put_in": keys.POSE_PUT_IN, "pose": keys.POSE, "lattice": keys.POSE_LATTICE, "aisle": keys.POSE_AISLE}

    def __init__(
        self,
        name: str | None = None,
        pitch: float = 1.7,
        heading_gain: float = 1.0,
        lateral_gain: float = 0.4,
        along_gain: float = 0.3,
        end_reach: float = 1.5,
        min_points: int = 8,
        min_span: float = 0.3,
        settle: float = STALE_AFTER,
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name or "Localise")
        if settle < 0:
            raise ValueError("need settle >= 0")
        self.settle = settle
        self._answers = 0
        self._quiet_until = -math.inf
        self.localiser = Localiser(robot, pitch, heading_gain, lateral_gain, along_gain, end_reach, min_points, min_span)
        self.rest = MotorCommand(robot.command.neutral, robot.command.neutral)
        self.clock: Clock | None = None
        self._last: float | None = None
        self._scan: float | None = None
        self._turn: HeadlandMap | None = None

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        now = self.clock()
        bb = self.bb
        loc = self.localiser
        if self._last is not None:
            dt = now - self._last
            if 0.0 < dt < 1.0:
                try:
                    cmd = bb.command
                except KeyError:
                    cmd = self.rest
                loc.predict(dt, cmd)
        self._last = now
        try:
            found = bb.lines
        except KeyError:  # no finder ran yet
            found = None
        answers = self.read("answers", 0)
        if answers != self._answers:
            # The lines now are of the last scan before the answer (FitRows waits as long): where the rows ran.
            asked = self.read("put_in")  # the call answered named an aisle to be put in
            put_in = asked.aisle if asked is not None and asked.answers == self._answers else None
            self._answers = answers
            loc.moved(found.direction if found is not None and found.found else None, put_in)
            self._quiet_until = (found.time if found is not None else now) + self.settle
        fixed = found is not None and found.time != self._scan and found.time >= self._quiet_until - 1e-9
        if fixed:
            self._scan = found.time
            loc.fix(found)
            turn = self.read("turn")  # None before the first headland turn
            if turn is not None and turn is not self._turn and turn.found and turn.pitch is not None:
                self._turn = turn
                loc.learn_pitch(turn.pitch, turn=turn.started)
        bb.pose = loc.pose
        bb.aisle = aisle = loc.aisle
        if fixed or not loc.started:
            # What it learnt changes only at a fix; so does the message (formatting costs, every tick).
            bb.lattice = loc.lattice
            self.feedback_message = (f"x {loc.x:+.2f} y {loc.y:+.2f} h {math.degrees(loc.heading):+.1f} "
                                     f"aisle {aisle} pitch {loc.pitch:.2f}")
        return Status.SUCCESS
