"""A closed-loop headland turn: out of one aisle, along the bed ends, into the next, steered by the scan.

No timed arc: the turn keeps a pose in a *headland frame* fixed to the
field, and corrects it from what the LIDAR sees every scan. The frame's
``s`` axis runs along the rows in the direction the robot was driving
(0 at the bed ends, positive into the headland), ``c`` across them (0 on
the middle of the aisle just left, positive to the left) and ``psi`` is the
robot's heading in it (0 along +s, positive to the left).

- **Prediction** by the goals asked (dead reckoning), tick by tick.
- **Correction** by the plant lines: the scan points are put in the frame
  with the predicted pose; the points on the bed side (``s`` below a few cm)
  fall on the plant lines, which are parallel to ``s``. A histogram of their
  ``c`` finds each line; the lines' common slope is the heading error, the
  line ends (their largest ``s``) the error along ``s``, and the lines'
  offsets from the map made at the row end the error across. Slip, skid and
  acceleration limits change how far a goal drives, not what the lines are,
  so they are corrected away.
- **The map**: the lines' across positions, measured (and extended as the
  robot sees farther). The next aisle is the corridor between the second
  and third line beyond the current aisle on the turn side (the first is
  the current aisle's own line, the second the bed's far edge): its middle
  is the target, so the aisle pitch is measured, not assumed. No third
  line where one would be seen: this was the last aisle (the field's end).

Phases (``/turn/phase``): START (make the frame and map), PIVOT_OUT (turn
on the spot to face along the headland), CROSS (drive along the bed ends
``lane`` m off them to the next aisle's middle, passing an obstacle on the
open side when the headland has room), PIVOT_IN (face the next aisle),
ENTER (drive in until the robot is inside it), DONE; END is the field's end.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.core.io import Clock
from rowpilot.behaviours.pose import median  # float(np.median(...)) of a short list, the same value
from rowpilot.behaviours.rows import RowFit, steer_rate
from rowpilot.core.values import Goals
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel


# Steering into an aisle, as FollowRow's defaults steer along one (rad/s per m off its middle, per rad).
_LATERAL_GAIN, _HEADING_GAIN = 5.6, 2.0


_SMOOTH = np.array([1.0, 2.0, 3.0, 2.0, 1.0])


def _mean(values: np.ndarray) -> float:
    """``float(values.mean())``: numpy's own sum over the count, without ``mean``'s ~2 us of Python a call."""
    return float(np.add.reduce(values) / values.size)


def find_lines(c: np.ndarray, bin_width: float = 0.03, min_count: int = 5, min_gap: float = 0.25) -> list[float]:
    """Across positions of plant lines: peaks of the histogram of the points' ``c``, at least ``min_gap`` apart."""
    if c.size < min_count:
        return []
    lo = float(c.min()) - 3 * bin_width  # three empty bins each side: no peak at an edge
    idx = ((c - lo) / bin_width).astype(np.int64)
    counts = np.bincount(idx, minlength=int(idx.max()) + 4).astype(float)
    smooth = np.convolve(counts, _SMOOTH, "same")
    # Each bin against its neighbours, wrapping round as np.roll(smooth, 1) and (smooth, -1) do
    # (np.roll's Python costs ~4 us a call; these are the same arrays).
    before = np.concatenate((smooth[-1:], smooth[:-1]))
    after = np.concatenate((smooth[1:], smooth[:1]))
    peak = (smooth >= before) & (smooth > after)
    order = np.flatnonzero(peak & (smooth >= 3 * min_count))
    order = order[np.argsort(-smooth[order])].tolist()  # Python ints: the same centres, without numpy scalars
    lines: list[float] = []
    for i in order:
        centre = lo + (i + 0.5) * bin_width
        if all(abs(centre - other) >= min_gap for other in lines):
            lines.append(centre)
    if not lines:
        return []
    centres = sorted(lines)
    # Every centre's points in one broadcast: the same differences as one centre at a time, in fewer calls.
    near_all = np.abs(c - np.array(centres)[:, None]) <= 0.08
    out = []
    for near in near_all:
        sel = c[near]
        if sel.size >= min_count:
            out.append(_mean(sel))
    return out


