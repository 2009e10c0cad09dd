"""Row following on the plant lines: find them once per scan, steer on the aisle's, tell a row end from a gap.

``FitRows`` runs rowpilot's one plant-line finder (``estimation/plantlines.py``)
on the fresh scan points (scan.py) once per scan and writes what it found
for every leaf that needs lines: all the lines (``/rows/lines``, the
localiser and the headland turn read them) and the aisle the robot is in,
the nearest line either side (``/rows/fit``, the row follower's).

A gap is not a row end: a line is every point in line with it, on both
sides of a gap, and with one side missing the aisle's middle comes from the
other line and the aisle width measured so far. A row end is not missed:
both lines end (their farthest points are behind the robot) and nothing is
seen in the side bands ahead, where a gap's far side would be (the LIDAR
reaches 3 m; gaps of up to 2.5 m are seen across).
"""

from __future__ import annotations

import math

import numpy as np

from rowpilot.core import keys
from rowpilot.core.freshness import STALE_AFTER
from rowpilot.behaviours.base import FAILURE, SUCCESS, Leaf, PortInformation, Status
from rowpilot.core.values import Goals
from rowpilot.estimation.headland import MAX_AISLE, MIN_AISLE
from rowpilot.estimation.localiser import Pose
from rowpilot.estimation.plantlines import NO_AISLE, NO_LINES, AisleFit, PlantLines, aisle, find_lines
from rowpilot.estimation.recovery import Sidestep
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel
from rowpilot.estimation.steering import LATERAL_GAIN, HEADING_GAIN, steer_rate

__all__ = ["FitRows", "FollowRow", "RowEnded", "BetweenLines", "AisleFit", "NO_AISLE", "steer_rate"]


