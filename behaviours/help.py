"""The call for help: the last resort of a recovery, raised while it runs and cleared when it ends."""

from __future__ import annotations

import math
from typing import Any, Callable

from rowpilot.core import keys
from rowpilot.behaviours.base import RUNNING, SUCCESS, Leaf, PortInformation, Status
from rowpilot.core.values import Help

Clock = Callable[[], float]


class CallForHelp(Leaf):
    """Call for help: raise ``help`` with the reason and where the robot is, until the call is answered.

    The last child of a recovery (a Selector of what a careful operator
    would try first: wait, pass the other side, back off): it runs when
    they all failed. Standing still is the tree's job (a MotorsOut with
    ``/mission/help`` among its ``stop_on`` keys stops the motors while the
    call stands); this leaf only says so. The call is answered when the
    operator presses "resolved" (the web page, the live view's ``r``,
    ``rowpilot sim --operator``): ``resolved`` is True, and the leaf clears
    it and the call and returns SUCCESS, so the tree tries again. When the
    cause goes by itself (a higher-priority branch takes over: the crate was
    taken away) the leaf is interrupted and ``terminate`` clears the call.

    Reads: ``pose`` and ``aisle`` (where, when written: the pose estimate),
    ``resolved``, the clock bound as ``clock`` (the call's time; without one,
    nan).
    Writes: ``help`` (a :class:`~rowpilot.core.values.Help` while the call
    stands, None otherwise), ``resolved`` (back to False once read).
    Returns: RUNNING while the call stands, SUCCESS when it was answered.

    Args:
        reason: what the robot cannot get past, for people (shown on every display, passed to --on-help).
    """

    INPUT_PORTS = {"pose": PortInformation(tuple), "aisle": PortInformation(int)}
    OUTPUT_PORTS = {"help": PortInformation(Help), "resolved": PortInformation(bool)}
    WIRING = {"pose": keys.POSE, "aisle": keys.POSE_AISLE, "resolved": keys.HELP_RESOLVED, "help": keys.HELP}

    def __init__(self, name: str | None = None, reason: str = "cannot go on") -> None:
        super().__init__(name)
        self.reason = reason
        self.clock: Clock | None = None
        self.calls = 0  # calls raised since setup
        self._raised = False  # the call standing is this leaf's (another CallForHelp may have raised one)

    def setup(self, **kwargs: Any) -> None:
        self.clock = kwargs.get("clock")
        self.bb.help = None
        self.bb.resolved = False

    def initialise(self) -> None:
        bb = self.bb
        pose = bb.get("pose") if bb.exists("pose") else None
        aisle = bb.get("aisle") if bb.exists("aisle") else None
        x, y = (float(pose[0]), float(pose[1])) if pose is not None else (math.nan, math.nan)
        since = self.clock() if self.clock is not None else math.nan
        # A press made before the call (by an operator with nothing to answer) does not answer it.
        bb.resolved = False
        bb.help = Help(self.reason, x, y, None if aisle is None else int(aisle), since)
        self._raised = True
        self.calls += 1
        self.feedback_message = f"calling for help: {self.reason}"

    def update(self) -> Status:
        bb = self.bb
        if bb.exists("resolved") and bb.resolved:
            bb.resolved = False
            bb.help = None
            self._raised = False
            self.feedback_message = "answered: resolved"
            return SUCCESS
        return RUNNING

    def terminate(self, new_status: Status) -> None:
        # Interrupted (the cause went by itself) or answered: the call no longer stands.
        if new_status != RUNNING and self._raised:
            self.bb.help = None
            self._raised = False
