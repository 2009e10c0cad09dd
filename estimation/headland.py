"""The headland frame: where the robot is against the bed ends during a turn, and where the next aisle is.

No timed arc: a headland turn keeps a pose in a frame fixed to the field and
corrects it from what the LIDAR sees every scan. The frame's ``s`` axis runs
along the rows in the direction the robot was driving (0 at the bed ends,
positive into the headland), ``c`` across them (0 on the middle of the aisle
just left, positive to the left), and ``psi`` is the robot's heading in it
(0 along +s, positive to the left).

- **Prediction** by the goals asked (dead reckoning), tick by tick.
- **Correction** by the plant lines of each scan (the one finder's,
  ``estimation/plantlines.py``): the lines run along ``s``, so their
  direction is the heading error; their ends (the bed ends, at ``s = 0``)
  the error along ``s``; their offsets from the map the error across. Slip,
  skid and acceleration limits change how far a goal drives, not what the
  lines are, so they are corrected away.
- **The map**: the lines' across positions, measured (and extended as the
  robot sees farther). The next aisle is the first corridor beyond the
  current aisle's own line on the turn side that is an aisle wide: its
  middle is the target, so the aisle pitch is measured, not assumed. No line
  where the next aisle's would be seen: this was the last aisle.

The leaves of the turn (``behaviours/turning.py``) share the pose and the
map through the blackboard (``/turn/pose``, ``/turn/map``); the tree says
which phase runs (``trees/field_turn.yaml``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from rowpilot.estimation.localiser import Lattice
from rowpilot.estimation.masks import any_set
from rowpilot.estimation.plantlines import AisleFit, PlantLines, median
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel
from rowpilot.core.values import Goals

__all__ = ["HeadlandPose", "HeadlandMap", "HeadlandFrame", "to_frame", "beyond_bed_ends", "view_blocked", "open_beyond",
           "places_open", "ends_beyond", "MIN_AISLE", "MAX_AISLE"]

#: A corridor narrower than this is no aisle (an object's two sides), m.
MIN_AISLE = 0.6
#: Nor is one wider than this (a bed and an aisle together, a line not seen between), m.
MAX_AISLE = 1.5
#: How far (a share of the aisle width measured before the turn) the first aisle beyond may differ from it
#: and still measure the pitch: canopies' edges vary by a few cm, single plants seen across a bed's end show
#: their far side (0.24 m wider on real field 176); an aisle of a stray line differs by more.
PITCH_PAIR_TOL = 0.4


class HeadlandPose(NamedTuple):
    """The robot in the headland frame: ``s`` m out of the bed ends, ``c`` m left of the aisle left, heading ``psi`` rad."""

    s: float
    c: float
    psi: float


class HeadlandMap(NamedTuple):
    """What the turn knows of the field: the plant lines across, and the next aisle on the turn side."""

    side: int  # +1: the next aisle is to the left (c > 0), -1 to the right
    width: float  # m, the aisle width measured before the turn
    lines: tuple[float, ...]  # across positions of the plant lines seen, m, sorted
    target: float | None  # across position of the next aisle's middle (provisional until its far line shows)
    found: bool  # the next aisle's two lines are both seen (else the target is half a width beyond its near one)
    last: float  # across position of the last line seen beyond the current aisle on the turn side
    started: float  # clock time the turn's frame was made (a leaf that keeps state for one turn keys on it)
    doubtful: bool = False  # the row's two line ends disagreed at the start (which was the bed end was a choice)
    more: bool = False  # an earlier turn saw the lines of an aisle beyond the last line seen on the turn side
    pitch: float | None = None  # m from the current aisle's middle to the next one's, both its lines seen (else None)
    open_behind: int = 0  # scans of this turn that saw open ground where a line beyond the far side's bed would be
    ends_seen: int = 0  # scans of this turn whose plant lines' ends agreed on the bed ends (the frame's s measured)
    out: float | None = None  # the localiser's heading (rows frame) as the turn began: which way the robot left its aisle
    aisle: int | None = None  # the localiser's aisle as the turn began: the aisle it left
    skip: int = 0  # aisles on the turn side it passes over (done already) to the next aisle


def to_frame(pose: HeadlandPose, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Robot-frame points ((2, n), m) as (s, c) arrays in the headland frame."""
    x, y = points
    cp, sp = math.cos(pose.psi), math.sin(pose.psi)
    return pose.s + cp * x - sp * y, pose.c + sp * x + cp * y


