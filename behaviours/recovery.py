"""The recovery's condition: the robot is stuck (stopped by an obstacle, not got on since) for so long.

A recovery is a tree pattern (trees/field_recover.yaml): what a careful
operator would try, in order, by how long the robot has been stuck; this
leaf is the clock it reads (estimation/recovery.py's StuckTimer).
"""

from __future__ import annotations

import math
from typing import Any

from rowpilot.behaviours.base import FAILURE, SUCCESS, Leaf, PortInformation, Status
from rowpilot.core import keys
from rowpilot.core.io import Clock
from rowpilot.core.values import Help
from rowpilot.estimation.recovery import StuckTimer

__all__ = ["Stuck", "TickedFor"]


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
