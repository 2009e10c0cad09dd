"""The field watch's conditions: beyond the field, the rows unseen, no progress, a scan that rides along (trees/field_watch.yaml).

Each is a condition leaf, SUCCESS when the sign of a lost field holds, so
that the tree's branch after it stops the robot and calls for help with the
reason. Thin adapters over :mod:`rowpilot.estimation.fieldwatch`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rowpilot.behaviours.base import FAILURE, SUCCESS, Leaf, PortInformation, Status
from rowpilot.core import keys
from rowpilot.core.freshness import STALE_AFTER
from rowpilot.core.io import Clock
from rowpilot.core.values import Goals, Help, MotorCommand
from rowpilot.estimation.fieldwatch import AisleLength, EndsWithRobot, FieldExtent, ProgressTimer, SightTimer, sees_rows
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel
from rowpilot.estimation.localiser import Lattice, Pose
from rowpilot.estimation.plantlines import PlantLines

__all__ = ["BeyondField", "RowsUnseen", "NoProgress", "EndsRideAlong", "AisleTooLong"]

_POSE = PortInformation(Pose, description="the pose estimate, rows frame: x m along the rows, y m left, heading rad")
_LINES = PortInformation(PlantLines, description="the plant lines of the last scan (FitRows')")
_HELP = PortInformation(Help, description="the call for help standing, or None")


class BeyondField(Leaf):
    """Succeed while the pose estimate lies beyond the field the robot has seen.

    The field seen: the plant lines, placed by the pose estimate scan by
    scan (the outermost across), the bed ends along (the localiser's
    landmarks, else the lines' ends), the start and home.
    Beyond it: the robot's footprint past the headland the mission may use
    (``headland``) plus ``tolerance`` beyond the lines' ends (the pose is the
    footprint's centre: it counts once the centre is more than the headland
    less the footprint's reach along the rows past them, half the robot's
    length facing along the rows, half its width facing across, from the
    robot model and the pose's heading, so the call comes before any part of
    the robot leaves), or more than half the aisle
    width measured plus ``across_slack`` past the outermost plant line (a
    turn at the field's end aims half an aisle past it before it finds no
    aisle there).
    No constant of a field: the margins are the mission's parameter and
    what the localiser measured.

    After a call is answered (``answers`` counts one more: the operator may
    have carried the robot back) it judges afresh from the scan ``settle``
    s after the answer's, the one Localise fixes the pose on again: until
    then the pose is the one from before the answer, and a call it raised
    would end once the pose is fixed (real field 56: a second call 0.02 s
    after the robot was put back, lasting 0.08 s; real field 3: 0.1 s after).

    Reads: ``pose``, ``lines``, ``points``, ``goals``, ``lattice``, ``headland``, ``home_x``, ``answers``.
    Returns: SUCCESS while beyond (the feedback message says how far, which
    way), else FAILURE.

    Args:
        tolerance: m past the headland it may use before it counts (the pose estimate's error).
        across_slack: m past half an aisle beyond the outermost line before it counts.
        home_slack: m round home the pose may go where that is past the headland (home is a place
            in the headland, not a bed end: no headland lies beyond it).
        clear_by: m inside the margins the pose must come back before it is on the field again,
            once beyond (a hysteresis: one call, not one a scan).
        settle: s of scans after an answer before the pose is judged again (Localise's own wait).
    """

    INPUT_PORTS = {"pose": _POSE, "lines": _LINES,
                   "points": PortInformation(np.ndarray, description="the scan points the lines were fitted to, robot frame, m"),
                   "goals": PortInformation(Goals, description="the goals of the last tick: the speed driven since the aisle's last scan"),
                   "lattice": PortInformation(Lattice, description="aisle width and pitch, m, and the bed ends' x"),
                   "headland": PortInformation(float, description="m of headland beyond the bed ends it may use"),
                   "home_x": PortInformation(float, description="where home is: m along the rows from the start"),
                   "answers": PortInformation(int, description="calls for help answered since the start")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"pose": keys.POSE, "lines": keys.ROW_LINES, "points": keys.SCAN_POINTS, "goals": keys.GOALS,
              "lattice": keys.POSE_LATTICE,
              "headland": keys.FIELD_HEADLAND, "home_x": keys.HOME_X, "answers": keys.HELP_ANSWERS}

    def __init__(self, name: str | None = None, tolerance: float = 0.0, across_slack: float = 0.25,
                 home_slack: float = 0.2, clear_by: float = 0.1, settle: float = STALE_AFTER,
                 robot: RobotModel = DEFAULT_ROBOT) -> None:
        super().__init__(name or "Beyond the field?")
        if tolerance < 0 or across_slack < 0 or home_slack < 0 or clear_by < 0 or settle < 0:
            raise ValueError("need tolerance >= 0, across_slack >= 0, home_slack >= 0, clear_by >= 0 and settle >= 0")
        self.tolerance, self.across_slack, self.clear_by, self.settle = tolerance, across_slack, clear_by, settle
        self._beyond = False  # the last tick's verdict (the hysteresis)
        self.half_length, self.half_width = 0.5 * robot.length, robot.half_width  # the footprint about the pose's point
        self.robot = robot
        self.extent = FieldExtent(home_slack=home_slack)
        self._scan: float | None = None
        self._key: tuple | None = None  # what the box was made from
        self._box = (0.0, 0.0, 0.0, 0.0)
        self._along = self._across = 0.0
        self._home: tuple[float, float] | None = None  # home's depth past the aisle's end on its side, and that side
        self._answers = 0  # calls answered, as last read
        self._after_answer: float | None = None  # the scan time at the last answer, until settle s on (None: none)

    def update(self) -> Status:
        pose = self.read("pose")
        if pose is None:
            self.feedback_message = "no pose yet"
            return FAILURE
        found = self.read("lines")
        answers = int(self.read("answers", 0) or 0)
        if answers != self._answers:
            self._answers, self._beyond = answers, False
            self._after_answer = -math.inf if found is None else found.time
        if self._after_answer is not None:
            if found is None or found.time < self._after_answer + self.settle - 1e-9:
                self.feedback_message = "answered: judging afresh once the scan is of where the robot is now"
                return FAILURE
            self._after_answer = None
        extent = self.extent
        if found is not None and found.time != self._scan:
            self._scan = found.time
            goals = self.read("goals")
            extent.see(pose, found, self.read("points"), None if goals is None else self.robot.motion(goals)[0])
        lattice = self.read("lattice")
        # Once beyond, back on the field only ``clear_by`` m inside the margins: standing still while it
        # calls, the estimate's jitter and each scan's new aisle end would otherwise end the call and
        # raise it again every scan (real field 78: 329 calls in 2,415 s, each lasting 0.1 s).
        slack = self.clear_by if self._beyond else 0.0
        headland = float(self.read("headland", 0.0)) - slack
        home_x = self.read("home_x", 0.0)
        if self._home is None and extent.exits is not None:
            # Home's depth past the aisle's end on its side, measured once, at the first scan between two
            # lines (the start's aisle, its pose not yet drifted): home_x is fixed in the rows frame, so
            # compared later with an end placed by a drifted pose it would lie metres off (seed 56: 2.4 m).
            home = Pose(float(home_x), pose.y, 0.0)
            self._home = max(((e.past(home), e.direction) for e in extent.exits), key=lambda p: p[0])
        # The box the pose must stay in changes once a scan at most (the extent, the lattice); the
        # pose every tick. The box is kept for what it was made from (Lattice compares by value).
        key = (extent.revision, lattice, headland, home_x)
        if key != self._key:
            width = lattice.aisle_width if lattice is not None and lattice.aisle_width > 0 else 0.0
            width -= 2.0 * slack
            # Across: a turn at the field's end aims half an aisle past the outermost line before it
            # finds no aisle there (estimation/headland.py's provisional target); along: the headland
            # the mission may use is all it may use, by the whole footprint: the box is for the farthest
            # reach (half the robot's length, facing along the rows); outside it, the reach at the
            # heading it has decides (driving along the headland, half its width).
            self._across = 0.5 * width + self.across_slack
            self._along = float(headland) + self.tolerance - self.half_length
            self._box = extent.bounds(self._along, self._across, float(home_x), lattice)
            self._key = key
        x_min, x_max, y_min, y_max = self._box
        x, y = pose.x, pose.y
        if x_min <= x <= x_max and y_min <= y <= y_max:
            why = self._past_exit(pose, float(headland), float(home_x))
            self.feedback_message = why or "on the field"
            self._beyond = why is not None
            return FAILURE if why is None else SUCCESS
        # Outside the box (or a NaN pose): the extent's own test at the footprint's reach along the
        # rows at this heading, and its words for the message.
        along = float(headland) + self.tolerance - self._reach(float(pose.heading))
        why = extent.beyond(pose, along, self._across, float(home_x), lattice) or self._past_exit(
            pose, float(headland), float(home_x))
        self.feedback_message = why or "on the field"
        self._beyond = why is not None
        return FAILURE if why is None else SUCCESS

    def _reach(self, rel: float) -> float:
        """m the footprint reaches from the pose's point at ``rel`` rad to the rows (half its length along)."""
        if not math.isfinite(rel):
            return self.half_length
        return self.half_length * abs(math.cos(rel)) + self.half_width * abs(math.sin(rel))

    def _past_exit(self, pose: Pose, headland: float, home_x: float) -> str | None:
        """Why the pose is more than the headland past the end of the aisle it left, or None.

        The box above is placed by the pose estimate at every visit, and the estimate along the rows
        drifts between visits; measured from the aisle just left, over the metres since, it does not
        (estimation/fieldwatch.py). Home, a place in the headland, is on the field with
        ``home_slack`` round it however deep it lies past the start aisle's end (on another aisle,
        ragged ends make that depth differ by the beds' stagger)."""
        past = self.extent.past_exit(pose)
        if past is None:
            return None
        d, end = past
        if d <= headland + self.tolerance - self._reach(float(pose.heading) - end.direction):
            return None
        if self._home is not None:
            depth, side = self._home
            if math.cos(end.direction - side) > 0 and d <= depth + self.extent.home_slack:
                return None
        if math.cos(end.direction) > 0:
            return f"{d:.1f} m beyond the far bed ends (of the aisle it left)"
        return f"{d:.1f} m behind the start side's bed ends (of the aisle it left)"


class RowsUnseen(Leaf):
    """Succeed once no scan has shown a plant line for ``seconds`` s of the watch's ticks.

    A plant line: ``min_points`` points over ``min_span`` m (what the
    localiser and the row follower need). The count starts again when a
    call for help ends (answered: try afresh), not after a gap in the ticks
    (standing for Idle brings no line into sight).

    Reads: ``lines``, ``help``, the clock bound as ``clock``.
    Returns: SUCCESS once the rows have been unseen ``seconds`` s, else FAILURE.

    Args:
        seconds: s without a plant line in sight before it succeeds.
        min_points: points a plant line needs.
        min_span: m a plant line must span.
    """

    INPUT_PORTS = {"lines": _LINES, "help": _HELP}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"lines": keys.ROW_LINES, "help": keys.HELP}

    def __init__(self, name: str | None = None, seconds: float = 10.0, min_points: int = 8,
                 min_span: float = 0.3) -> None:
        super().__init__(name or f"Rows unseen {seconds:g} s?")
        if seconds <= 0:
            raise ValueError("need seconds > 0")
        self.seconds, self.min_points, self.min_span = seconds, min_points, min_span
        self.timer = SightTimer()
        self.clock: Clock | None = None
        self._calling = False
        self._lines: object = self  # the lines last judged (none yet: no value of the key is this leaf)
        self._seen = False
        self._unseen: float | None = None  # the seconds the message was last formatted for
        self._message = ""

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        calling = self.read("help") is not None
        if self._calling and not calling:
            self.timer.reset()
        self._calling = calling
        found = self.read("lines")
        if found is not self._lines:  # a new scan's lines (PlantLines are immutable): judged once
            self._lines, self._seen = found, sees_rows(found, self.min_points, self.min_span)
        unseen = self.timer.update(self.clock(), self._seen)
        if unseen != self._unseen:  # most ticks in an aisle: 0.0 again, the same message
            self._unseen, self._message = unseen, f"rows unseen {unseen:.1f} s"
        self.feedback_message = self._message
        return SUCCESS if unseen >= self.seconds else FAILURE


class NoProgress(Leaf):
    """Succeed once the pose estimate has not moved for ``seconds`` s while no call for help stands.

    Moved: ``distance`` m, or turned ``turn`` degrees, from where the count
    began. A robot that stands this long with nobody told is a silent stop;
    the tree's exceptions (standing at home while the flag is raised, at the
    field's end) are conditions before this leaf. Once it has succeeded it
    keeps succeeding (the call it led to stands, the motors stopped: no
    progress can be the robot's own) until the call is answered; another
    branch's call standing starts the count again, as does a gap in the
    ticks.

    Reads: ``pose``, ``help``, the clock bound as ``clock``.
    Returns: SUCCESS once still ``seconds`` s, else FAILURE.

    Args:
        seconds: s without progress before it succeeds.
        distance: m the robot must move to count as progress.
        turn: degrees the robot must turn to count as progress.
    """

    INPUT_PORTS = {"pose": _POSE, "help": _HELP}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"pose": keys.POSE, "help": keys.HELP}

    def __init__(self, name: str | None = None, seconds: float = 50.0, distance: float = 0.2,
                 turn: float = 15.0) -> None:
        super().__init__(name or f"No progress {seconds:g} s?")
        if seconds <= 0:
            raise ValueError("need seconds > 0")
        self.seconds = seconds
        self.timer = ProgressTimer(distance, math.radians(turn))
        self.clock: Clock | None = None
        self._held = False  # succeeded, and the robot has not moved since (the call it led to stands)
        self._calling = False

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        pose = self.read("pose")
        calling = self.read("help") is not None
        answered, self._calling = self._calling and not calling, calling
        if pose is None or answered or (calling and not self._held):
            # no pose yet; the call answered (try afresh); another branch's call standing
            self.timer.reset()
            self._held = False
            self.feedback_message = "a call stands" if calling else "counting afresh"
            return FAILURE
        if self._held:
            # The call it led to stands, the motors stopped: what the estimate does meanwhile (a
            # slide, a scan's correction) is not the robot getting on. It holds until answered.
            self.feedback_message = "still: the call stands until answered"
            return SUCCESS
        still = self.timer.update(self.clock(), pose)
        self._held = still >= self.seconds
        self.feedback_message = f"still {still:.1f} s"
        return SUCCESS if self._held else FAILURE


