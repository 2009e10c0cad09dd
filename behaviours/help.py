"""The call for help: the last resort of a recovery, standing as long as the branch that raised it runs."""

from __future__ import annotations

import math
from typing import Any

from rowpilot.core import keys
from rowpilot.core.freshness import STALE_AFTER
from rowpilot.core.io import Clock
from rowpilot.behaviours.base import FAILURE, RUNNING, SUCCESS, Leaf, PortInformation, Status
from rowpilot.core.values import Help


class CallForHelp(Leaf):
    """Call for help: raise ``help`` with the reason and where the robot is, and keep it raised.

    The last child of a recovery (a selector of what a careful operator
    would try first: wait, pass the other side, back off), ticked every tick
    while nothing else gets the robot on. The first tick raises the call
    (a :class:`~rowpilot.core.values.Help`: the reason, the pose estimate
    and aisle when the tree has them, the clock time); later ticks keep that
    same call. Standing still is the tree's job: a MotorsOut with
    ``/mission/help`` among its ``stop_on`` keys stops the motors while a
    call stands.

    A call ends in one of two ways. The operator presses "resolved" (the
    web page, the live view's ``r``, ``rowpilot sim --operator``):
    ``resolved`` is True, and this leaf clears it and the call and returns
    SUCCESS, so the tree tries again. Or the cause goes by itself (the crate
    was taken away, the person walked on) and the tree stops ticking this
    leaf (a branch before it succeeds): the runner clears a call no
    CallForHelp ticked for (rowpilot.app.help_calls.HelpKeeper), so the
    robot carries on by itself. Being stopped between ticks (a
    ``running_is_success`` above it) is not an end: the call lives on the
    blackboard, not in this leaf.

    Reads: ``help``, ``resolved``, ``pose`` and ``aisle`` (where, when
    written), the clock bound as ``clock`` (the call's time; nan without one).
    Writes: ``help``, ``resolved`` (back to False once read, and when a call
    is raised: a press made before the call does not answer it), ``answers``
    (one more for each call answered: the operator may have moved the robot,
    so what holds an estimate across the answer starts afresh, and the field
    mission re-judges where it is: :class:`Answered`).
    Returns: RUNNING while the call stands, SUCCESS when it was answered.

    Args:
        reason: what the robot cannot get past, for people (shown on every display, passed to --on-help).
    """

    INPUT_PORTS = {"pose": PortInformation(tuple, description="the pose estimate, rows frame: where the call is made"),
                   "aisle": PortInformation(int, description="the aisle the robot is in or nearest (None: unknown)")}
    OUTPUT_PORTS = {"help": PortInformation(Help, description="the call: reason, where, clock time; None: no call"),
                    "resolved": PortInformation(bool, description="the operator pressed 'resolved'; read and cleared here"),
                    "answers": PortInformation(int, description="calls answered since the start; one more at each answer")}
    WIRING = {"pose": keys.POSE, "aisle": keys.POSE_AISLE, "resolved": keys.HELP_RESOLVED, "help": keys.HELP,
              "answers": keys.HELP_ANSWERS}

    def __init__(self, name: str | None = None, reason: str = "cannot go on") -> None:
        super().__init__(name)
        self.reason = reason
        self.clock: Clock | None = None
        self.calls = 0  # calls raised since setup
        self.updates = 0  # ticks (the runner's HelpKeeper counts them)

    def setup(self, **kwargs: Any) -> None:
        self.clock = kwargs.get("clock")

    def update(self) -> Status:
        self.updates += 1
        bb = self.bb
        call = self.read("help")  # one lookup (None when unwritten), not the client's exists() and get()
        if call is not None and call.reason == self.reason:
            if self.read("resolved"):
                bb.resolved = False
                bb.help = None
                bb.answers = int(self.read("answers", 0)) + 1
                self.feedback_message = "answered: resolved"
                return SUCCESS
            return RUNNING
        pose = self.read("pose")
        aisle = self.read("aisle")
        x, y = (float(pose[0]), float(pose[1])) if pose is not None else (math.nan, math.nan)
        since = self.clock() if self.clock is not None else math.nan
        bb.resolved = False
        bb.help = Help(self.reason, x, y, None if aisle is None else int(aisle), since)
        self.calls += 1
        self.feedback_message = f"calling for help: {self.reason}"
        return RUNNING