class FitRows(Leaf):
    """Find the plant lines in the scan points, once per scan: all of them, and the aisle's either side.

    The finder searches the rows' direction ``search`` degrees either side of
    where it was last scan, turned back by the turn the goals asked since
    (``RobotModel.motion``); with no line found it searches twice as wide,
    up to ``max_search``. The aisle is the nearest line either side
    ``near..far`` m across (wide enough for aisles 0.6-1.5 m, short of the
    next bed's far line). It keeps a running measure of the aisle width
    (``left - right`` of the fits that see both lines, averaged with weight
    ``width_gain``), so one line plus the measured width still gives the
    aisle's middle.

    A call for help answered (``answers`` changed) may follow a move by hand,
    which the tracked direction does not follow: the first scan wholly made
    after it (``settle`` s on) is searched round the tracked direction and
    round the robot's heading (where an operator puts a robot back in its
    aisle, as at the start); the search round the heading wins where it finds
    more line points and an aisle round the robot, a line either side.

    Reads: ``points``, ``time``, ``goals``, ``answers``. Writes: ``lines`` (PlantLines),
    ``fit`` (AisleFit). Returns: SUCCESS.

    Args:
        near: m; nearer the robot's axis no line is the aisle's.
        far: m; farther across the lines are another bed's.
        reach: m ahead beyond which points in the side bands say the row goes on.
        min_points: points an aisle line needs to be steered on.
        tolerance: m; points farther from a line are not its.
        width: m, the aisle width assumed until both lines have been seen.
        width_gain: weight of each new width measurement in the running mean.
        search: degrees searched either side of the tracked direction of the rows.
        max_search: degrees searched either side once the lines are lost.
        settle: s after an answer before a scan holds no point from before a move (the LIDAR freshness window).
    """

    INPUT_PORTS = {
        "points": PortInformation(np.ndarray, description="the scan points, robot frame, m (ScanPoints')"),
        "time": PortInformation(float, description="clock time of the points, s: a new value is a new scan"),
        "goals": PortInformation(Goals, description="the goals of the last tick: the turn since the last scan"),
        "answers": PortInformation(int, description="calls for help answered since the start (the robot may have been moved)"),
    }
    OUTPUT_PORTS = {
        "lines": PortInformation(PlantLines, description="every plant line of the scan and their direction"),
        "fit": PortInformation(AisleFit, description="the aisle's plant line either side of the robot, m"),
    }
    WIRING = {"points": keys.SCAN_POINTS, "time": keys.SCAN_TIME, "goals": keys.GOALS, "answers": keys.HELP_ANSWERS,
              "lines": keys.ROW_LINES, "fit": keys.ROW_FIT}

    def __init__(
        self,
        name: str | None = None,
        near: float = 0.2,
        far: float = 0.8,
        reach: float = 1.5,
        min_points: int = 6,
        tolerance: float = 0.05,
        width: float = 0.9,
        width_gain: float = 0.05,
        search: float = 6.0,
        max_search: float = 24.0,
        settle: float = STALE_AFTER,
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name or "Fit rows")
        if settle < 0:
            raise ValueError("need settle >= 0")
        self.settle = settle
        if not 0 <= near < far or reach <= 0 or min_points < 2 or tolerance <= 0 or not 0 < width_gain <= 1:
            raise ValueError("need 0 <= near < far, reach > 0, min_points >= 2, tolerance > 0, 0 < width_gain <= 1")
        if not 0 < search <= max_search <= 45:
            raise ValueError("need 0 < search <= max_search <= 45 degrees")
        self.near, self.far, self.reach = near, far, reach
        self.min_points, self.tolerance = min_points, tolerance
        self.width0, self.width_gain = width, width_gain
        self.search, self.max_search = math.radians(search), math.radians(max_search)
        self.robot = robot
        self.across = robot.lidar.range + 1.0  # m the histogram reaches across: every point of the scan

    def setup(self, **kwargs: object) -> None:
        self.width = self.width0
        self._measured = False
        self._time: float | None = None
        self._prior = 0.0  # the rows' direction in the robot frame: along the robot at the start
        self._searching = self.max_search
        self._answers = 0
        self._recheck: float | None = None  # after an answer: the scan time from which to search along the robot too
        self.bb.lines = NO_LINES
        self.bb.fit = NO_AISLE._replace(width=self.width)

    def update(self) -> Status:
        bb = self.bb
        t = bb.time
        answers = self.read("answers", 0)
        if answers != self._answers:  # from the scan time Answered reads on the same tick
            self._answers, self._recheck = answers, t + self.settle
        if t == self._time:
            return SUCCESS
        if self._time is not None and t > self._time:
            try:
                rate = self.robot.motion(bb.goals)[1]
            except KeyError:  # no goals yet
                rate = 0.0
            self._prior = math.remainder(self._prior - rate * (t - self._time), math.pi)
        self._time = t
        points = bb.points
        found = find_lines(points, self._prior, self._searching, math.radians(2.0), t,
                           tolerance=self.tolerance, reach=self.across)
        if self._recheck is not None and t >= self._recheck - 1e-9:
            self._recheck = None
            along = find_lines(points, 0.0, self.max_search, math.radians(2.0), t, tolerance=self.tolerance,
                               reach=self.across)
            # Along the robot only where that shows an aisle round it, a line either side (where an
            # operator puts a robot back): in a headland, the bed ends in a row along the lane are
            # a "line" along the robot too, and taken for the rows they turned the heading by 90
            # degrees after an obstacle was taken away (issue 20: real field 40 then drove off the field).
            if sum(ln.n for ln in along.lines) > sum(ln.n for ln in found.lines):
                round_robot = aisle(along, points, self.width, self.near, self.far, self.min_points, reach=self.reach)
                if round_robot.left is not None and round_robot.right is not None:
                    found = along
        if found.found:
            self._prior, self._searching = found.direction, self.search
        else:
            self._searching = min(self.max_search, 2 * self._searching)
        fit = aisle(found, points, self.width, self.near, self.far, self.min_points, reach=self.reach)
        if fit.left is not None and fit.right is not None:
            w = fit.left - fit.right
            if not self._measured:
                self.width, self._measured = w, True
            else:
                self.width += self.width_gain * (w - self.width)
            fit = fit._replace(width=self.width)
        bb.lines = found
        bb.fit = fit
        m = fit.middle()
        self.feedback_message = "no line" if m is None else f"middle {m:+.3f} m, heading {math.degrees(fit.heading):+.1f} deg"
        return SUCCESS