class HeadlandTurn(Leaf):
    """Turn from the aisle just ended into the next one, closed loop on the plant lines (module docstring).

    Runs while ``phase`` is not DONE or END; the tree sets ``phase`` to
    START at a row end. The frame is made from the row fit at START (the
    lines are then behind the robot). ``next_turn`` (+1 right, -1 left, as
    the original's) picks the side. With ``aisles`` > 0 the turn after that
    many aisles (``aisles_done``) is the field's end.

    Reads: ``points``, ``time``, ``fit``, ``goals`` (what was asked last
    tick, for the prediction), ``next_turn``, ``aisles``, ``aisles_done``,
    ``headland``, ``ahead`` and ``blocked`` (ObstacleStop's), the clock bound as
    ``clock``. Writes: ``goals``, ``phase``, ``pose`` (s, c, psi).
    Returns: RUNNING while turning, SUCCESS once inside the next aisle,
    FAILURE at the field's end (no next aisle).

    Args:
        lane: m from the bed ends the robot drives along the headland (its middle).
        min_lane: m; the nearest lane a detour may take (footprint half width + clearance).
        clearance: m kept between the footprint and an obstacle it passes.
        cruise: the forward goal along the headland and into the aisle, 0..1.
        pivot_rate: rad/s, the fastest pivot asked.
        min_pivot_rate: rad/s, the slowest (below it one tread stays in the controller's deadband).
        heading_tolerance: rad; a pivot is done within it.
        across_tolerance: m; the crossing is done within it of the target.
        enter_depth: m inside the bed ends the robot's middle must reach.
        min_aisle: m; a corridor narrower than this is no aisle.
        max_aisle: m; nor is one wider than this (a bed and an aisle together, a line not seen between).
        sight: m within which a plant line is surely seen (the LIDAR reaches 3 m).
        end_votes: scans in a row that must miss the next aisle before it is the field's end.
    """

    INPUT_PORTS = {
        "points": PortInformation(np.ndarray),
        "time": PortInformation(float),
        "fit": PortInformation(RowFit),
        "next_turn": PortInformation(int),
        "aisles": PortInformation(int),
        "aisles_done": PortInformation(int),
        "headland": PortInformation(float),
        "ahead": PortInformation(float),
        "blocked": PortInformation(bool),
    }
    OUTPUT_PORTS = {"goals": PortInformation(Goals), "phase": PortInformation(str), "pose": PortInformation(tuple)}
    WIRING = {
        "points": keys.SCAN_POINTS,
        "time": keys.SCAN_TIME,
        "fit": keys.ROW_FIT,
        "next_turn": keys.NEXT_TURN,
        "aisles": keys.FIELD_AISLES,
        "aisles_done": keys.AISLES_DONE,
        "headland": keys.FIELD_HEADLAND,
        "ahead": keys.OBSTACLE_AHEAD,
        "blocked": keys.OBSTACLE_BLOCKED,
        "goals": keys.GOALS,
        "phase": keys.TURN_PHASE,
        "pose": keys.TURN_POSE,
    }

    def __init__(
        self,
        name: str | None = None,
        lane: float = 0.5,
        min_lane: float = 0.4,
        clearance: float = 0.15,
        cruise: float = 0.8,
        pivot_rate: float = 0.45,
        min_pivot_rate: float = 0.25,
        heading_tolerance: float = 0.03,
        across_tolerance: float = 0.01,
        enter_depth: float = 0.1,
        min_aisle: float = 0.6,
        max_aisle: float = 1.5,
        sight: float = 2.6,
        end_votes: int = 20,
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name or "Headland turn")
        if not 0 < min_lane <= lane or not 0 < cruise <= 1 or not 0 < min_pivot_rate <= pivot_rate:
            raise ValueError("need 0 < min_lane <= lane, cruise in (0, 1], 0 < min_pivot_rate <= pivot_rate")
        self.lane, self.min_lane, self.clearance = lane, min_lane, clearance
        self.cruise = cruise
        self.pivot_rate, self.min_pivot_rate = pivot_rate, min_pivot_rate
        self.heading_tolerance, self.across_tolerance = heading_tolerance, across_tolerance
        self.enter_depth, self.min_aisle, self.half_width = enter_depth, min_aisle, robot.half_width
        self.max_aisle = max_aisle
        self.speed_per_forward, self.rate_per_turning = robot.speed_per_forward, robot.rate_per_turning
        self.sight, self.end_votes = sight, end_votes
        self.clock: Clock | None = None
        self._reset()

    def _reset(self) -> None:
        self.s = self.c = self.psi = 0.0
        self.side = -1  # +1: the next aisle is to the left (c > 0)
        self.map: list[float] = []
        self.width = 0.9
        self.target: float | None = None
        self.target_lane = self.lane
        self._last_t: float | None = None
        self._scan_t: float | None = None
        self._end_votes = 0
        self._detour_until: float | None = None
        self._lane_t: float | None = None
        self._enter_mode = "drive"  # ENTER: drive in, face the aisle on the spot, or back off (see _enter)
        self._faced = False  # ENTER: the last turn on the spot faced the aisle, and driving in was stopped after it

    def setup(self, **kwargs: Any) -> None:
        clock = kwargs.get("clock")
        if clock is None:
            raise RuntimeError(f"{self.name}: HeadlandTurn needs a clock bound as 'clock' (simulator and 'rowpilot run' bind one)")
        self.clock = clock

    # -- the frame ---------------------------------------------------------------
    def _start(self, fit: RowFit, next_turn: int) -> bool:
        """Make the frame from the row fit; False when the fit has no line."""
        self._reset()
        ends = [e for e in (fit.left_end, fit.right_end) if e is not None]
        middle = fit.middle()
        self.side = -1 if next_turn > 0 else 1
        self.width = fit.width
        if not ends or middle is None:
            # No line left beside (something in line with a plant line carried the run-out on):
            # start from the lane; the bed ends and plant lines correct the pose from the first scan.
            self.s = self.lane
            return True
        self.s = -max(ends)  # a gap can end one line early; the bed end is the farther end
        self.c = -middle
        self.psi = -fit.heading
        return True

    def _to_frame(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x, y = points
        cp, sp = math.cos(self.psi), math.sin(self.psi)
        return self.s + cp * x - sp * y, self.c + sp * x + cp * y

    def _correct(self, points: np.ndarray) -> None:
        """Correct the pose from the plant lines on the bed side; extend the map."""
        s, c = self._to_frame(points)
        bed = (s < 0.08) & (s > -2.5)
        sb, cb = s[bed], c[bed]
        lines = find_lines(cb)
        if not lines:
            return
        # Heading: the lines' common slope ds -> dc (they run along s).
        sxx = sxy = 0.0
        ends = []
        # Each line's points, all lines in one broadcast (the same differences as line by line).
        on_all = np.abs(cb - np.array(lines)[:, None]) <= 0.06
        for on in on_all:
            ls = sb[on]
            n = ls.size
            if n < 3:
                continue
            srt = np.sort(ls)  # its ends give np.ptp(ls) (the same max and min) and the second largest s
            if n >= 5 and srt[-1] - srt[0] > 0.3:
                lc = cb[on]
                # The means as ls.mean() computes them (numpy's sum over the count), without its Python.
                ds, dc = ls - np.add.reduce(ls) / n, lc - np.add.reduce(lc) / n
                sxx += float(ds @ ds)
                sxy += float(ds @ dc)
            ends.append(float(srt[-2]))
        if sxx > 0.05:
            dpsi = math.atan(sxy / sxx)
            self.psi -= dpsi
        # Along: the line ends lie at s = 0 (only ends near it: a line seen from afar may show no end).
        # The median over the lines seen: one line cut short by a gap, or an object in line
        # with one, is outvoted by the others.
        # Used only when three or more line ends agree: single plants with the last ones missing
        # end lines anywhere in the last metre, and that is no bed end to correct on.
        near_end = [e for e in ends if -0.8 < e < 0.8]
        if len(near_end) >= 3:
            med = median(near_end)
            if sum(abs(e - med) < 0.1 for e in near_end) >= 3:
                self.s -= 0.3 * med
        # Across: offsets from the map.
        if self.map:
            offsets = []
            for line in lines:
                nearest = min(self.map, key=lambda m: abs(m - line))
                if abs(nearest - line) < 0.2:
                    offsets.append(line - nearest)
            if offsets:
                self.c -= 0.5 * median(offsets)
        for line in lines:
            corrected = line  # close enough for a new entry; corrected next scan
            if all(abs(corrected - m) >= 0.3 for m in self.map):
                self.map.append(corrected)
        self.map.sort()

    def _plan(self, judge_end: bool) -> str | None:
        """Set the target from the map; 'end' when no next aisle is seen where one would be.

        The field's end is judged only along the headland (``judge_end``), where the heading is settled.
        """
        side = self.side
        own = 0.5 * self.width + 0.15  # the current aisle's own line on the turn side lies within this
        beyond = sorted((m for m in self.map if side * m > own), key=lambda m: side * m)
        # The next aisle is the first corridor beyond that is wide enough for one. A pair of lines
        # closer than an aisle is an object's two sides (a crate beside the aisle's mouth), not a
        # bed's edge and the next aisle's far line: skip past it rather than aim half a width
        # beyond its near side, into the crate.
        for near, far in zip(beyond, beyond[1:]):
            gap = abs(far - near)
            if gap < self.min_aisle:
                continue
            if gap <= self.max_aisle:
                self.target = 0.5 * (near + far)
                self._end_votes = 0
                return None
            break
        last = beyond[-1] if beyond else side * 0.5 * self.width
        # A next line would lie within 1.5 m beyond the last one seen; once that is in sight, it is missing.
        probe = last + side * 1.5
        if judge_end and math.hypot(self.s + 0.2, probe - self.c) < self.sight:
            self._end_votes += 1
            if self._end_votes >= self.end_votes:
                return "end"
        else:
            self._end_votes = 0
        # Provisional, until the next aisle's far line shows: half the measured width beyond the first line.
        self.target = beyond[0] + side * 0.5 * self.width if beyond else None
        return None

    # -- the tree's tick -----------------------------------------------------------
    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        bb = self.bb
        now = self.clock()
        phase = bb.phase
        if phase in ("DONE", "END"):
            return Status.SUCCESS if phase == "DONE" else Status.FAILURE
        if phase == "START":
            aisles = self._get("aisles", 0)
            if aisles > 0 and self._get("aisles_done", 0) >= aisles:
                return self._finish("END", "the last aisle (field/aisles)")
            if not self._start(bb.fit, bb.next_turn):
                bb.goals = Goals(0.0, 0.0)
                self.feedback_message = "no plant line to turn from"
                return Status.RUNNING
            self._last_t = now
            phase = "PIVOT_OUT"
        # Prediction from what was asked last tick.
        if self._last_t is not None:
            dt = min(max(now - self._last_t, 0.0), 0.2)
            g = self._get("goals", Goals(0.0, 0.0))
            v, w = g.forward * self.speed_per_forward, g.turning * self.rate_per_turning
            self.s += v * dt * math.cos(self.psi + 0.5 * w * dt)
            self.c += v * dt * math.sin(self.psi + 0.5 * w * dt)
            self.psi += w * dt
        self._last_t = now
        t = bb.time
        if t != self._scan_t:
            self._scan_t = t
            self._correct(bb.points)
            if self._plan(phase == "CROSS") == "end":
                return self._finish("END", "no next aisle beyond the bed")
        side = self.side
        goals = Goals(0.0, 0.0)
        if phase == "PIVOT_OUT":
            goals, done = self._pivot(side * math.pi / 2)
            if done:
                phase = "CROSS"
            elif self._get("blocked", False) and self._get("ahead", math.inf) > 0.45:
                # The pivot would touch something (plants missing to the bed end made the row end
                # early, a crate beside): creep on until there is room to turn.
                goals = Goals(0.0, 0.5)
        elif phase == "CROSS":
            goals, done = self._cross()
            if done:
                phase = "PIVOT_IN"
        elif phase == "PIVOT_IN":
            goals, done = self._pivot(side * math.pi)
            if done:
                phase = "ENTER"
        elif phase == "ENTER":
            goals, done = self._enter()
            if done:
                bb.phase = "DONE"
                bb.goals = goals
                bb.pose = (self.s, self.c, self.psi)
                return Status.SUCCESS
        bb.goals = goals
        bb.phase = phase
        bb.pose = (self.s, self.c, self.psi)
        self.feedback_message = (f"{phase}: s {self.s:+.2f} c {self.c:+.2f} psi {math.degrees(self.psi):+.0f} deg, "
                                 f"target {self.target if self.target is None else round(self.target, 2)}")
        return Status.RUNNING

    def _get(self, port: str, default: Any) -> Any:
        try:
            value = getattr(self.bb, port)
        except KeyError:
            return default
        return default if value is None else value

    def _finish(self, phase: str, why: str) -> Status:
        self.bb.phase = phase
        self.bb.goals = Goals(0.0, 0.0)
        self.feedback_message = why
        return Status.SUCCESS if phase == "DONE" else Status.FAILURE

    def _turning(self, rate: float) -> float:
        return max(-1.0, min(1.0, rate / self.rate_per_turning))

    def _pivot(self, heading: float) -> tuple[Goals, bool]:
        err = heading - self.psi
        if abs(err) <= self.heading_tolerance:
            return Goals(0.0, 0.0), True
        rate = max(self.min_pivot_rate, min(self.pivot_rate, 1.2 * abs(err)))
        return Goals(self._turning(math.copysign(rate, err)), 0.0), False

    def _cross(self) -> tuple[Goals, bool]:
        side = self.side
        if self.target is None:
            return Goals(0.0, 0.0), False
        togo = side * (self.target - self.c)
        if togo <= self.across_tolerance:
            return Goals(0.0, 0.0), True
        lane = self._lane()
        # Hold the lane: head towards the beds when beyond it, out into the headland when short of
        # it (up to straight out, to step past an obstacle).
        want = side * (math.pi / 2 + max(-math.pi / 2, min(0.5, 3.0 * (self.s - lane))))
        err = want - self.psi
        if abs(err) > 0.3:  # far off the heading wanted: turn on the spot first
            return self._pivot(want)[0], False
        forward = max(0.3, min(self.cruise, togo / 0.25 * self.cruise))
        return Goals(self._turning(1.5 * err), forward), False

    def _lane(self) -> float:
        """The lane along the headland: ``lane``, or one that passes an obstacle ahead when there is room.

        A detour lane is kept until the robot's middle is past the obstacle's
        far side (re-measured every scan while passing: its far side shows
        only once the robot is beside it).
        """
        side = self.side
        if self._detour_until is not None and side * self.c > self._detour_until:
            self._detour_until = None
            self.target_lane = self.lane
        ahead = self._get("ahead", math.inf)
        if (ahead > 1.0 and self._detour_until is None) or self._lane_t == self._scan_t:
            return self.target_lane
        self._lane_t = self._scan_t
        s, c = self._to_frame(self.bb.points)
        rel = side * (c - self.c)
        if self._detour_until is not None:
            # Passing: the obstacle is whatever stands in the usual lane's strip, beside or ahead.
            beside = (s > 0.1) & (rel > -0.6) & (rel < 1.6) & (np.abs(s - self.lane) < self.half_width + self.clearance)
            if beside.any():
                far = float((side * c[beside]).max())
                self._detour_until = max(self._detour_until, far + self.half_width + self.clearance)
            return self.target_lane
        blockers = (s > 0.1) & (rel > 0.0) & (rel < 1.6) & (np.abs(s - self.target_lane) < self.half_width + self.clearance)
        if not blockers.any():
            return self.target_lane
        lo, hi = float(s[blockers].min()), float(s[blockers].max())
        inner = lo - self.half_width - self.clearance
        outer = hi + self.half_width + self.clearance
        room = self._get("headland", 1.5) - self.half_width - 0.1
        if inner >= self.min_lane:
            self.target_lane = inner
        elif outer <= room:
            self.target_lane = outer
        else:
            return self.target_lane  # no room: ObstacleStop holds the robot until it is gone
        far = float((side * c[blockers]).max())
        self._detour_until = far + self.half_width + self.clearance
        return self.target_lane

    def _enter(self) -> tuple[Goals, bool]:
        """Drive into the next aisle: on its plant lines once the row fit sees them, else on the pose.

        At the aisle's mouth the row fit measures the aisle's middle and
        direction directly, where the pose (from a map of line positions made
        across the headland, biased by single plants' canopies) can be a
        dozen cm off. When ObstacleStop still stops the way in (``blocked``:
        a bed end in the path asked), it turns on the spot to face the
        aisle, then drives in again; when it already faces it, or the turn on
        the spot would touch, it backs out to the lane and tries again.
        """
        if self.target is None:
            return Goals(0.0, 0.0), False
        blocked = self._get("blocked", False)
        if self._enter_mode == "drive" and blocked:
            self._enter_mode = "back" if self._faced else "face"
            self._faced = False
        elif self._enter_mode == "face" and blocked:
            self._enter_mode = "back"
        elif self._enter_mode == "back" and (blocked or self.s >= self.lane):
            self._enter_mode = "face"
        if self._enter_mode == "back":
            return Goals(0.0, -0.5 * self.cruise), False
        fit = self._aisle_ahead()
        if self._enter_mode == "face":
            if fit is not None:
                want = self.psi + fit.heading + math.atan(fit.middle() or 0.0)  # a metre into the aisle, on its middle
            else:
                aim = math.atan2(self.target - self.c, -1.0)  # along -s, a metre into the aisle
                want = self.side * math.pi + math.remainder(aim - self.side * math.pi, 2 * math.pi)
            goals, done = self._pivot(want)
            if not done:
                return goals, False
            self._enter_mode, self._faced = "drive", True
        if fit is not None:
            rate = steer_rate(fit, _LATERAL_GAIN, _HEADING_GAIN)
        else:
            # The new pass runs along -s; its left is -c.
            y = self.c - self.target  # the target's offset to the robot's left in the new pass
            heading_err = self.psi - self.side * math.pi
            rate = _LATERAL_GAIN * y - _HEADING_GAIN * heading_err
        if self.s <= -self.enter_depth:
            return Goals(self._turning(rate), self.cruise), True
        return Goals(self._turning(rate), self.cruise), False

    def _aisle_ahead(self) -> RowFit | None:
        """The row fit, when it shows the aisle being entered: both plant lines, an aisle's width apart, running on ahead."""
        fit = self._get("fit", None)
        if fit is None or fit.left is None or fit.right is None or fit.left_end is None or fit.right_end is None:
            return None
        if not self.min_aisle <= fit.left - fit.right <= self.max_aisle or min(fit.left_end, fit.right_end) < 0.5:
            return None
        if abs(fit.heading) > 0.5 or abs(fit.middle() or 0.0) > 0.5 * (fit.left - fit.right):
            return None  # not the aisle ahead, or not one the robot is in front of
        return fit
