"""Where the robot is, without GPS: dead reckoning from its own motor commands, corrected by the rows it sees.

The robot has its LIDAR and the commands it sent. :class:`Localiser`
integrates the commands (the robot model's motor mapping inverted) and
corrects the estimate from what every field of beds looks like to a LIDAR:
plant lines, all parallel, a lattice across, ending where the beds end. The
lines are the one finder's (``estimation/plantlines.py``), found once per scan.

- **Heading**: the lines' direction is the heading against the rows, in an
  aisle (two lines) as in a headland (the ends of many).
- **Across the rows**: the lines are matched to the lattice of plant lines,
  ``-j * pitch +- aisle_width / 2`` for aisle ``j``; the residual corrects
  ``y``. The aisle width is measured in an aisle (the two lines beside the
  robot), the pitch in a headland (between the middles of two aisles seen
  whole), starting from ``pitch``.
- **Along the rows**: where the lines near the robot end together is a bed
  end. The first sighting of each end (the start side, the far side) is
  remembered as a landmark (sightings that agree; from afar, from places
  ``end_travel`` m apart: a bed end stays put while the robot drives on); later sightings
  correct ``x``.

The frame ("rows frame") is fixed at the first scan: ``x`` along the rows,
0 at the start, positive the way the robot faced; ``y`` to the left, 0 on the
start aisle's centre line; heading 0 along +x. Aisle ``j`` (0 the start
aisle, counting to the right) is centred on ``y = -j * pitch``.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from rowpilot.estimation.odometry import arc
from rowpilot.estimation.plantlines import PlantLines, median
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel

__all__ = ["Pose", "Lattice", "Localiser", "rows_lines", "aisle_pair_pitch"]

#: (offset across, points, start along, end along) of a plant line in the rows frame, centred on the robot.
RowsLine = tuple[float, int, float, float]


class Pose(NamedTuple):
    x: float  # m along the rows from the start
    y: float  # m to the left of the start aisle's centre line
    heading: float  # rad, -pi..pi, 0 = along +x


class Lattice(NamedTuple):
    """What the localiser has learnt of the field (None: not seen yet)."""

    aisle_width: float  # m, plant line to plant line across an aisle
    pitch: float  # m, aisle centre to aisle centre
    x_lo: float | None  # x of the bed ends where the beds begin behind the start (the start side)
    x_hi: float | None  # x of the far bed ends


def rows_lines(found: PlantLines, heading: float) -> tuple[float, list[RowsLine]]:
    """The heading the lines measure (the one nearest ``heading``) and the lines in the rows frame.

    The lines run along the rows' +x; in the robot frame they run at
    ``found.direction``, so the robot's heading is ``-direction`` give or
    take half a turn (lines have no sense): the one nearest the estimate.
    Turned by it, a line's offset and extent are the rows frame's, less the
    robot's own ``y`` and ``x``.
    """
    half_turns = round((heading + found.direction) / math.pi)
    measured = math.pi * half_turns - found.direction
    if half_turns % 2:  # the robot faces -x: the lines' left is the rows frame's right
        return measured, [(-ln.offset, ln.n, -ln.far, -ln.near) for ln in found.lines]
    return measured, [(ln.offset, ln.n, ln.near, ln.far) for ln in found.lines]


def aisle_pair_pitch(lines: list[float], aisle_width: float | None, tol: float = 0.08,
                     trusted: list[bool] | None = None) -> float | None:
    """Median distance between the middles of two neighbouring aisles in ``lines`` (sorted offsets, m).

    An aisle is two consecutive lines ``aisle_width`` (within ``tol``) apart; two aisles are
    neighbours when one bed (a gap of 0.3-2.0 m) lies between them. Only four lines in a row
    that are all ``trusted`` (seen well enough) count: a line left out between them would make
    a bed and an aisle look like one bed. A line not seen at all does the same, and where a bed
    is as wide as an aisle (within ``tol``) the four lines round it still look like two aisles
    and a bed: a "bed" as wide as the two "aisles" together (within ``2 * tol``) is such a
    line missed, and counts for nothing (on 0.75 m aisles and 0.8 m beds it measured 2.32 m
    for 1.55, and the lattice it pulled ``y`` to slid the localiser half a pitch across).
    None when no such pair is seen.
    """
    if aisle_width is None or len(lines) < 4:
        return None
    ok = trusted if trusted is not None else [True] * len(lines)
    g = [b - a for a, b in zip(lines, lines[1:])]
    found = [0.5 * (lines[i + 2] + lines[i + 3]) - 0.5 * (lines[i] + lines[i + 1]) for i in range(len(lines) - 3)
             if all(ok[i:i + 4])
             and abs(g[i] - aisle_width) < tol and abs(g[i + 2] - aisle_width) < tol and 0.3 < g[i + 1] < 2.0
             and abs(g[i + 1] - g[i] - g[i + 2]) >= 2 * tol]
    found = [p for p in found if 0.7 < p < 3.2]
    return median(found) if found else None


def _beside(offsets: list[float]) -> tuple[float, float] | None:
    """The nearest line offsets left (> 0) and right (< 0) of the robot, or None without one either side."""
    left = [v for v in offsets if v > 0]
    right = [v for v in offsets if v < 0]
    return (min(left), max(right)) if left and right else None


class Localiser:
    """The pose in the rows frame, predicted from the motor commands and corrected by each scan's lines.

    ``predict(dt, command)`` every tick; ``fix(lines)`` once per scan. The
    gains are the fraction of each measured error corrected per scan.
    Skid steering turns less than the treads say: the ratio (``turn_scale``)
    is learnt from the heading corrections of turns.
    """

    #: A turn by hand (rad) past which "the shorter way" is unsure: a person facing the robot along
    #: an aisle from across it may turn either way.
    SURE_TURN = math.radians(50.0)
    #: m a bed end may lie past the landmark (ragged ends) when the lines are fitted between the ends.
    END_SLACK = 0.5
    #: The share of the pitch past which a turn's measure is a change to confirm (learn_pitch).
    PITCH_JUMP = 0.1
    #: The share within which two turns' measures of such a change agree.
    PITCH_AGREE = 0.05

    def __init__(self, robot: RobotModel = DEFAULT_ROBOT, pitch: float = 1.7, heading_gain: float = 1.0,
                 lateral_gain: float = 0.4, along_gain: float = 0.3, end_reach: float = 1.5,
                 min_points: int = 8, min_span: float = 0.3, end_travel: float = 0.15) -> None:
        if pitch <= 0:
            raise ValueError("pitch must be > 0")
        self.robot = robot
        self.pitch0 = float(pitch)
        self.heading_gain, self.lateral_gain, self.along_gain = heading_gain, lateral_gain, along_gain
        self.end_reach, self.end_travel = end_reach, end_travel
        self.min_points, self.min_span = min_points, min_span
        self.reset()

    def reset(self) -> None:
        self.x = self.y = self.heading = 0.0
        self.started = False  # the first fix sets the frame
        self.aisle_width: float | None = None
        self.pitch = self.pitch0
        self.x_lo: float | None = None
        self.x_hi: float | None = None
        self.turn_scale = 1.0
        self._pitch_taken: float | None = None  # the last turn's measure of the pitch taken
        self._pitch_held: tuple[float, float] | None = None  # a measure far off it, and its turn
        self._quality: dict[str, float] = {}  # per landmark: how far along it was sighted from
        self._pending: dict[str, list[tuple[float, float]]] = {}  # per end not yet a landmark: (x seen, robot's x)
        self._fixes = 0
        self._odo = 0.0  # the heading by dead reckoning alone, never corrected: the turn between two fixes
        self._odo_at_fix = 0.0
        self._vw_key: Any = None  # what the speeds (v, w) were worked out from
        self._vw = (0.0, 0.0)
        self._moved_across = False  # moved by hand (moved()): y not yet found again on the lattice
        self._moved_from: float | None = None  # and the rows' direction in the robot frame before it
        self._moved_along = False  # nor x against a bed end it knows

    def moved(self, direction: float | None = None, aisle: int | None = None) -> None:
        """The robot may have been moved by hand (a call for help answered): find the pose afresh on what it knows.

        ``direction`` is the rows' direction in the robot frame (the lines'
        ``direction``) of the last scan before: a person turning the robot
        to face along an aisle turns it the shorter way, so the heading's
        half turn (which the lines alone do not tell) is taken as the
        turn between that and the first scan after, within a quarter turn.
        A turn of more than :attr:`SURE_TURN` (the robot stood across the
        rows, as in a headland) may have gone either way: there the half
        turn is the one whose lines fit between the bed ends it knows
        nearer where it was (a person carries it to the nearest aisle).

        The lattice (aisle width, pitch, bed ends) is the field's and stays;
        the pose is dead reckoning's, which a lift does not tell. The next
        fixes take ``y`` from the lines beside onto the nearest aisle of the
        lattice, whole (not a fraction, and within half a pitch rather than
        the usual tolerance), and ``x`` from the first bed end seen near,
        whole, however far from the estimate. Bed-end sightings not yet a
        landmark are dropped (some were made before the move), and the turn
        ratio learns nothing from the move's turn.

        ``aisle``, when given, is the aisle the robot was put in (a call for
        help asked for it, maybe aisles away): ``y`` starts from that
        aisle's middle, so the fixes find it on that aisle.
        """
        self._pending.clear()
        if aisle is not None and self.started:
            self.y = -aisle * self.pitch
        self._odo_at_fix = self._odo
        self._moved_across = self._moved_along = self.started
        self._moved_from = direction if self.started else None

    @property
    def pose(self) -> Pose:
        return Pose(self.x, self.y, self.heading)

    @property
    def lattice(self) -> Lattice:
        return Lattice(self.aisle_width or 0.0, self.pitch, self.x_lo, self.x_hi)

    @property
    def aisle(self) -> int:
        """The nearest aisle's index: 0 the start aisle, counting to the right."""
        return int(round(-self.y / self.pitch))

    # -- dead reckoning --------------------------------------------------------
    def predict(self, dt: float, command: Any) -> None:
        """Integrate ``dt`` s at the tread speeds the servo ``command`` (left, right) gives (after the first fix)."""
        if not self.started:
            return
        # The command changes a few times a second, the ratio at a fix: (v, w) kept for what they come from.
        key = (command, self.turn_scale)
        if key != self._vw_key:
            vl, vr = self.robot.tread_speeds(command)
            self._vw = (0.5 * (vl + vr), (vr - vl) / self.robot.track_width * self.turn_scale)
            self._vw_key = key
        v, w = self._vw
        self.x, self.y, self.heading = arc(self.x, self.y, self.heading, v, w, dt)
        self._odo += w * dt

    # -- corrections from a scan ----------------------------------------------
    def fix(self, found: PlantLines) -> bool:
        """Correct the estimate from one scan's lines; False when they say nothing (no line)."""
        if not found.found:
            return False
        measured, lines = rows_lines(found, self.heading)
        good = self._good(lines)
        if not good:
            return False
        if not self.started:
            self._start(measured, good)
            return True
        if self._moved_from is not None:
            # Moved by hand: turned the shorter way to face along the rows (moved()'s docstring), or
            # where that way is unsure (near a quarter turn), the half turn the bed ends tell.
            turn = math.remainder(self._moved_from - found.direction, math.pi)
            self.heading = math.remainder(self.heading + turn, math.tau)
            flipped = math.remainder(self.heading + math.pi, math.tau)
            if abs(turn) > self.SURE_TURN and self._farther(found, self.heading) > \
                    self._farther(found, flipped) + self.END_SLACK:
                self.heading = flipped
            elif self._end_says_flip(found, flipped):
                # A bed end seen near, behind or ahead, says more than the scan before the lift: facing the
                # wrong way it is the other end's, the field's length off. Real field 46: stood across the
                # rows beside a crate, the scan before read the crate and headland as rows along the
                # robot, and the put-back was taken as facing the far end (x 19.4 m for 0.6).
                self.heading = flipped
            self._moved_from = None
            measured, lines = rows_lines(found, self.heading)
            good = self._good(lines)
        correction = math.remainder(measured - self.heading, math.tau)
        turned = math.remainder(self._odo - self._odo_at_fix, math.tau)  # odometry's turn since the last fix
        self._odo_at_fix = self._odo
        if abs(turned) > math.radians(2.0):
            ratio = (turned + correction) / turned
            self.turn_scale = min(1.1, max(0.5, self.turn_scale + 0.05 * (ratio - self.turn_scale)))
        self.heading = math.remainder(self.heading + self.heading_gain * correction, math.tau)
        near = [ln for ln in good if abs(ln[0]) < 1.6]
        self._correct_across(near)
        if abs(correction) > math.radians(1.0):
            return True
        # Widths and ends only when the scan lines up with the estimate (a tilted one merges and splits
        # lines) and from a scan of a whole turn with returns all round (a headland leaves many without).
        if found.points < 120:
            return True
        # The lattice changes slowly: its widths, and x against a bed end it knows, every third fix. A bed end
        # not seen before is looked for at every one (three sightings that agree make it a landmark).
        self._fixes += 1
        third = self._fixes % 3 == 0
        if third:
            self._measure_widths(good, lines)
        self._correct_along([ln for ln in near if ln[1] >= 20], correct=third or self._moved_along)
        return True

    def _good(self, lines: list[RowsLine]) -> list[RowsLine]:
        """The lines seen well enough to correct from: ``min_points`` points over ``min_span`` m."""
        return [ln for ln in lines if ln[1] >= self.min_points and ln[3] - ln[2] >= self.min_span]

    def _end_says_flip(self, found: PlantLines, flipped: float) -> bool:
        """Whether a bed end seen near puts the robot, facing as it does, more than twice (and END_SLACK) as far
        from its estimate as it does facing ``flipped``: both ways on a landmark it knows (an end not yet
        a landmark tells nothing: the estimate may be off along by metres, it is the end seen that tells)."""
        here, there = self._jump_by_end(found, self.heading), self._jump_by_end(found, flipped)
        return here is not None and there is not None and here > 2.0 * there + self.END_SLACK

    def _jump_by_end(self, found: PlantLines, heading: float) -> float | None:
        """How far (m) a bed end the lines, seen facing ``heading``, show near (as :meth:`_correct_along` finds
        one) would move the estimate's ``x`` to put it on the landmark it knows; None with no such end."""
        _, lines = rows_lines(found, heading)
        near = [ln for ln in self._good(lines) if abs(ln[0]) < 1.6 and ln[1] >= 20]
        jump = None
        for which, at in self._ends_seen(near):
            mark = getattr(self, which)
            if mark is not None and abs(at) < self.end_reach / 2:
                jump = max(jump or 0.0, abs(mark - (self.x + at)))
        return jump

    def _ends_seen(self, near: list[RowsLine]) -> list[tuple[str, float]]:
        """Bed ends where two or more of the lines ``near`` end within ``end_reach`` of the robot, together:
        ("x_lo", m along from the robot) where the lines begin, ("x_hi", ...) where they end."""
        reach = self.end_reach
        starts = [lo for v, n, lo, hi in near if -reach < lo < reach]  # lines begin here: the beds go on in +x
        ends = [hi for v, n, lo, hi in near if -reach < hi < reach]  # lines end here
        seen = []
        for found, which in ((starts, "x_lo"), (ends, "x_hi")):
            if len(found) < 2:
                continue
            found.sort()
            if found[-1] - found[0] > 0.3 and len(found) < 3:
                continue  # two lines that do not end together: a gap, not a bed end
            seen.append((which, median(found)))
        return seen

    def _farther(self, found: PlantLines, heading: float) -> float:
        """How far (m) the estimate's ``x`` lies from every ``x`` at which the lines, seen facing ``heading``,
        fit between the bed ends it knows (0: they fit where it is; 0 too with no bed end known)."""
        _, lines = rows_lines(found, heading)
        good = self._good(lines)
        if not good:
            return 0.0
        lo = -math.inf if self.x_lo is None else self.x_lo - self.END_SLACK - min(ln[2] for ln in good)
        hi = math.inf if self.x_hi is None else self.x_hi + self.END_SLACK - max(ln[3] for ln in good)
        return max(lo - self.x, self.x - hi, 0.0)

    def learn_pitch(self, measured: float, gain: float = 0.2, turn: float | None = None) -> None:
        """Take a pitch measured across a headland (a turn's map: the next aisle's middle from this one's).

        ``y`` is scaled with the pitch about the start aisle's middle: it was
        matched to the old lattice, so the aisle it is in stays the same
        (``y`` of an aisle K away from the start is K pitches). Measurements
        outside what a field can be (0.7 to 3.2 m, more than an aisle) are dropped.

        ``turn`` names the turn measuring (its map's ``started``). Once a
        turn's measure has been taken, one more than :attr:`PITCH_JUMP` off
        the last measure taken is taken only when a measure of another turn
        agrees with it (within :attr:`PITCH_AGREE`): one map's stray line (MuJoCo
        terrain_across_6 seed 3: a line on the slope read as an aisle's
        edge, 1.39 m for 1.70) would else scale ``y`` 18 % for the rest of
        the run, and the trip home stopped 0.7 m short of home.
        """
        if not 0.7 < measured < 3.2 or (self.aisle_width is not None and measured < self.aisle_width + 0.2):
            return
        if turn is not None:
            taken, held = self._pitch_taken, self._pitch_held
            if taken is not None and abs(measured - taken) > self.PITCH_JUMP * taken:
                if held is None or held[1] == turn or abs(measured - held[0]) > self.PITCH_AGREE * held[0]:
                    self._pitch_held = (measured, turn)  # a turn's stray, or the first sign of a change
                    return
            self._pitch_taken, self._pitch_held = measured, None
        new = self.pitch + gain * (measured - self.pitch)
        self.y *= new / self.pitch
        self.pitch = new

    def _start(self, heading: float, lines: list[RowsLine]) -> None:
        """The first scan fixes the frame: heading along the rows, y = 0 midway between the two lines beside."""
        beside = _beside([v for v, *_ in lines])
        self.heading = heading
        if beside is not None:
            cl, cr = beside
            if 0.4 < cl - cr < 1.6:
                self.aisle_width = cl - cr
                self.y = -(cl + cr) / 2.0
        self.started = True
        self._odo_at_fix = self._odo
        self._correct_along([ln for ln in lines if abs(ln[0]) < 1.6])

    def _in_rows(self) -> bool:
        lo, hi = self.x_lo, self.x_hi
        return (lo is None or self.x > lo + 0.3) and (hi is None or self.x < hi - 0.3)

    def _measure_widths(self, good: list[RowsLine], lines: list[RowsLine]) -> None:
        """The aisle width from the good lines beside the robot; the pitch from every line of the scan."""
        beside = _beside([v for v, *_ in good])
        if beside is not None and self._in_rows():
            w = beside[0] - beside[1]
            if self.aisle_width is None:
                if 0.4 < w < 1.6:
                    self.aisle_width = w
            elif abs(w - self.aisle_width) < 0.15:
                self.aisle_width += 0.2 * (w - self.aisle_width)
        # The pitch, from a headland: the distance between the middles of two neighbouring aisles,
        # each seen whole (its two lines one aisle's width apart). Only aisle-facing edges are
        # used: a bed's far edge seen across its end is seen short by a plant's radius (a single
        # plant shows its near side), which made bed + aisle gaps 0.2 m short on plants.yaml.
        # Only lines seen along half a metre or more: a crate's side is a short line too.
        seen = sorted((v, hi - lo >= 0.45 and n >= 10) for v, n, lo, hi in lines)
        pitch = None if self._in_rows() else aisle_pair_pitch([v for v, _ in seen], self.aisle_width,
                                                                trusted=[t for _, t in seen])
        if pitch is not None:
            self.pitch += 0.2 * (pitch - self.pitch)

    def _correct_across(self, near: list[RowsLine]) -> None:
        if self.aisle_width is None or not near:
            return
        half, p = self.aisle_width / 2.0, self.pitch
        tol = max(0.12, min(0.25, 0.3 * min(self.aisle_width, p - self.aisle_width)))
        gain = self.lateral_gain
        if self._moved_across:  # moved by hand: the nearest aisle of the lattice, whole
            if self._snap_to_aisle(near):
                return
            tol, gain = 0.5 * min(self.aisle_width, p - self.aisle_width), 1.0
        res = []
        for v, *_ in near:
            yy = self.y + v
            best = None
            for side in (1.0, -1.0):
                j = round((side * half - yy) / p)
                e = yy - (-j * p + side * half)
                if best is None or abs(e) < abs(best):
                    best = e
            if best is not None and abs(best) < tol:
                res.append(best)
        if res:
            self.y -= gain * median(res)
            self._moved_across = False

    def _snap_to_aisle(self, near: list[RowsLine]) -> bool:
        """Moved by hand: ``y`` onto the aisle middle nearest the middle of the two lines beside the robot.

        A person puts the robot down in an aisle, so the two lines beside it
        are one aisle's (their gap its width) and their middle is its
        middle. Matching line by line cannot tell that where beds are about
        as wide as aisles: every line then lies near some line of the
        lattice half a pitch away too, and ``y`` settled on a bed's middle.
        False (nothing done) without a line either side an aisle's width apart.
        """
        assert self.aisle_width is not None
        beside = _beside([v for v, *_ in near])
        if beside is None:
            return False
        cl, cr = beside
        if abs(cl - cr - self.aisle_width) > 0.25 * self.aisle_width:
            return False
        middle = self.y + 0.5 * (cl + cr)
        self.y -= middle + round(-middle / self.pitch) * self.pitch
        self._moved_across = False
        return True

    def _correct_along(self, near: list[RowsLine], correct: bool = True) -> None:
        """Bed ends: where two or more lines near the robot end within ``end_reach`` of it, together.

        The points of a line thin out with distance along it, so an end seen
        from afar is seen short: each landmark keeps its nearest sighting,
        and only sightings within ``end_reach / 2`` correct ``x``. With
        ``correct`` false, only ends not yet landmarks are looked for.
        """
        reach = self.end_reach
        for which, at in self._ends_seen(near):
            seen = self.x + at
            mark = getattr(self, which)
            if mark is not None and not correct:
                continue
            quality = self._quality.get(which, math.inf)
            if self._moved_along and mark is not None and abs(at) < reach / 2:
                # Moved by hand: the bed end it knows, seen near, tells x whatever dead reckoning says.
                self.x += mark - seen
                self._moved_along = False
                continue
            if mark is not None and abs(seen - mark) >= 1.5:
                continue  # not this end
            if abs(at) < reach / 2 and mark is not None:
                self.x += self.along_gain * (mark - seen)
                seen = self.x + at
            if mark is None:
                # A new landmark only from sightings that agree, fix after fix (not a gap's edge,
                # not a tilted scan), and a far end well beyond the start side's.
                if which == "x_hi" and self.x_lo is not None and seen < self.x_lo + 3.0:
                    continue
                # Seen from afar (beyond ``end_reach / 2``), also from places along that differ
                # (``end_travel``): a bed end stays where it is while the robot drives on, but where the
                # straight fit of a curved row's lines stops (the row bends away from a straight line,
                # 1.4 m on at the fields' tightest 25 m radius) moves with the robot, the same way ahead
                # scan after scan. Nearer, a row that bends away that soon is no field's.
                pending = self._pending.setdefault(which, [])
                pending.append((seen, self.x))
                agree = [(s, x) for s, x in pending[-12:] if abs(s - seen) <= 0.05]
                travel = max(x for _, x in agree) - min(x for _, x in agree)
                if len(agree) < 3 or (abs(at) > reach / 2 and travel < self.end_travel):
                    continue
                seen = median([s for s, _ in agree])
            if abs(at) < quality:
                # A nearer sighting than the one the landmark has: it is the better figure.
                setattr(self, which, seen if mark is None else mark + 0.5 * (seen - mark))
                self._quality[which] = abs(at)