class CallStanding(Leaf):
    """Test whether a call for help stands: SUCCESS while ``help`` holds one, FAILURE while it is None.

    A condition for the tree (``trees/field_mission.yaml`` runs Idle only
    while none stands). A leaf rather than a ``Check`` against ``null``:
    BehaviorTree.CPP's ports have no null, and the export must round-trip.

    Reads: ``help``. Returns: SUCCESS or FAILURE.
    """

    INPUT_PORTS = {"help": PortInformation(Help, description="the call for help standing, or None")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"help": keys.HELP}

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name or "A call stands?")

    def update(self) -> Status:
        # The bound view's one storage lookup (Leaf.read): the client's exists() and get() resolve the
        # key anew, twice, and this runs every tick (8 % of the field mission's tick, measured).
        call = self.read("help")
        if call is None:
            self.feedback_message = "no call"
            return FAILURE
        self.feedback_message = f"calling: {call.reason}"
        return SUCCESS


class Answered(Leaf):
    """Test whether a call for help was answered and not yet judged: the robot may have been moved.

    An answer ("resolved" pressed) may follow a move: the operator lifted
    the robot back into an aisle, took it out of a hedge. A phase of the
    mission that was under way (a headland turn's CROSS, a trip home) is
    then no fact of where the robot is, and the tree re-judges it from the
    scan (``trees/field_picking.yaml``, ``trees/field_go_home.yaml``). The
    answers are counted in ``answers`` (:class:`CallForHelp`'s); the ones
    judged in ``judged``, which this leaf sets to ``answers`` as it
    succeeds. The count is on the blackboard, not in the leaf, so that an
    answer is judged once whichever branch ticks first (following an aisle
    the tree takes it with ``settle: 0``, nothing to re-judge; a turn's
    branch, seeing it judged, does not stand for it later), and one made
    while no such branch was ticked (another module ran) is seen the next
    time one is.

    The scan points hold every table angle refreshed within ``settle`` s
    (the LIDAR freshness window, ``core/freshness.py``): until a scan made
    that long after the answer some were measured before the move, so the
    leaf is RUNNING meanwhile (the call's stop still stands: nothing else
    drives) and SUCCESS once, on the first tick with such a scan (the one
    FitRows searches afresh on).

    Reads: ``answers``, ``judged``, ``time`` (the scan points' clock time).
    Writes: ``judged``. Returns: FAILURE with every answer judged, RUNNING
    while the scan settles, SUCCESS once after it.

    Args:
        settle: s after the answer before the scan is wholly the robot's new place (0: at once).
    """

    INPUT_PORTS = {"answers": PortInformation(int, description="calls for help answered since the start"),
                   "time": PortInformation(float, description="clock time of the scan points, s")}
    OUTPUT_PORTS = {"judged": PortInformation(int, description="the answers re-judged after, by any branch")}
    WIRING = {"answers": keys.HELP_ANSWERS, "time": keys.SCAN_TIME, "judged": keys.HELP_JUDGED}

    def __init__(self, name: str | None = None, settle: float = STALE_AFTER) -> None:
        super().__init__(name or "A call answered?")
        if settle < 0:
            raise ValueError("need settle >= 0")
        self.settle = settle
        self._pending = 0  # the answer count the settle below is for
        self._until: float | None = None  # the scan time the scan must reach (None: no answer pending)
        self._said, self._said_for = "", -1  # the all-judged message and the count it was formatted for

    def setup(self, **kwargs: Any) -> None:
        self._pending, self._until = 0, None

    def update(self) -> Status:
        answers = int(self.read("answers", 0))
        t = float(self.read("time", -math.inf))
        if answers == int(self.read("judged", 0)):
            self._until = None  # (judged meanwhile by another branch: nothing pending here)
            if answers != self._said_for:  # (formatted when the count changes, not every tick)
                self._said, self._said_for = f"{answers} answered, every one judged", answers
            self.feedback_message = self._said
            return FAILURE
        if self._until is None or answers != self._pending:
            self._pending, self._until = answers, t + self.settle  # (a second answer while settling: from it)
        if t < self._until - 1e-9:
            self.feedback_message = "answered: waiting for a scan of the robot's place now"
            return RUNNING
        self._until = None
        self.bb.judged = answers
        self.feedback_message = f"answered: {answers} calls so far"
        return SUCCESS
