"""Leaves for an opt-in headland turn: table windows, line fitting, a fixed arc, a phase timer.

The original follows a row with GoalHandler, whose feelers are window means
of the LIDAR table; at a bed end one side-front window runs off a LIDAR
part-turn before the other and the mean jumps (README "What the original
algorithm does"). These leaves test the table through window *medians* (one
no-return sample cannot move a median) and steer on plant lines fitted from
the whole table, which are still seen behind the robot past a bed end and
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
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel


def window_median(table: Any, angle: int, spread: int) -> int:
    """The median of the table entries ``angle - spread .. angle + spread`` (degrees, wrapping)."""
    values = sorted(int(table[(angle + d) % 360]) for d in range(-spread, spread + 1))
    return values[len(values) // 2]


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

    INPUT_PORTS = {"table": PortInformation(object)}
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


def fit_side_lines(
    table: Any, max_range: int, near: float, far: float, reach: float, min_points: int
) -> tuple[float | None, float | None, float | None]:
    """Fit the plant line on each side from the table: ``(slope, left_y, right_y)``.

    Table points (robot frame, m: x ahead, y left) with ``near <= |y| <= far``
    and ``|x| <= reach`` are split by side and fitted with ``y = c + m x``
    sharing one slope m (the two lines are parallel). ``left_y`` / ``right_y``
    are the intercepts c, None for a side with fewer than ``min_points``;
    slope is None when neither side has enough.
    """
    r = np.asarray(table, dtype=float)
    a = np.radians(np.arange(360))
    ok = (r > 0) & (r < max_range)
    x, y = r[ok] * np.cos(a[ok]) / 1000.0, r[ok] * np.sin(a[ok]) / 1000.0
    band = (np.abs(y) >= near) & (np.abs(y) <= far) & (np.abs(x) <= reach)
    sides = [(x[band & (y > 0)], y[band & (y > 0)]), (x[band & (y < 0)], y[band & (y < 0)])]
    used = [len(sx) >= min_points for sx, _ in sides]
    if not any(used):
        return None, None, None
    # One shared slope: centre each side, then regress the pooled points.
    sxx = sxy = 0.0
    for (sx, sy), u in zip(sides, used):
        if u:
            dx, dy = sx - sx.mean(), sy - sy.mean()
            sxx += float(dx @ dx)
            sxy += float(dx @ dy)
    if sxx <= 1e-9:
        return None, None, None
    m = sxy / sxx
    cs = [float(sy.mean() - m * sx.mean()) if u else None for (sx, sy), u in zip(sides, used)]
    return m, cs[0], cs[1]


class FollowLines(Leaf):
    """Hold the middle between the two plant lines, fitted from the whole LIDAR table.

    The points of the table near either side (``near..far`` m across,
    within ``reach`` m along) are fitted as two parallel lines (a shared
    slope). With ``h = atan(slope)`` (the lines appear turned against the
    robot's heading, so positive h means the robot points right of the
    lines) and ``e`` the offset of the middle line (positive: the middle
    is to the robot's left), the turn rate asked is ``lateral_gain * e +
    heading_gain * h`` rad/s, as a turning goal ``rate / rate_per_turning``
    clipped to -1..1 (the rate per turning goal is the robot model's). With one line seen, the middle is ``half_width`` from
    it; with none the turning goal is 0. Unlike the feeler windows this sees
    the lines behind the robot too, so it steers past a bed end.

    Reads: ``table``. Writes: ``goals``. Returns: SUCCESS.

    Args:
        forward: the forward goal, 0..1.
        half_width: m from a plant line to the aisle's middle.
        near: m; points nearer the robot's axis are not plant-line points.
        far: m; points farther across are another bed's lines.
        reach: m along the robot's axis, ahead and behind.
        min_points: points a side needs to be fitted.
        lateral_gain: rad/s of turn per m of offset (5.6 and 2.0: critically
            damped at 1 rad/s for the original's 0.175 m/s cruise, wn^2/v and 2 wn).
        heading_gain: rad/s of turn per rad of heading error.
    """

    INPUT_PORTS = {"table": PortInformation(object)}
    OUTPUT_PORTS = {"goals": PortInformation(Goals)}
    WIRING = {"table": keys.LIDAR_TABLE, "goals": keys.GOALS}

    def __init__(
        self,
        name: str | None = None,
        forward: float = 1.0,
        half_width: float = 0.45,
        near: float = 0.2,
        far: float = 0.8,
        reach: float = 1.5,
        min_points: int = 8,
        lateral_gain: float = 5.6,
        heading_gain: float = 2.0,
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name or "Follow lines")
        if not 0.0 <= forward <= 1.0:
            raise ValueError("forward must be in 0..1")
        if not 0.0 <= near < far or reach <= 0 or min_points < 2:
            raise ValueError("need 0 <= near < far, reach > 0, min_points >= 2")
        self.forward = float(forward)
        self.half_width, self.near, self.far, self.reach = half_width, near, far, reach
        self.min_points = min_points
        self.lateral_gain, self.heading_gain = lateral_gain, heading_gain
        self.rate_per_turning = robot.rate_per_turning
        self.max_range = robot.lidar.max_range_mm

    def update(self) -> Status:
        m, left, right = fit_side_lines(self.bb.table, self.max_range, self.near, self.far, self.reach, self.min_points)
        turning = 0.0
        if m is not None:
            if left is not None and right is not None:
                middle = (left + right) / 2.0
            elif left is not None:
                middle = left - self.half_width
            else:
                middle = right + self.half_width  # type: ignore[operator]
            heading = math.atan(m)
            rate = self.lateral_gain * middle + self.heading_gain * heading
            turning = max(-1.0, min(1.0, rate / self.rate_per_turning))
            self.feedback_message = f"middle {middle:+.3f} m, heading {math.degrees(heading):+.1f} deg"
        else:
            self.feedback_message = "no line seen"
        self.bb.goals = Goals(turning, self.forward)
        return Status.SUCCESS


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

    INPUT_PORTS = {"next_turn": PortInformation(int)}
    OUTPUT_PORTS = {"goals": PortInformation(Goals)}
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
    OUTPUT_PORTS = {"elapsed": PortInformation(float)}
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
        clock = kwargs.get("clock")
        if clock is None:
            raise RuntimeError(f"{self.name}: PhaseTimer needs a clock bound as 'clock' (simulator and 'rowpilot run' bind one)")
        self.clock = clock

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
