"""Row following on fitted plant lines: fit the lines either side, steer on them, tell a row end from a gap.

``fit_rows`` fits the plant line on each side of the robot from the scan
points (scan.py) as two parallel lines (one shared slope, least squares)
with outlier rejection: points farther than ``tolerance`` from the fitted
line are dropped and the fit repeated, so a stray return, a plant leaning
out or the far side of a gap does not pull it. Single plants with missing
ones are fine: a line is many points, not one feeler.

A gap is not a row end: with one side missing the fit goes on with the
other line and the aisle width measured so far. A row end is not missed:
both lines end (their farthest points are behind the robot) and nothing is
seen in the side bands ahead, where a gap's far side would be (the LIDAR
reaches 3 m; gaps of up to 2.5 m are seen across).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from rowpilot.core import keys
from rowpilot.behaviours.base import FAILURE, SUCCESS, Leaf, PortInformation, Status
from rowpilot.core.values import Goals
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel


class RowFit(NamedTuple):
    """The plant lines either side, in the robot frame (m; x ahead, y left)."""

    slope: float | None  # dy/dx of both lines; positive: the rows point left of the robot's heading
    left: float | None  # y of the left line at x = 0 (None: not seen)
    right: float | None  # y of the right line at x = 0
    left_end: float | None  # x of the farthest left-line point ahead
    right_end: float | None
    ahead: int  # points in the side bands ahead of the robot beyond reach of the fit or past the ends
    width: float  # the aisle width measured so far (left - right), m

    @property
    def heading(self) -> float:
        """The rows' direction in the robot frame, rad (the robot's heading error is minus this)."""
        return 0.0 if self.slope is None else math.atan(self.slope)

    def middle(self) -> float | None:
        """y of the aisle's middle at x = 0, from both lines or from one and the measured width."""
        if self.left is not None and self.right is not None:
            return 0.5 * (self.left + self.right)
        if self.left is not None:
            return self.left - 0.5 * self.width
        if self.right is not None:
            return self.right + 0.5 * self.width
        return None


NO_FIT = RowFit(None, None, None, None, None, 0, 0.9)


def _fit_once(x: np.ndarray, y: np.ndarray, side: np.ndarray, min_span: float
              ) -> tuple[float, np.ndarray, np.ndarray] | None:
    """Two parallel lines by least squares: (slope, intercept per side, points per side); None if degenerate.

    ``side`` is 0 (left) or 1 (right) per point. Only a side whose points
    span ``min_span`` m along x sets the slope (a short stub, a crate's side,
    says little about the direction); None when neither does. Vectorised over
    both sides (bincount sums): a fit is a dozen numpy calls, however many points.
    """
    n1 = int(np.count_nonzero(side))
    fit = _fit_sides(x, y, side, min_span, len(side) - n1, n1)
    return None if fit is None else fit[:3]


def _fit_sides(x: np.ndarray, y: np.ndarray, side: np.ndarray, min_span: float, n0: int, n1: int
               ) -> tuple[float, np.ndarray, np.ndarray, float, float] | None:
    """:func:`_fit_once` given the points per side (``n0`` left, ``n1`` right), and each side's span along x.

    The same floats as the plain formulation (``tests/behaviours/plain_pose.py``):
    the same bincount sums and dot products of the same arrays, the spans as
    max - min; a side's points are a slice, not a mask, when the left ones
    come first (the table's angle order).
    """
    n = np.array((n0, n1), dtype=float)
    safe = np.array((max(n0, 1), max(n1, 1)), dtype=float)
    mx = np.bincount(side, x, 2) / safe
    my = np.bincount(side, y, 2) / safe
    dx, dy = x - mx[side], y - my[side]
    if n1 == 0 or n0 == 0:
        sides = (x, None) if n1 == 0 else (None, x)
    elif side[n0 - 1] == 0 and side[n0] == 1 and not np.count_nonzero(side[:n0]):
        sides = (x[:n0], x[n0:])  # left points first: the left n0 are all left, the rest all right
    else:
        neg = side.astype(bool)
        sides = (x[~neg], x[neg])
    spans = [float(np.maximum.reduce(xs)) - float(np.minimum.reduce(xs)) if xs is not None else 0.0 for xs in sides]
    long0, long1 = spans[0] >= min_span, spans[1] >= min_span
    if not (long0 or long1):
        return None
    if long0 and long1:
        sxx = float(dx @ dx)  # every point counts: dx itself, not a full mask's copy (the same values)
        sxy = dx @ dy
    else:
        w = np.array((long0, long1))[side]
        dxw = dx[w]
        sxx = float(dxw @ dxw)
        sxy = dxw @ dy[w]
    if sxx <= 1e-6:
        return None
    slope = float(sxy) / sxx
    return slope, my - slope * mx, n, spans[0], spans[1]