class HeadlandFrame:
    """The turn's estimator: start it at a row end, predict it every tick, correct it every scan (module docstring)."""

    def __init__(self, robot: RobotModel = DEFAULT_ROBOT, min_aisle: float = MIN_AISLE, max_aisle: float = MAX_AISLE,
                 min_points: int = 5, min_span: float = 0.3) -> None:
        self.robot = robot
        self.min_aisle, self.max_aisle = min_aisle, max_aisle
        self.min_points, self.min_span = min_points, min_span
        # Plant lines seen across, every turn of the mission: y in the localiser's rows frame, in pitches of its
        # lattice (y / pitch). The localiser scales y with each pitch it learns, or pulls y onto the new lattice
        # (the aisle it is in stays), so a line kept in metres would slide across the field by y times the pitch's
        # change (0.3 m, 5 aisles out, on terrain_bumps_4 in MuJoCo).
        self.seen: list[float] = []
        self.more = False
        self.start(None, 1, 0.5, 0.0)

    # -- the frame ----------------------------------------------------------------
    def start(self, fit: AisleFit | None, next_turn: int, lane: float, now: float, beyond: float | None = None,
              agree: float = 0.3, out: float | None = None, aisle: int | None = None, skip: int = 0) -> None:
        """Make the frame from the row fit at a row end (the lines behind the robot); ``next_turn`` +1: right.

        ``beyond`` is how far the robot is out of this side's bed ends by the
        localiser (its bed end landmark: None when it has none). When the two
        lines' ends differ by more than ``agree`` m, one of them is not the
        bed end: a gap ends a line early, something in line with a plant line
        (a crate over the bed end) carries it on. With no landmark the
        farther end is taken (gaps are the commoner); with one, the end that
        agrees with it (``ends_doubtful`` records the disagreement). ``out``
        and ``aisle`` are the localiser's heading and aisle as the turn begins
        (kept in the map: a robot put back in an aisle goes on to the side
        the turn went, from the aisle it is in). ``skip`` aisles on the turn
        side are passed over (done already: a robot put back in an aisle
        during a turn back goes on past them, as that turn would have).
        """
        self.out, self.aisle = out, aisle
        self.s = self.c = self.psi = 0.0
        self.side = -1 if next_turn > 0 else 1
        self.lines: list[float] = []
        self.width = fit.width if fit is not None else 0.9
        self.target: float | None = None
        self.found = False
        self.pitch: float | None = None
        self.last = self.side * 0.5 * self.width
        self.started = now
        self.skip = max(0, int(skip))  # aisles on the turn side to pass over (turn_back's, or kept at a put-back)
        self.ends_doubtful = False  # the row's two line ends disagreed (start's docstring)
        self.open_behind = 0  # scans that saw open ground beyond the bed the other way (look_behind)
        self.ends_seen = 0  # scans whose line ends agreed on the bed ends (correct)
        self.more_open = 0  # scans in a row that saw open ground where the remembered lines beyond would be
        self.behind_closed = False  # something was seen there: no open ground, whatever later scans miss
        ends = [] if fit is None else [e for e in (fit.left_end, fit.right_end) if e is not None]
        middle = None if fit is None else fit.middle()
        if not ends or middle is None:
            # No line left beside (something in line with a plant line carried the run-out on):
            # start from the localiser's bed end, else the lane; the bed ends and plant lines
            # correct the pose from the first scan.
            self.s = lane if beyond is None else beyond
            self.ends_doubtful = True
            return
        far = max(ends)  # a gap can end one line early; the bed end is then the farther end
        if max(ends) - min(ends) > agree:
            self.ends_doubtful = True
            if beyond is not None:
                far = min(ends, key=lambda e: abs(-e - beyond))
        self.s = -far
        self.c = -middle
        self.psi = -fit.heading  # type: ignore[union-attr]

    def turn_back(self, skip: int, now: float) -> None:
        """Turn to the other side of the frame, past ``skip`` aisles there (done already), to the one beyond.

        The field's end was found on this side: the aisles the other side of
        where the robot started remain. The frame and its map are kept (the
        aisles between are in it, or show as the robot drives back).
        """
        self.side = -self.side
        self.skip = max(0, int(skip))
        self.started = now  # a new turn for the phases' leaves that keep state for one
        self.plan()

    @property
    def pose(self) -> HeadlandPose:
        return HeadlandPose(self.s, self.c, self.psi)

    @property
    def map(self) -> HeadlandMap:
        return HeadlandMap(self.side, self.width, tuple(self.lines), self.target, self.found, self.last, self.started,
                           self.ends_doubtful, self.more, self.pitch, self.open_behind, self.ends_seen, self.out,
                           self.aisle, self.skip)

    def predict(self, goals: Goals, dt: float) -> None:
        """Dead-reckon ``dt`` s at what the goals ask of the robot model (the midpoint heading of the arc)."""
        v, w = self.robot.motion(goals)
        self.s += v * dt * math.cos(self.psi + 0.5 * w * dt)
        self.c += v * dt * math.sin(self.psi + 0.5 * w * dt)
        self.psi += w * dt

    # -- corrections from a scan ------------------------------------------------------
    def bed_lines(self, found: PlantLines) -> list[tuple[float, float, int, float]]:
        """The lines of a scan on the bed side, in the frame: (across c, end s, points, span along)."""
        k = round((self.psi + found.direction) / math.pi)
        flip = -1.0 if k % 2 else 1.0  # the lines' sense in the robot frame is -s: their left is -c
        out = []
        for ln in found.lines:
            c = self.c + flip * ln.offset
            lo, hi = (self.s - ln.far, self.s - ln.near) if flip < 0 else (self.s + ln.near, self.s + ln.far)
            if hi > -2.5 and lo < 0.08:  # some of it beside or behind the robot on the bed side of the bed ends
                out.append((c, min(hi, 0.08), ln.n, hi - lo))  # its end on the bed side
        return out

    def correct(self, found: PlantLines) -> None:
        """Correct the pose from the plant lines on the bed side; extend the map."""
        if not found.found:
            return
        # Heading: the lines run along s, at psi + direction in the frame: any departure is the heading's error.
        long = [ln for ln in found.lines if ln.n >= self.min_points and ln.span > self.min_span]
        if long and self.bed_lines(found._replace(lines=tuple(long))):
            self.psi -= math.remainder(self.psi + found.direction, math.pi)
        lines = self.bed_lines(found)
        if not lines:
            return
        # Along: the line ends lie at s = 0 (only ends near it: a line seen from afar may show no end).
        # The median over the lines seen: one line cut short by a gap, or an object in line
        # with one, is outvoted by the others. Used only when three or more line ends agree:
        # single plants with the last ones missing end lines anywhere in the last metre.
        near_end = [end for _, end, _, _ in lines if -0.8 < end < 0.8]
        if len(near_end) >= 3:
            med = median(near_end)
            if sum(abs(e - med) < 0.1 for e in near_end) >= 3:
                self.s -= 0.3 * med
                self.ends_seen += 1
        # Across: offsets from the map.
        if self.lines:
            offsets = []
            for c, *_ in lines:
                nearest = min(self.lines, key=lambda m: abs(m - c))
                if abs(nearest - c) < 0.2:
                    offsets.append(c - nearest)
            if offsets:
                self.c -= 0.5 * median(offsets)
        for c, *_ in lines:
            if all(abs(c - m) >= 0.3 for m in self.lines):  # close enough for a new entry; corrected next scan
                self.lines.append(c)
        self.lines.sort()
        self.plan()

    def look_behind(self, points: np.ndarray | None) -> None:
        """Count this scan for or against open ground beyond the bed on the side away from the turn (``open_beyond``).

        One scan with something there closes it for the turn: sparse plants
        missed by one scan are seen by another, open ground never shows.
        """
        if self.behind_closed or points is None:
            return
        seen = open_beyond(self.pose, self.map, points)
        if seen is False:
            self.behind_closed, self.open_behind = True, 0
        elif seen:
            self.open_behind += 1

    # -- the mission's memory of lines across, between turns ----------------------------
    def _to_rows(self, estimate: tuple[float, float, float]) -> tuple[float, float]:
        """(y of this frame's c = 0 in the rows frame, +1 or -1: the sense of c along y), from the localiser's pose."""
        _, y, heading = estimate
        sense = 1.0 if math.cos(heading - self.psi) >= 0 else -1.0  # the frame's +s along the rows' +x, or -x
        return y - sense * self.c, sense

    def remember(self, estimate: tuple[float, float, float] | None, points: np.ndarray | None = None,
                 merge: float = 0.3, sight: float = 2.6, confirm: int = 3, pitch: float = 1.0) -> None:
        """Keep this turn's lines across for the turns after it (in the rows frame); ``more`` for this one.

        A turn's map starts empty at each row end; what earlier turns saw
        beyond the last line this one has seen on its side says the field
        goes on there (``aisle_seen_beyond``). The memory is placed by the
        localiser's ``y``, kept in its lattice's ``pitch`` (the localiser's
        now: y / pitch stays put when it learns a pitch; 1.0 keeps metres).
        That ``y`` can be off (by half a pitch where a bed is as wide as an
        aisle, the lattice then nearly repeating every half pitch):
        ``confirm`` scans in a row of this turn (``points``) that see open
        ground where those remembered lines would end, within ``sight`` m,
        outweigh it (``places_open``); something seen there, and it holds
        again.
        """
        if estimate is None:
            return
        y0, sense = self._to_rows(estimate)
        for c in self.lines:
            y = y0 + sense * c
            if all(abs(y - m * pitch) >= merge for m in self.seen):
                self.seen.append(y / pitch)
        places = self.lines_beyond(estimate, pitch=pitch)
        if not places:
            self.more, self.more_open = False, 0
            return
        seen = None if points is None else places_open(self.pose, self.map, places, points, sight, merge)
        if seen is False:
            self.more_open = 0
        elif seen:
            self.more_open += 1
        self.more = self.more_open < confirm

    def aisle_seen_beyond(self, estimate: tuple[float, float, float], margin: float = 0.3, reach: float = 3.0,
                          pitch: float = 1.0) -> bool:
        """Whether lines seen in earlier turns show an aisle beyond the last line this turn has seen on its side."""
        return bool(self.lines_beyond(estimate, margin, reach, pitch))

    def lines_beyond(self, estimate: tuple[float, float, float], margin: float = 0.3,
                     reach: float = 3.0, pitch: float = 1.0) -> list[float]:
        """The remembered lines that show an aisle beyond the last line this turn has seen: across, this frame's c.

        Beyond the aisle's own line it takes two an aisle's width apart (a
        bed's far edge, the next aisle's far line: the nearest such pair, as
        :meth:`plan` reads a map; two closer together are not an aisle: in
        MuJoCo a bump that pitched the robot laid its scan plane on a raised
        bed's top, a line along the bed's middle); beyond a bed's far edge,
        one an aisle's width from it (``min_aisle`` to ``max_aisle``: all
        such; nearer is the same bed, a line on its top or its canopy). Only lines ``margin`` m
        beyond and at most ``reach`` m beyond count (the same line,
        re-measured; junk far off). ``pitch`` is the localiser's now (the
        memory is kept in pitches, ``remember``). Empty: no such evidence.
        """
        y0, sense = self._to_rows(estimate)
        side = self.side
        own = side * self.last <= 0.5 * self.width + 0.15
        beyond = sorted(side * (sense * (m * pitch - y0)) - side * self.last for m in self.seen)
        beyond = [d for d in beyond if margin < d <= reach]
        if own:
            near = []
            for a, b in zip(beyond, beyond[1:]):
                if self.min_aisle <= b - a <= self.max_aisle:
                    near = [a, b]
                    break
        else:
            near = [d for d in beyond if self.min_aisle <= d <= self.max_aisle]
        return [self.last + side * d for d in near]

    def plan(self) -> None:
        """The next aisle from the map: the first corridor beyond the current aisle wide enough for one.

        A pair of lines closer than an aisle is an object's two sides (a crate
        beside the aisle's mouth), not a bed's edge and the next aisle's far
        line: skip past it rather than aim half a width beyond its near side.

        The pitch is measured between the lines that face an aisle: this
        aisle's own line on the turn side and the next aisle's far line (a
        bed and an aisle). A bed's far edge, seen from across its end, shows
        its plants' side away from that aisle: single plants' 0.24 m short on
        real field 176, which made the pitch 1.39 m where it is 1.51 m.
        Without the own line seen, from this aisle's middle (the frame's c 0).
        No pitch is measured when the first aisle beyond is not as wide as
        this one (:data:`PITCH_PAIR_TOL`): one of its lines is something
        else. MuJoCo terrain_worst seed 0: a raised bed's top, met by the
        scan plane on the 6 degree slope 0.21 m in from its edge, paired
        with the next aisle's far line as a 1.49 m "aisle" beside a 0.90 m
        one, and the pitch learnt from it (1.41 m for 1.70) put the trip
        home 0.3 m off across.
        """
        side = self.side
        own = 0.5 * self.width + 0.15  # the current aisle's own line on the turn side lies within this
        mine = [m for m in self.lines if 0 < side * m <= own]
        mine_line = max(mine, key=lambda m: side * m) if mine else None
        beyond = sorted((m for m in self.lines if side * m > own), key=lambda m: side * m)
        self.last = beyond[-1] if beyond else side * 0.5 * self.width
        skip, i = self.skip, 0
        self.pitch, first_pair = None, True
        while i + 1 < len(beyond):
            near, far = beyond[i], beyond[i + 1]
            gap = abs(far - near)
            if gap < self.min_aisle:
                i += 1
                continue
            if gap > self.max_aisle:
                break
            if first_pair:  # the first aisle beyond: the lattice's pitch, measured (the localiser's)
                first_pair = False
                if abs(gap - self.width) <= PITCH_PAIR_TOL * self.width:
                    self.pitch = abs(far - mine_line) if mine_line is not None else abs(0.5 * (near + far))
            if skip == 0:
                self.target, self.found = 0.5 * (near + far), True
                return
            skip, i = skip - 1, i + 2  # an aisle passed over (turn_back's): its far line, then a bed
        # Provisional, until the next aisle's far line shows: half the measured width beyond its near line.
        first = beyond[min(i, len(beyond) - 1)] if beyond else None
        self.target = first + side * 0.5 * self.width if first is not None else None
        self.found = False