class EndsRideAlong(Leaf):
    """Succeed once the plant lines' ends ride along with the robot: a scan that is not the field's.

    Driving along the lines, a line seen starting ahead must come to run
    beside the robot once it has driven past its start; lines that keep
    starting ahead are the scan's own horizon (a tilted LIDAR meeting the plants' tops or the ground) or a robot
    that does not move as its commands say
    (:class:`~rowpilot.estimation.fieldwatch.EndsWithRobot`). How far it
    drove is dead reckoning from the motor commands (``command``, through
    the robot model), which does not read the scan it judges. Once it has
    succeeded it keeps succeeding (the call it led to stands, the robot
    stopped: no scan can clear it) until the call is answered; the count
    then starts afresh.

    Reads: ``command``, ``lines``, ``help``, the clock bound as ``clock``.
    Returns: SUCCESS once the ends have ridden along ``stretches`` stretches in a row, else FAILURE.

    Args:
        stretch: m driven along the lines between two looks at their ends.
        stretches: stretches in a row with the ends kept in place before it succeeds.
        tolerance: m an end may move and still count as kept in place.
    """

    INPUT_PORTS = {"command": PortInformation(MotorCommand, description="the servo command written last tick (left, right)"),
                   "lines": _LINES, "help": _HELP}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"command": keys.MOTORS, "lines": keys.ROW_LINES, "help": keys.HELP}

    def __init__(self, name: str | None = None, stretch: float = 1.0, stretches: int = 2, tolerance: float = 0.3,
                 robot: RobotModel = DEFAULT_ROBOT) -> None:
        super().__init__(name or "Scan ends ride along?")
        self.robot = robot
        self.ends = EndsWithRobot(stretch, stretches, tolerance)
        self.clock: Clock | None = None
        self._last: float | None = None
        self._scan: float | None = None
        self.travel = self.turned = 0.0
        self._held = False
        self._calling = False
        self._command: Any = None  # the last servo command read, and its tread speeds
        self._speeds = (0.0, 0.0)
        self._count: int | None = None  # the stretch count the message was formatted for
        self._message = ""

    def setup(self, **kwargs: Any) -> None:
        self.clock = self.bound_clock(kwargs)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        now = self.clock()
        command = self.read("command")
        if command is not None and self._last is not None:
            if command != self._command:  # the same command most ticks: its tread speeds kept
                self._command, self._speeds = command, self.robot.tread_speeds(command)
            left, right = self._speeds
            dt = min(max(now - self._last, 0.0), 0.2)
            self.travel += 0.5 * (left + right) * dt
            self.turned += (right - left) / self.robot.track_width * dt
        self._last = now
        calling = self.read("help") is not None
        answered, self._calling = self._calling and not calling, calling
        if answered:
            self.ends.reset()
            self._held = False
        if self._held:
            self.feedback_message = "the scan's ends rode along: the call stands until answered"
            return SUCCESS
        found = self.read("lines")
        if found is not None and found.time != self._scan:
            self._scan = found.time
            self._held = self.ends.update(self.travel, self.turned, found) and not calling
        count = self.ends.count
        if count != self._count:  # formatted when it changes, not every tick
            self._count, self._message = count, f"{count} stretches with the ends kept in place"
        self.feedback_message = self._message
        return SUCCESS if self._held else FAILURE


