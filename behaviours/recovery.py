"""The recovery's condition: the robot is stuck (stopped by an obstacle, not got on since) for so long.

A recovery is a tree pattern (trees/field_recover.yaml): what a careful
operator would try, in order, by how long the robot has been stuck; this
leaf is the clock it reads (estimation/recovery.py's StuckTimer).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rowpilot.behaviours.base import FAILURE, SUCCESS, Leaf, PortInformation, Status
from rowpilot.core import keys
from rowpilot.core.io import Clock
from rowpilot.core.values import Help
from rowpilot.estimation.localiser import Pose
from rowpilot.estimation.plantlines import AisleFit
from rowpilot.estimation.recovery import Sidestep, StuckTimer, facing, squeeze_target
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel

__all__ = ["Stuck", "TickedFor", "SqueezePast"]


class Stuck(Leaf):
    """Succeed while the robot has been stuck for ``after`` s or more; write how long it has been.

    Stuck: ObstacleStop stopped the motion asked, and the robot has not got
    on since (``progress`` m from where it was stopped; ``free_s`` s without
    being stopped; a call for help answered; with a call standing, the path
    ahead clear for ``clear`` m again, for ``clear_s`` s on end). Ticked every tick before the modules
    (a recovery's first child), so it sees every tick's ``blocked``.

    Reads: ``blocked``, ``ahead``, ``pose`` (where, when written), ``help``,
    the clock bound as ``clock``. Writes: ``stuck_s`` (0: not stuck).
    Returns: SUCCESS while ``stuck_s >= after``, else FAILURE.

    Args:
        after: s stuck before it succeeds (the wait before a recovery tries anything).
        progress: m from where it was stopped at which the robot has got on.
        free_s: s without being stopped at which the robot has got on.
        clear: m of free path ahead at which, with a call standing, the cause is gone.
        clear_s: s the path ahead must stay clear for that (one scan's noise is not the cause gone).
    """

    INPUT_PORTS = {
        "blocked": PortInformation(bool, description="ObstacleStop stopped the motion asked (last tick)"),
        "ahead": PortInformation(float, description="m from the front to the nearest point straight ahead (inf: none)"),
        "pose": PortInformation(tuple, description="the pose estimate, rows frame (where it was stopped)"),
        "help": PortInformation(Help, description="the call for help standing, or None"),
    }
    OUTPUT_PORTS = {"stuck_s": PortInformation(float, description="s stuck (0: not stuck)")}
    WIRING = {"blocked": keys.OBSTACLE_BLOCKED, "ahead": keys.OBSTACLE_AHEAD, "pose": keys.POSE,
              "help": keys.HELP, "stuck_s": keys.STUCK_S}

    def __init__(self, name: str | None = None, after: float = 0.0, progress: float = 1.0, free_s: float = 10.0,
                 clear: float = 1.0, clear_s: float = 1.0) -> None:
        super().__init__(name or f"Stuck {after:g} s?")
        if after < 0:
            raise ValueError("need after >= 0")
        self.after = after
        self.timer = StuckTimer(progress, free_s, clear, clear_s)
        self.clock: Clock | None = None

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        blocked = bool(self.read("blocked", False))
        if not blocked and not self.timer.stuck:
            s = 0.0  # what update() returns then, whatever the rest (most ticks: nothing else read)
        else:
            pose = self.read("pose", None)
            where = (float(pose[0]), float(pose[1])) if pose is not None else None
            ahead = self.read("ahead", math.inf)
            s = self.timer.update(self.clock(), blocked, where, self.read("help", None) is not None, float(ahead))
        self.bb.stuck_s = s
        self.feedback_message = f"stuck {s:.1f} s" if s > 0 else "not stuck"
        return SUCCESS if s >= self.after else FAILURE


class TickedFor(Leaf):
    """Succeed once ticked without a break for ``seconds`` (a condition that has lasted so long).

    Put after what has not worked yet, before a call for help: a route home
    that cannot be planned yet (the robot has not seen a bed end) is tried
    again every tick while picking goes on, and only when it has not worked
    for ``seconds`` does the branch go on to call. A gap of more than
    ``max_gap`` s between two ticks (another branch ran) starts it again.

    Reads: the clock bound as ``clock``. Returns: SUCCESS once ticked
    ``seconds`` s in a row, else FAILURE.

    Args:
        seconds: s of ticks in a row before it succeeds.
        max_gap: s; a longer gap between two ticks starts the count again.
    """

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING: dict[str, str] = {}

    def __init__(self, name: str | None = None, seconds: float = 30.0, max_gap: float = 0.2) -> None:
        super().__init__(name or f"For {seconds:g} s?")
        if seconds < 0 or max_gap <= 0:
            raise ValueError("need seconds >= 0 and max_gap > 0")
        self.seconds, self.max_gap = seconds, max_gap
        self.clock: Clock | None = None
        self._since: float | None = None
        self._last: float | None = None

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        now = self.clock()
        if self._since is None or self._last is None or now - self._last > self.max_gap:
            self._since = now
        self._last = now
        held = now - self._since
        self.feedback_message = f"{held:.1f} of {self.seconds:g} s"
        return SUCCESS if held >= self.seconds else FAILURE


class SqueezePast(Leaf):
    """Plan a way past what stands beside the path in an aisle: hold the robot off the middle, away from it.

    Canopy reaching into the aisle, a crate against one bed: the robot is
    stopped though the aisle has room beside it. From the scan points
    between the aisle's two plant lines over the robot's length and
    ``look`` m ahead (``estimation/recovery.py``'s ``squeeze_target``), the
    robot's centre must keep its half width and ``margin`` from everything
    left of the aisle's middle and everything right of it; the place within
    those bounds nearest where it is now is where ``FollowRow`` holds it
    (``sidestep``), in this aisle and this way along it, until its back is
    past the farthest point it passes. Only what stands short of where the
    plant lines end ahead counts: past the bed ends passing is the headland
    turn's (a crate in the lane beside an aisle's mouth). No room (something
    in the middle, or on both sides, or the lines too close for the robot)
    and it writes nothing: the recovery goes on to its call for help.

    Reads: ``points``, ``fit``, ``pose``, ``aisle``. Writes: ``sidestep``.
    Returns: SUCCESS with a sidestep written, FAILURE when there is no room
    or nothing to pass (the robot already where it could).

    Args:
        margin: m kept between the footprint and anything beside it (more than ObstacleStop's 0.04).
        look: m past the front over which what stands ahead counts.
        min_shift: m; a sidestep smaller than this is none (the robot is where it could pass).
    """

    INPUT_PORTS = {
        "points": PortInformation(np.ndarray, description="the scan points, robot frame (x ahead, y left), m"),
        "fit": PortInformation(AisleFit, description="the aisle's plant lines (FitRows')"),
        "pose": PortInformation(Pose, description="the pose estimate: x m along the rows, y m left, heading rad"),
        "aisle": PortInformation(int, description="the aisle the pose is in (0 the start aisle, counting right)"),
    }
    OUTPUT_PORTS = {"sidestep": PortInformation(Sidestep, description="where FollowRow holds the robot to pass, or None")}
    WIRING = {"points": keys.SCAN_POINTS, "fit": keys.ROW_FIT, "pose": keys.POSE, "aisle": keys.POSE_AISLE,
              "sidestep": keys.SIDESTEP}

    def __init__(self, name: str | None = None, margin: float = 0.05, look: float = 0.6, min_shift: float = 0.01,
                 robot: RobotModel = DEFAULT_ROBOT) -> None:
        super().__init__(name or "Squeeze past?")
        if margin < 0 or look <= 0 or min_shift < 0:
            raise ValueError("need margin >= 0, look > 0 and min_shift >= 0")
        self.margin, self.look, self.min_shift = margin, look, min_shift
        self.front, self.half_width = robot.front, robot.half_width

    def update(self) -> Status:
        fit, pose = self.read("fit", None), self.read("pose", None)
        if fit is None or pose is None or fit.left is None or fit.right is None:
            self.feedback_message = "no aisle either side: nothing to squeeze past by"
            return FAILURE
        ends = min((e for e in (fit.left_end, fit.right_end) if e is not None), default=math.inf)
        found = squeeze_target(self.read("points"), fit.left, fit.right, fit.slope or 0.0, self.front, self.half_width,
                               self.margin, self.look, ends=ends)
        if found is None:
            self.feedback_message = "no room beside it"
            return FAILURE
        target, far = found
        if abs(target) < self.min_shift:
            self.feedback_message = "nothing beside the path to pass"
            return FAILURE
        bias = target - 0.5 * (fit.left + fit.right)
        direction = facing(pose.heading)
        past = far + self.front + 0.1  # the robot's back past the farthest point it passes
        self.bb.sidestep = Sidestep(bias, int(self.read("aisle", 0)), direction, pose.x, pose.x + direction * past)
        self.feedback_message = f"{abs(target):.2f} m to the {'left' if target > 0 else 'right'}, for {past:.1f} m"
        return SUCCESS