def beyond_bed_ends(estimate: tuple[float, float, float] | None, lattice: Lattice | None,
                    reach: float = 3.0) -> float | None:
    """How far the robot is out of the nearest bed ends, by the localiser: m, or None when it knows none near.

    ``estimate`` is the localiser's pose (x along the rows), ``lattice`` its
    bed ends' x (the start side's, the far side's). The nearest known one
    counts, when within ``reach`` m (a headland's depth and more): farther
    off, the bed ends here are the other side's, not seen yet.
    """
    if estimate is None or lattice is None:
        return None
    x = estimate[0]
    out = [d for d in ((None if lattice.x_hi is None else x - lattice.x_hi),
                       (None if lattice.x_lo is None else lattice.x_lo - x)) if d is not None]
    if not out:
        return None
    nearest = min(out, key=abs)
    return nearest if abs(nearest) <= reach else None


def view_blocked(pose: HeadlandPose, turn: HeadlandMap, points: np.ndarray, lane: float, clear_of_beds: float = 0.35,
                 half_width: float = 0.25, min_points: int = 5) -> int:
    """Scan points in the headland between the robot and where the next line would be: how many (0: a clear view).

    The headland beyond ``clear_of_beds`` m out of the bed ends (past ragged
    bed ends and canopy), up to a metre beyond the lane, from the robot's
    side (``half_width``) to the place the next line would be: something
    there (a crate, a person) may hide the next aisle. Fewer than
    ``min_points`` points are noise: 0.
    """
    if points is None or points.size == 0:
        return 0
    s, c = to_frame(pose, points)
    rel = turn.side * (c - pose.c)
    reach = turn.side * (turn.last - pose.c) + 1.5
    n = int(np.count_nonzero((s > clear_of_beds) & (s < lane + 1.0) & (rel > half_width) & (rel < reach)))
    return n if n >= min_points else 0