def fit_rows(
    points: np.ndarray,
    width: float,
    near: float = 0.2,
    far: float = 0.8,
    reach: float = 1.5,
    min_points: int = 6,
    tolerance: float = 0.05,
    iterations: int = 2,
    min_span: float = 0.6,
    prior: RowFit | None = None,
    gate: float = 0.08,
) -> RowFit:
    """Fit the left and right plant lines to robot-frame ``points`` ((2, n), m).

    Points with ``near <= |y| <= far`` and ``|x| <= reach`` are the
    candidates; each side needs ``min_points``. The first fit uses them all;
    each of ``iterations`` refits drops the points farther from their line
    than a tolerance that shrinks to ``tolerance`` (3x, then 1x), so a far
    outlier cannot hold the first fit away from the line. A line needs points
    spanning ``min_span`` m along x to be fitted at all: what remains beside
    the robot past a bed end, or an object's side, is no line to steer on. ``width`` is the
    aisle width to report (the caller's running measure). ``ahead`` counts
    band points beyond ``reach`` ahead, where a row that goes on after a gap shows.
    With a ``prior`` (the last fit: the robot moves a few cm between two),
    a side it saw takes only the points within ``gate`` of that line: a crate
    or a leaning plant a hand's width off the line never enters the fit.

    Written for speed with the same floats as the plain formulation
    (``tests/behaviours/plain_pose.py``): a refit of the points the last one
    kept whole is that fit again, so it is not done twice (most refits).
    """
    px, py = x, y = points
    ay = np.abs(y)
    band = ay >= near
    band &= ay <= far
    ahead = int(np.count_nonzero(band & (x > reach)))
    sel = np.abs(x) <= reach
    sel &= band
    within = sel  # the gate below narrows ``within`` too (the same array): the line ends use the gated points
    if prior is not None and prior.slope is not None:
        t = y - prior.slope * x
        if prior.left is not None and prior.right is not None and near > 0:
            # Every band point is on one side (|y| >= near > 0): one gate, each point against its side's line.
            sel &= np.abs(t - np.where(y > 0, prior.left, prior.right)) <= gate
        else:
            for c, on_side in ((prior.left, y > 0), (prior.right, y < 0)):
                if c is not None:
                    sel &= ~on_side | (np.abs(t - c) <= gate)
    x, y = x[sel], y[sel]
    side = (y < 0).astype(np.intp)
    fit = None
    tolerances = [3.0 * tolerance] + [tolerance] * max(0, iterations - 1)
    fresh = True  # the points changed since the last fit
    for i in range(iterations + 1):
        if fresh:
            n1 = int(np.count_nonzero(side))
            n0 = len(side) - n1
            if max(n0, n1) < min_points:
                return RowFit(None, None, None, None, None, ahead, width)
            # A side with too few points is left out of the fit.
            if min(n0, n1) < min_points:
                keep = side == (0 if n0 >= min_points else 1)
                x, y, side = x[keep], y[keep], side[keep]
                n0, n1 = (n0, 0) if n0 >= min_points else (0, n1)
            fit = _fit_sides(x, y, side, min_span, n0, n1)
            if fit is None:
                return RowFit(None, None, None, None, None, ahead, width)
        if i == iterations:
            break
        slope, cs = fit[0], fit[1]
        keep = np.abs(y - slope * x - cs[side]) <= tolerances[i]
        fresh = np.count_nonzero(keep) < len(keep)
        if fresh:
            x, y, side = x[keep], y[keep], side[keep]
    assert fit is not None
    slope, cs, n, span0, span1 = fit
    used = [n[0] >= min_points and span0 >= min_span, n[1] >= min_points and span1 >= min_span]
    if not any(used):
        return RowFit(None, None, None, None, None, ahead, width)
    lines = [float(cs[0]) if used[0] else None, float(cs[1]) if used[1] else None]
    # A line's end: the farthest point on it (within tolerance), short stubs past a gap included:
    # the last plants of a line are part of the row even when too few to fit.
    ends: list[float | None] = [None, None]
    off = None
    for k, sign in ((0, 1.0), (1, -1.0)):
        c = lines[k] if lines[k] is not None else (lines[1 - k] + sign * width if lines[1 - k] is not None else None)
        if c is None:
            continue
        if off is None:
            off = py - slope * px
        on = np.abs(off - c) <= tolerance
        on &= within
        if on.any():
            end = float(np.maximum.reduce(px[on]))
            ends[k] = end if lines[k] is not None or end > float(x[side == 1 - k].max()) else None
    return RowFit(slope, lines[0], lines[1], ends[0], ends[1], ahead, width)


