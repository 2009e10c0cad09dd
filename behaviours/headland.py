"""Leaves for an opt-in headland turn: table windows, line following, a fixed arc, a phase timer.

The original follows a row with GoalHandler, whose feelers are window means
of the LIDAR table; at a bed end one side-front window runs off a LIDAR
part-turn before the other and the mean jumps (README "What the original
algorithm does"). These leaves test the table through window *medians* (one
no-return sample cannot move a median) and steer on plant lines found in
the whole table (the one line finder), which are still seen behind the robot past a bed end and
ahead of it when it comes back in. ``trees/mission_headland.yaml`` puts them
together.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.core.freshness import register_windows, window
from rowpilot.core.io import Clock
from rowpilot.core.values import Goals
from rowpilot.estimation.plantlines import aisle, find_lines
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel
from rowpilot.estimation.scan import table_points, window_median
from rowpilot.estimation.steering import HEADING_GAIN, LATERAL_GAIN, steer_rate


def _check_angles(angles: list[int], spread: int) -> None:
    if not angles or not all(0 <= a < 360 for a in angles):
        raise ValueError("angles must be one or more angles in 0..359")
    if not 0 <= spread < 90:
        raise ValueError("spread must be in 0..89")


class TableBeyond(Leaf):
    """Test whether table windows see nothing nearer than ``beyond``.

    Each angle in ``angles`` names a window ``angle ± spread`` of the
    360-entry table; its median is compared with ``beyond``. With
    ``require: all`` every window must be beyond (both side windows past a
    bed end: the row ends ahead), with ``any`` one is enough (one side
    feeler has run off the plant line).

    The windows are registered at setup in ``windows``, so LidarIn judges
    their freshness before any module runs (``freshness.py``): this leaf never
    sees a stale window while the LIDAR is not stale.

    Reads: ``table``. Writes: ``windows`` (at setup). Returns: SUCCESS if the
    windows are beyond, else FAILURE.

    Args:
        angles: window centres, degrees CCW from ahead.
        spread: half-width of each window, degrees.
        beyond: mm; a window whose median is greater sees no plant line.
        require: ``all`` windows or ``any`` window beyond.
    """

    INPUT_PORTS = {"table": PortInformation(object, description="the LIDAR table: mm per whole degree, CCW")}
    OUTPUT_PORTS = {"windows": PortInformation(tuple, description="table windows LidarIn judges")}
    WIRING = {"table": keys.LIDAR_TABLE, "windows": keys.LIDAR_WINDOWS}

    def __init__(
        self,
        name: str | None = None,
        angles: list[int] = [25, 335],
        spread: int = 5,
        beyond: int = 2000,
        require: Literal["all", "any"] = "all",
    ) -> None:
        super().__init__(name or f"{require} of {angles} beyond {beyond}?")
        _check_angles(angles, spread)
        self.angles = list(angles)
        self.spread = spread
        self.beyond = beyond
        self.combine = all if require == "all" else any

    def setup(self, **kwargs: Any) -> None:
        register_windows(self.bb, [window(a, self.spread) for a in self.angles])

    def update(self) -> Status:
        table = self.bb.table
        medians = [window_median(table, a, self.spread) for a in self.angles]
        self.feedback_message = f"medians {medians}"
        return Status.SUCCESS if self.combine(m > self.beyond for m in medians) else Status.FAILURE


class FollowLines(Leaf):
    """Hold the middle between the two plant lines, found in the whole LIDAR table by the one line finder.

    Every table angle's return is a point (no clock needed: nothing is
    de-skewed), and ``estimation/plantlines.py`` finds the lines in them,
    tracking their direction tick to tick. With ``h`` the rows' direction in
    the robot frame and ``e`` the offset of the aisle's middle (positive: to
    the robot's left), the turn rate asked is ``lateral_gain * e +
    heading_gain * h`` rad/s, as the turning goal that asks it of the robot
    model, clipped to -1..1. With one line seen, the middle is
    ``half_width`` from it; with none the turning goal is 0. Unlike the
    feeler windows this sees the lines behind the robot too, so it steers
    past a bed end.

    Reads: ``table``. Writes: ``goals``. Returns: SUCCESS.

    Args:
        forward: the forward goal, 0..1.
        half_width: m from a plant line to the aisle's middle.
        near: m; points nearer the robot's axis are not plant-line points.
        far: m; points farther across are another bed's lines.
        min_points: points a line needs to be steered on.
        min_span: m a line must span along to be steered on.
        lateral_gain: rad/s of turn per m of offset (5.6 and 2.0: critically
            damped at 1 rad/s for the original's 0.175 m/s cruise, wn^2/v and 2 wn).
        heading_gain: rad/s of turn per rad of heading error.
    """

    INPUT_PORTS = {"table": PortInformation(object, description="the LIDAR table: mm per whole degree, CCW")}
    OUTPUT_PORTS = {"goals": PortInformation(Goals, description="the goals it asks: turning -1..1, forward 0..1")}
    WIRING = {"table": keys.LIDAR_TABLE, "goals": keys.GOALS}

    def __init__(
        self,
        name: str | None = None,
        forward: float = 1.0,
        half_width: float = 0.45,
        near: float = 0.2,
        far: float = 0.8,
        min_points: int = 8,
        min_span: float = 0.3,
        lateral_gain: float = LATERAL_GAIN,
        heading_gain: float = HEADING_GAIN,
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name or "Follow lines")
        if not 0.0 <= forward <= 1.0:
            raise ValueError("forward must be in 0..1")
        if not 0.0 <= near < far or min_points < 2 or min_span < 0:
            raise ValueError("need 0 <= near < far, min_points >= 2, min_span >= 0")
        self.forward = float(forward)
        self.half_width, self.near, self.far = half_width, near, far
        self.min_points, self.min_span = min_points, min_span
        self.lateral_gain, self.heading_gain = lateral_gain, heading_gain
        self.robot = robot
        self._prior = 0.0

    def update(self) -> Status:
        table = np.asarray(self.bb.table)
        points = table_points(table, _NO_STAMPS, None, max_range=self.robot.lidar.max_range_mm, min_range=0)
        found = find_lines(points, self._prior, math.radians(24.0), reach=self.robot.lidar.range + 1.0)
        if found.found:
            self._prior = found.direction
        fit = aisle(found, points, 2 * self.half_width, self.near, self.far, self.min_points, self.min_span)
        turning = 0.0
        middle = fit.middle()
        if middle is not None:
            turning = self.robot.turning_for(steer_rate(fit, self.lateral_gain, self.heading_gain))
            self.feedback_message = f"middle {middle:+.3f} m, heading {math.degrees(fit.heading):+.1f} deg"
        else:
            self.feedback_message = "no line seen"
        self.bb.goals = Goals(turning, self.forward)
        return Status.SUCCESS


_NO_STAMPS = np.zeros(360)


class ArcGoals(Leaf):
    """Drive a fixed arc towards the next turn: ``Goals(-next_turn * turning, forward)``.

    next_turn +1 (right) gives a negative (rightward) turning goal. With the
    original motor mapping (MotorsOut defaults) turning 0.165 at forward 1
    is an arc of about 0.85 m radius, half the default field's aisle pitch.

    Reads: ``next_turn``. Writes: ``goals``. Returns: SUCCESS.

    Args:
        turning: the turning goal's magnitude, 0..1.
        forward: the forward goal, 0..1.
    """

    INPUT_PORTS = {"next_turn": PortInformation(int, description="the turn at the next row end: +1 right, -1 left")}
    OUTPUT_PORTS = {"goals": PortInformation(Goals, description="the goals it asks: turning -1..1 (positive left), forward 0..1")}
    WIRING = {"next_turn": keys.NEXT_TURN, "goals": keys.GOALS}

    def __init__(self, name: str | None = None, turning: float = 0.165, forward: float = 1.0) -> None:
        super().__init__(name or "Arc to next turn")
        if not 0.0 <= turning <= 1.0 or not 0.0 <= forward <= 1.0:
            raise ValueError("turning and forward must be in 0..1")
        self.turning, self.forward = float(turning), float(forward)

    def update(self) -> Status:
        self.bb.goals = Goals(-self.bb.next_turn * self.turning, self.forward)
        return Status.SUCCESS


class PhaseTimer(Leaf):
    """Time spent in a phase, by the bound clock: SUCCESS once it reaches ``seconds``.

    Each tick adds the clock time since this leaf's previous tick to
    ``elapsed``, unless that gap exceeds ``max_gap`` (the phase was not
    running, e.g. Idle held the robot), so time while another module ran
    does not count. A tree resets ``elapsed`` to 0.0 when it enters the phase.

    Reads: ``elapsed``, the clock bound as ``clock``. Writes: ``elapsed``.
    Returns: SUCCESS when ``elapsed >= seconds``, else FAILURE.

    Args:
        seconds: the phase's length, s.
        max_gap: s; a longer gap between two ticks of this leaf is not counted.
    """

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS = {"elapsed": PortInformation(float, description="s spent in the phase so far (the tree resets it)")}
    WIRING = {"elapsed": keys.HEADLAND_ELAPSED}

    def __init__(self, name: str | None = None, seconds: float = 1.0, max_gap: float = 0.1) -> None:
        super().__init__(name or f"{seconds} s?")
        if seconds < 0 or max_gap <= 0:
            raise ValueError("seconds must be >= 0 and max_gap > 0")
        self.seconds = seconds
        self.max_gap = max_gap
        self.clock: Clock | None = None
        self._last: float | None = None

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        now = self.clock()
        elapsed = float(self.bb.elapsed)
        if self._last is not None and 0.0 <= now - self._last <= self.max_gap:
            elapsed += now - self._last
        self._last = now
        self.bb.elapsed = elapsed
        self.feedback_message = f"{elapsed:.2f} of {self.seconds} s"
        return Status.SUCCESS if elapsed >= self.seconds else Status.FAILURE