def open_beyond(pose: HeadlandPose, turn: HeadlandMap, points: np.ndarray, sight: float = 2.6, depth: float = 1.6,
                margin: float = 0.15, min_points: int = 1) -> bool | None:
    """Whether this scan shows open ground where the next plant line beyond the far side's bed would be.

    The far side is the one away from the turn (``-turn.side``). Beyond the
    aisle's own line there a bed's far line must have been seen (the one line
    beyond it, within ``MAX_AISLE`` m: farther, a line between was missed);
    the next aisle's far line would lie an aisle width (``turn.width``, as
    measured) beyond it. The place looked at runs from half a width beyond
    the bed's line to an aisle width past where that line would be (the
    next bed: a plant there says as much as one on the line), from
    ``depth`` m into the beds to 0.1 m out of them: bed ends ragged by half
    a metre either way lie up to a metre apart (real field 45: the next
    line's first plant 1.05 m in, the next bed's far line 0.45 m in, both
    missed by a place 0.8 m deep and 0.25 m wide; 4 of 9 aisles and "done").

    Returns None when it cannot tell (no bed line seen there, two or more
    lines beyond the aisle's own, or the line's end would lie beyond
    ``sight`` m of the robot), False when ``min_points`` or more scan points
    lie there (something stands there), True when it is open. One point is
    enough: a ragged bed end seen across the outer bed shows one plant now
    and then (real field 62: one point in every other scan, none in two;
    with two needed, 3 of 6 aisles picked and "done"), and open ground
    shows none; a stray return costs a trip back, a missed side is not picked.
    """
    far = -turn.side
    own = 0.5 * turn.width + margin
    behind = sorted(far * c for c in turn.lines if far * c > own)
    if len(behind) != 1 or behind[0] - 0.5 * turn.width > MAX_AISLE:
        return None
    line = behind[0] + turn.width  # where the next line would be, across (positive: away from the turn side)
    if math.hypot(pose.s + 0.3, line - far * pose.c) > sight:  # its end, 0.3 m into the beds
        return None
    if points is None or points.size == 0:
        return True
    s, c = to_frame(pose, points)
    d = far * c
    n = int(np.count_nonzero((s > -depth) & (s < 0.1) & (d > behind[0] + 0.5 * turn.width) & (d < line + turn.width)))
    return n < min_points