class FollowRow(Leaf):
    """Drive along the aisle, steering on the fitted plant lines (closed loop on offset and heading).

    The turn rate asked is ``lateral_gain * middle + heading_gain * heading``
    (``middle``: where the aisle's middle is, m to the left; ``heading``: the
    rows' direction in the robot frame), as the turning goal that asks it of
    the robot model, clipped to ±``max_turning``. With no line seen it
    stops: it never drives blind (RowEnded then ends the row). Once every
    line ends behind the robot (the run-out past a bed end) it drives
    straight on.

    A sidestep the recovery planned (``sidestep``: squeezing past canopy or
    a crate beside the path, ``SqueezePast``) holds the robot that far off
    the middle while the pose is in its aisle, going its way, short of its
    end.

    Reads: ``fit``, ``sidestep``, ``pose``, ``aisle``. Writes: ``goals``. Returns: SUCCESS.

    Args:
        forward: the forward goal, 0..1.
        lateral_gain: rad/s per m of offset (5.6 and 2.0: critically damped
            at 1 rad/s for the 0.175 m/s cruise, wn^2/v and 2 wn).
        heading_gain: rad/s per rad of heading error.
        max_turning: the largest turning goal it asks.
    """

    INPUT_PORTS = {"fit": PortInformation(AisleFit, description="the aisle's plant lines (FitRows')"),
                   "sidestep": PortInformation(Sidestep, description="where to hold the robot off the middle to pass "
                                               "something beside the path (SqueezePast's), or None"),
                   "pose": PortInformation(Pose, description="the pose estimate: x m along the rows, heading rad"),
                   "aisle": PortInformation(int, description="the aisle the pose is in")}
    OUTPUT_PORTS = {"goals": PortInformation(Goals, description="the goals it asks: turning -1..1, forward 0..1")}
    WIRING = {"fit": keys.ROW_FIT, "sidestep": keys.SIDESTEP, "pose": keys.POSE, "aisle": keys.POSE_AISLE,
              "goals": keys.GOALS}

    def __init__(
        self,
        name: str | None = None,
        forward: float = 1.0,
        lateral_gain: float = LATERAL_GAIN,
        heading_gain: float = HEADING_GAIN,
        max_turning: float = 0.5,
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name or "Follow row")
        if not 0.0 <= forward <= 1.0 or not 0 < max_turning <= 1:
            raise ValueError("need forward in 0..1, max_turning in (0, 1]")
        self.forward = float(forward)
        self.lateral_gain, self.heading_gain = lateral_gain, heading_gain
        self.rate_per_turning, self.max_turning = robot.rate_per_turning, max_turning
        self._fit: AisleFit | None = None
        self._held = 0.0  # the sidestep's bias the goals were steered with

    def update(self) -> Status:
        bb = self.bb
        fit = bb.fit
        bias = self._bias()
        if fit is not self._fit or bias != self._held:  # a new fit (once a scan): the goals it asks, kept till the next
            self._fit, self._held = fit, bias
            self._goals, self._message = self._steer(fit, bias)
        bb.goals = self._goals
        self.feedback_message = self._message  # every path says what it did: no message outlives its tick
        return SUCCESS

    def setup(self, **kwargs: object) -> None:
        self._fit: AisleFit | None = None
        self._held = 0.0

    def _bias(self) -> float:
        """The sidestep's bias while it holds (this aisle, this way along it, short of its end), else 0."""
        step = self.read("sidestep", None)
        if step is None:
            return 0.0
        pose = self.read("pose", None)
        return 0.0 if pose is None else step.bias_at(pose.x, pose.heading, self.read("aisle", None))

    def _steer(self, fit: AisleFit, bias: float = 0.0) -> tuple[Goals, str]:
        if fit.middle() is None:  # no plant line: never drive blind
            return Goals(0.0, 0.0), "no plant line: stopped"
        ends = [e for e in (fit.left_end, fit.right_end) if e is not None]
        if max(ends, default=1.0) < 0.0:
            # Past the line ends: what is left beside is a stub (or an object in line with one);
            # drive straight out rather than steer on it.
            return Goals(0.0, self.forward), "past the line ends: straight out"
        rate = steer_rate(fit, self.lateral_gain, self.heading_gain, bias)
        turning = max(-self.max_turning, min(self.max_turning, rate / self.rate_per_turning))
        if bias:
            return Goals(turning, self.forward), f"on the plant lines, {abs(bias):.2f} m {'left' if bias > 0 else 'right'} of the middle to pass"
        return Goals(turning, self.forward), "on the plant lines"