class FitRows(Leaf):
    """Fit the plant lines either side from the scan points, when the points are new.

    Keeps a running measure of the aisle width (``left - right`` of the fits
    that see both lines, averaged with weight ``width_gain``), so one line
    plus the measured width still gives the aisle's middle. ``band``
    (``near..far`` across) is wide enough for aisles 0.6–1.5 m and does not
    reach the next bed's far plant line.

    Reads: ``points``, ``time``. Writes: ``fit`` (RowFit). Returns: SUCCESS.

    Args:
        near: m; points nearer the robot's axis are not plant-line points.
        far: m; points farther across are another bed's lines.
        reach: m ahead and behind the robot that the fit uses.
        min_points: points a side needs to be fitted.
        tolerance: m; points farther from a fitted line are outliers.
        width: m, the aisle width assumed until both lines have been seen.
        width_gain: weight of each new width measurement in the running mean.
    """

    INPUT_PORTS = {"points": PortInformation(np.ndarray), "time": PortInformation(float)}
    OUTPUT_PORTS = {"fit": PortInformation(RowFit)}
    WIRING = {"points": keys.SCAN_POINTS, "time": keys.SCAN_TIME, "fit": keys.ROW_FIT}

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
    ) -> None:
        super().__init__(name or "Fit rows")
        if not 0 <= near < far or reach <= 0 or min_points < 2 or tolerance <= 0 or not 0 < width_gain <= 1:
            raise ValueError("need 0 <= near < far, reach > 0, min_points >= 2, tolerance > 0, 0 < width_gain <= 1")
        self.near, self.far, self.reach = near, far, reach
        self.min_points, self.tolerance = min_points, tolerance
        self.width0, self.width_gain = width, width_gain

    def setup(self, **kwargs: object) -> None:
        self.width = self.width0
        self._measured = False
        self._time = None
        self._prior: RowFit | None = None
        self.bb.fit = NO_FIT._replace(width=self.width)

    def update(self) -> Status:
        bb = self.bb
        t = bb.time
        if t == self._time:
            return SUCCESS
        self._time = t
        fit = fit_rows(bb.points, self.width, self.near, self.far, self.reach, self.min_points, self.tolerance,
                       prior=self._prior)
        self._prior = fit if fit.slope is not None else None
        if fit.left is not None and fit.right is not None:
            w = fit.left - fit.right
            if not self._measured:
                self.width, self._measured = w, True
            else:
                self.width += self.width_gain * (w - self.width)
            fit = fit._replace(width=self.width)
        bb.fit = fit
        m = fit.middle()
        self.feedback_message = "no line" if m is None else f"middle {m:+.3f} m, heading {math.degrees(fit.heading):+.1f} deg"
        return SUCCESS


def steer_rate(fit: RowFit, lateral_gain: float, heading_gain: float) -> float:
    """rad/s to turn to hold the aisle's middle: ``lateral_gain * middle + heading_gain * heading``."""
    m = fit.middle()
    if m is None:
        return 0.0
    return lateral_gain * m + heading_gain * fit.heading


class FollowRow(Leaf):
    """Drive along the aisle, steering on the fitted plant lines (closed loop on offset and heading).

    The turn rate asked is ``lateral_gain * middle + heading_gain * heading``
    (``middle``: where the aisle's middle is, m to the left; ``heading``: the
    rows' direction in the robot frame), as the turning goal that asks it of
    the robot model, clipped to ±``max_turning``. With no line seen it
    stops: it never drives blind (RowEnded then ends the row). Once every
    line ends behind the robot (the run-out past a bed end) it drives
    straight on.

    Reads: ``fit``. Writes: ``goals``. Returns: SUCCESS.

    Args:
        forward: the forward goal, 0..1.
        lateral_gain: rad/s per m of offset (5.6 and 2.0: critically damped
            at 1 rad/s for the 0.175 m/s cruise, wn^2/v and 2 wn).
        heading_gain: rad/s per rad of heading error.
        max_turning: the largest turning goal it asks.
    """

    INPUT_PORTS = {"fit": PortInformation(RowFit)}
    OUTPUT_PORTS = {"goals": PortInformation(Goals)}
    WIRING = {"fit": keys.ROW_FIT, "goals": keys.GOALS}

    def __init__(
        self,
        name: str | None = None,
        forward: float = 1.0,
        lateral_gain: float = 5.6,
        heading_gain: float = 2.0,
        max_turning: float = 0.5,
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name or "Follow row")
        if not 0.0 <= forward <= 1.0 or not 0 < max_turning <= 1:
            raise ValueError("need forward in 0..1, max_turning in (0, 1]")
        self.forward = float(forward)
        self.lateral_gain, self.heading_gain = lateral_gain, heading_gain
        self.rate_per_turning, self.max_turning = robot.rate_per_turning, max_turning

    def update(self) -> Status:
        fit = self.bb.fit
        if fit.middle() is None:  # no plant line: never drive blind
            self.bb.goals = Goals(0.0, 0.0)
            self.feedback_message = "no plant line: stopped"
            return SUCCESS
        ends = [e for e in (fit.left_end, fit.right_end) if e is not None]
        if max(ends, default=1.0) < 0.0:
            # Past the line ends: what is left beside is a stub (or an object in line with one);
            # drive straight out rather than steer on it.
            self.bb.goals = Goals(0.0, self.forward)
            self.feedback_message = "past the line ends: straight out"
            return SUCCESS
        rate = steer_rate(fit, self.lateral_gain, self.heading_gain)
        turning = max(-self.max_turning, min(self.max_turning, rate / self.rate_per_turning))
        self.bb.goals = Goals(turning, self.forward)
        return SUCCESS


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

    INPUT_PORTS = {"fit": PortInformation(RowFit), "blocked": PortInformation(bool)}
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