def places_open(pose: HeadlandPose, turn: HeadlandMap, places: list[float], points: np.ndarray, sight: float = 2.6,
                within: float = 0.3, depth: float = 0.8, min_points: int = 2) -> bool | None:
    """Whether this scan shows open ground where plant lines at ``places`` (across, c) would end at the bed ends.

    Each place is looked at ``within`` m either side (no nearer than that
    to the last line seen, ``turn.last``: its own plants), from ``depth`` m
    into the beds to 0.1 m out of them. Returns None when a place's end
    would lie beyond ``sight`` m of the robot (it cannot tell), False when
    ``min_points`` or more scan points lie at one of them (something
    stands there), True when every one is open.
    """
    if not places or any(math.hypot(pose.s + 0.2, c - pose.c) >= sight for c in places):
        return None
    if points is None or points.size == 0:
        return True
    s, c = to_frame(pose, points)
    near = (s > -depth) & (s < 0.1) & (turn.side * (c - turn.last) > within)
    for place in places:
        if int(np.count_nonzero(near & (np.abs(c - place) < within))) >= min_points:
            return False
    return True


def ends_beyond(pose: HeadlandPose, turn: HeadlandMap, points: np.ndarray | None, near: float = MIN_AISLE,
                far: float = MAX_AISLE + 0.3, depth: float = 1.6, out: float = 0.3) -> int:
    """Scan points where the next aisle's lines would end: how many (0: none).

    Across, ``near`` to ``far`` m beyond the last line seen on the turn
    side (``turn.last``): nearer is no next aisle's far line (a corridor
    narrower than ``MIN_AISLE`` is no aisle), but may be the last bed's
    own far line, seen before the turn has it as a line (the MuJoCo world's
    ``terrain_across_3``: 0.4 m beyond, and at 0.35 the count never came to
    the field's end); along, from ``depth`` m
    into the beds to ``out`` m out of them. Dense plants at the bed ends,
    seen end on from the headland, show only their first plant: too few
    points for a line (real field 96: the next aisle's lines 0.2 m out of
    the bed ends, one to three points a scan, none a line; the turn judged
    the field's end, 6 of 8 aisles and "done"). Open ground shows none.
    """
    if points is None or points.size == 0:
        return 0
    s, c = to_frame(pose, points)
    d = turn.side * (c - turn.last)
    return int(np.count_nonzero((s > -depth) & (s < out) & (d > near) & (d < far)))