class AisleTooLong(Leaf):
    """Succeed once the robot has gone farther along this aisle than any aisle before it could be long.

    The scan of an aisle of continuous plant lines with no bed end in reach
    is the same wherever the robot stands in it, so a robot pinned by
    something its LIDAR does not see dead-reckons on and every other sign
    stays quiet (:class:`~rowpilot.estimation.fieldwatch.AisleLength`: the
    bound is ``factor`` times the longest aisle finished before, plus
    ``slack`` m). Following an aisle is ``state`` FOLLOW with no trip home
    under way (``phase`` IDLE); the aisle is ``aisles_done``'s count. Once it
    has succeeded it keeps succeeding (the call it led to stands, the motors
    stopped) until the call is answered; the aisle is then counted afresh
    from where the robot stands.

    Reads: ``pose``, ``state``, ``phase``, ``aisles_done``, ``help``.
    Returns: SUCCESS once the aisle is too long, else FAILURE.

    Args:
        factor: the longest aisle before, times this, is the most an aisle may be.
        slack: m added to that bound.
    """

    INPUT_PORTS = {"pose": _POSE, "help": _HELP,
                   "state": PortInformation(str, description="the picking state (FOLLOW, TURN, END)"),
                   "phase": PortInformation(str, description="GoHome's phase (IDLE: no trip home)"),
                   "aisles_done": PortInformation(int, description="aisles driven to their end")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"pose": keys.POSE, "help": keys.HELP, "state": keys.FIELD_STATE, "phase": keys.GO_HOME_PHASE,
              "aisles_done": keys.AISLES_DONE}

    def __init__(self, name: str | None = None, factor: float = 1.25, slack: float = 2.0) -> None:
        super().__init__(name or "Aisle too long?")
        self.lengths = AisleLength(factor, slack)
        self._held = False
        self._calling = False
        self._said: tuple[float, float | None] | None = None

    def update(self) -> Status:
        pose = self.read("pose")
        calling = self.read("help") is not None
        answered, self._calling = self._calling and not calling, calling
        if answered:
            self._held = False
            self.lengths.restart(None if pose is None else pose.x)
        if self._held:
            self.feedback_message = "farther along this aisle than any before: the call stands until answered"
            return SUCCESS
        if pose is None:
            self.feedback_message = "no pose yet"
            return FAILURE
        following = self.read("state") == "FOLLOW" and self.read("phase", "IDLE") == "IDLE"
        self._held = self.lengths.update(following, self.read("aisles_done", 0), pose.x)
        said = (round(self.lengths.length, 1), self.lengths.bound)
        if said != self._said:  # formatted when it changes, not every tick
            self._said = said
            self.feedback_message = (f"{said[0]:.1f} m along this aisle"
                                     + ("" if said[1] is None else f" (at most {said[1]:.1f})"))
        return SUCCESS if self._held else FAILURE