class RowEnded(Leaf):
    """Test whether the row has ended behind the robot: both plant lines end ``out`` m behind, nothing ahead.

    A line's end is its farthest fitted point ahead. The row has ended when
    every line seen ends more than ``out`` m behind the robot's reference
    point and fewer than ``min_ahead`` points lie in the side bands ahead
    (where the plant lines would go on after a gap); so has it when no line
    is seen at all and none ahead, once this row had shown one. An obstacle in the path
    (``blocked``) ends the run-out early, once the lines end ``min_out`` m behind.

    Reads: ``fit``, ``blocked``. Returns: SUCCESS when the row has ended, else FAILURE.

    Args:
        out: m past the line ends to drive before turning.
        min_out: m past the line ends that is enough when an obstacle stops the run-out.
        min_ahead: band points ahead that mean the row goes on.
    """

    INPUT_PORTS = {"fit": PortInformation(AisleFit, description="the aisle's plant lines (FitRows')"),
                   "blocked": PortInformation(bool, description="ObstacleStop stopped the motion asked (last tick)")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"fit": keys.ROW_FIT, "blocked": keys.OBSTACLE_BLOCKED}

    def __init__(self, name: str | None = None, out: float = 0.5, min_out: float = 0.35, min_ahead: int = 4) -> None:
        super().__init__(name or "Row ended?")
        if not 0 <= min_out <= out or min_ahead < 1:
            raise ValueError("need 0 <= min_out <= out and min_ahead >= 1")
        self.out, self.min_out, self.min_ahead = out, min_out, min_ahead
        self._seen = False  # a plant line was seen since the last row end

    def update(self) -> Status:
        fit = self.bb.fit
        ends = [e for e in (fit.left_end, fit.right_end) if e is not None]
        if fit.ahead >= self.min_ahead:
            self.feedback_message = f"{fit.ahead} points ahead"
            return FAILURE
        if not ends:
            # No line left to follow and none ahead: past the row's end, if this row showed one
            # (not before the first scan, not where no row was ever seen).
            self.feedback_message = "no line"
            if self._seen:
                self._seen = False
                return SUCCESS
            return FAILURE
        self._seen = True
        try:
            blocked = bool(self.bb.blocked)
        except KeyError:
            blocked = False
        out = self.min_out if blocked else self.out
        last = max(ends)
        self.feedback_message = f"lines end {last:+.2f} m"
        if last < -out:
            self._seen = False
            return SUCCESS
        return FAILURE


class BetweenLines(Leaf):
    """Test whether the robot stands in an aisle, by the scan alone, facing along it: a plant line either side, running on ahead.

    What the scan alone says (no estimate kept across ticks: after the
    operator moved the robot, nothing else is to be trusted): both lines of
    the row fit seen, an aisle's width apart (``min_aisle`` to
    ``max_aisle``), along the robot's heading within ``max_heading``, and
    each running on at least ``ahead`` m in front of the robot. A robot in
    the headland sees no line beside it or lines across it; one at an
    aisle's mouth facing out sees them end behind it.

    Reads: ``fit``. Returns: SUCCESS in an aisle, else FAILURE (the feedback
    message says what the scan shows).

    Args:
        ahead: m both lines must run on ahead of the robot.
        max_heading: degrees between the rows and the robot's heading.
        min_aisle: m; lines closer than this are no aisle.
        max_aisle: m; nor are lines farther apart than this.
    """

    INPUT_PORTS = {"fit": PortInformation(AisleFit, description="the aisle's plant lines (FitRows')")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"fit": keys.ROW_FIT}

    def __init__(self, name: str | None = None, ahead: float = 0.3, max_heading: float = 15.0,
                 min_aisle: float = MIN_AISLE, max_aisle: float = MAX_AISLE) -> None:
        super().__init__(name or "Between two plant lines?")
        if ahead < 0 or not 0 < max_heading < 90 or not 0 < min_aisle < max_aisle:
            raise ValueError("need ahead >= 0, 0 < max_heading < 90 and 0 < min_aisle < max_aisle")
        self.ahead, self.max_heading = ahead, math.radians(max_heading)
        self.min_aisle, self.max_aisle = min_aisle, max_aisle

    def update(self) -> Status:
        fit = self.read("fit", NO_AISLE)
        if fit.left is None or fit.right is None:
            self.feedback_message = "not a line either side"
            return FAILURE
        width = fit.left - fit.right
        if not self.min_aisle <= width <= self.max_aisle:
            self.feedback_message = f"lines {width:.2f} m apart: no aisle"
            return FAILURE
        if abs(fit.heading) > self.max_heading:
            self.feedback_message = f"the lines {math.degrees(fit.heading):+.0f} deg off the heading"
            return FAILURE
        ends = [e for e in (fit.left_end, fit.right_end) if e is not None]
        if len(ends) < 2 or min(ends) < self.ahead:
            self.feedback_message = "the lines end before the robot's front: not in an aisle"
            return FAILURE
        self.feedback_message = f"in an aisle {width:.2f} m wide"
        return SUCCESS