def next_line_in_sight(pose: HeadlandPose, turn: HeadlandMap, sight: float) -> bool:
    """Whether the next line (within 1.5 m beyond the last one seen) would be within ``sight`` m of the LIDAR."""
    probe = turn.last + turn.side * 1.5
    return math.hypot(pose.s + 0.2, probe - pose.c) < sight


def plan_lane(pose: HeadlandPose, side: int, points: np.ndarray | None, lane: float, current: float,
              until: float | None, headland: float, half_width: float, clearance: float, min_lane: float,
              new_scan: bool = True, tight: float = 0.08, edge: float = 0.1, half_length: float = 0.3,
              reach: float = 1.6, unseen: float = 0.6) -> tuple[float, float | None]:
    """The lane to drive along the headland, and where a detour ends: ``(lane m from the bed ends, until c or None)``.

    The lane is chosen from the free corridors across the headland over the
    stretch the footprint is about to sweep: from its tail (``half_length`` +
    0.15 m behind its middle: beside and just behind count, or a robot
    beside a crate steers back into it) to ``reach`` m ahead. Every scan
    point there, out of the bed ends (``s`` > 0.1) and inside the headland,
    is something to keep clear of, and so, beside the robot, is its shadow
    (``unseen`` m on along the ray: behind a surface seen from beside is not
    known to be free); the gaps between them (and the bed ends and the
    headland's edge, ``headland``) wide enough for the footprint with
    ``tight`` m either side are corridors, each allowing lanes ``clearance``
    off its walls (``min_lane`` from the bed ends, ``edge`` from the
    headland's edge), or only its middle when narrower. The usual lane stays
    when a corridor allows it, else the lane last chosen (``current``: no
    flapping between two ways), else the allowed lane nearest the usual one;
    with no corridor at all a detour under way stays, else the usual lane,
    and ObstacleStop holds the robot until the way clears. One rule for an
    obstacle ahead, beside the robot, a ragged bed end reaching out, or both
    with a way between them.

    ``current`` and ``until`` are the last answer. A detour is kept until the
    robot's middle is past the last point that made it (``side * c >
    until``), and looked at afresh every new scan (``new_scan``).
    """
    if until is not None and side * pose.c > until:
        until, current = None, lane
    if not new_scan or points is None or points.size == 0:
        return current, until
    s, c = to_frame(pose, points)
    near = (s > 0.1) & (s < headland)
    rel = side * (c - pose.c)
    near &= (rel > -(half_length + 0.15)) & (rel < reach)
    if not any_set(near):
        return lane, None
    s, c, rel = s[near], c[near], rel[near]
    # Beside the robot, what stands behind a surface the LIDAR sees is unknown, not free: each point's
    # shadow, ``unseen`` m on along its ray, counts as solid (real field 165: beside a crate only its outer
    # face shows, and a lane inside it looked open). Ahead, the robot will see round it as it comes.
    ds, dc = s - pose.s, c - pose.c
    far = s + np.where(rel < half_length, unseen, 0.0) * ds / np.maximum(np.hypot(ds, dc), 1e-6)
    order = np.argsort(np.minimum(s, far))
    starts = np.minimum(s, far)[order]
    ends = np.maximum.accumulate(np.maximum(s, far)[order])
    lo_walls = np.concatenate(([0.0], ends))
    hi_walls = np.concatenate((starts, [headland]))
    ranges = corridors(lo_walls, hi_walls, 2.0 * (half_width + tight), half_width, clearance, min_lane, edge)
    if not ranges:
        # No room this scan: a detour under way stays (a narrow gap's far side, seen scan by scan, comes
        # and goes by a centimetre: real field 4 flapped between it and the blocked usual lane), else the
        # usual lane, and ObstacleStop holds the robot until the way clears.
        return (current, until) if until is not None else (lane, None)
    if _within(ranges, lane):
        return lane, None
    if until is not None and _within(ranges, current):
        chosen = current
    else:
        chosen = min((min(max(lane, lo), hi) for lo, hi in ranges), key=lambda x: abs(x - lane))
    # Kept till the middle is past what stands between the usual lane and the one chosen.
    band = (s > min(lane, chosen) - half_width - clearance) & (s < max(lane, chosen) + half_width + clearance)
    last = float((side * c[band]).max()) if any_set(band) else side * pose.c
    return chosen, last + half_length + 0.15


def corridors(lo_walls: np.ndarray, hi_walls: np.ndarray, need: float, half_width: float, clearance: float,
              min_lane: float, edge: float) -> list[tuple[float, float]]:
    """The lanes (lo, hi) the gaps from ``lo_walls[i]`` to ``hi_walls[i]`` allow: the bed ends' first, the edge's last.

    A gap narrower than ``need`` allows none; one narrower than the
    clearances (``min_lane`` from the bed ends, ``edge`` from the headland's
    edge, ``clearance`` from anything else) allows only its middle.
    """
    gaps = np.flatnonzero(hi_walls - lo_walls >= need)
    last = lo_walls.size - 1
    out = []
    for i in gaps.tolist():
        a, b = float(lo_walls[i]), float(hi_walls[i])
        lo = min_lane if i == 0 else a + half_width + clearance
        hi = b - half_width - (edge if i == last else clearance)
        out.append((lo, hi) if lo <= hi else (0.5 * (a + b),) * 2)
    return out


def _within(ranges: list[tuple[float, float]], x: float) -> bool:
    return any(lo - 1e-9 <= x <= hi + 1e-9 for lo, hi in ranges)
