"""The field watch: three signs that the mission has lost the field, whatever world or field it runs in.

The field mission steers on what its LIDAR sees and on a pose estimate made
from its own commands and the plant lines. When either is wrong (the ground
slides the robot away on a slope, the scan passes over or under the plants, a
leaf waits for something that never goes) the robot must stop and say so,
never drive on blind and never stand silently. Plain Python, no py_trees: the
leaves of ``behaviours/watch.py`` are its adapters, ``trees/field_watch.yaml``
the wiring.

- :class:`FieldExtent`: what the robot has seen of the field, in the rows
  frame (``estimation/localiser.py``): the outermost plant lines across,
  the bed ends along (the localiser's, else the lines' ends), wherever it has been between two plant
  lines, the start and home. A pose farther beyond it than the
  headland the mission may use is beyond the field's known edge.
- :class:`SightTimer`: seconds since a scan last showed a plant line.
- :class:`ProgressTimer`: seconds the pose estimate has not moved.
- :class:`EndsWithRobot`: whether the plant lines ride along with the
  robot while it drives along them. A plant line stands still on the field,
  so a line seen starting a metre ahead runs beside the robot once it has
  driven that metre; lines that keep starting ahead are not the field's but
  the scan's own horizon (a tilted LIDAR meeting the plants' tops at a fixed
  distance) or a robot that is not moving as its commands say (the treads
  slipping). Either way the scan is not to be trusted.

Nothing here knows a field: the margins are the mission's own parameters
(the headland it may use) and what it has measured (the aisle width).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from rowpilot.estimation.localiser import Lattice, Pose, rows_lines
from rowpilot.estimation.plantlines import Line, PlantLines

__all__ = ["Exit", "Extent", "aisle_lines", "unbroken", "FieldExtent", "SightTimer", "ProgressTimer", "EndsWithRobot", "AisleLength",
           "sees_rows"]


def sees_rows(found: PlantLines | None, min_points: int = 8, min_span: float = 0.3) -> bool:
    """Whether a scan's lines hold one plant line worth the name (``min_points`` points over ``min_span`` m)."""
    if found is None or not found.found:
        return False
    return any(ln.n >= min_points and ln.span >= min_span for ln in found.lines)


class Extent(NamedTuple):
    """The field the robot knows, rows frame, m (None: no plant line seen yet)."""

    x_lo: float  # the start side's bed ends (else the least x of a plant line seen), or the start (0)
    x_hi: float  # the far side's, the greatest
    y_lo: float | None  # the right-most plant line seen
    y_hi: float | None  # the left-most
    home_x: float = 0.0  # home: a place on the field, not a bed end (no headland lies beyond it)


def aisle_lines(found: PlantLines, min_points: int = 8, beside: float = 0.8) -> tuple[Line, Line] | None:
    """The robot's aisle by the scan alone: the nearest plant line either side (left, right) within ``beside`` m,
    each of ``min_points`` or more points running from behind the robot to ahead of it; None when not so."""
    left: Line | None = None
    right: Line | None = None
    for ln in found.lines:
        if ln.n >= min_points and ln.near < -0.1 and ln.far > 0.1 and abs(ln.offset) <= beside:
            if ln.offset > 0:
                left = ln if left is None or ln.offset < left.offset else left
            elif right is None or ln.offset > right.offset:
                right = ln
    return None if left is None or right is None else (left, right)


def unbroken(points: np.ndarray, direction: float, offset: float, tol: float, step: float) -> tuple[float, float]:
    """How far a plant line runs unbroken behind and ahead of the robot (m along ``direction``, robot frame).

    The points within ``tol`` of the line at ``offset`` (robot frame, turned to ``direction``)
    and the robot's own place (0) are walked each way until two neighbours lie more than
    ``step`` apart. The plant-line finder joins a line across its gaps (a gap is not a row
    end); this does not: past a bed end, a crate in line with the plants, beyond a gap, is no
    part of the bed (issue 20: real fields 31, 32, 56 and 104).
    """
    c, s = math.cos(direction), math.sin(direction)
    x, y = points[0], points[1]
    along = x * c + y * s
    mine = np.sort(along[np.abs(y * c - x * s - offset) <= tol])
    at = int(np.searchsorted(mine, 0.0))
    walk = np.concatenate((mine[:at], [0.0], mine[at:]))  # the robot's place among them
    breaks = np.flatnonzero(np.diff(walk) > step)  # a break after index j
    before, after = breaks[breaks < at], breaks[breaks >= at]
    lo = float(walk[before[-1] + 1]) if before.size else float(walk[0])
    hi = float(walk[after[0]]) if after.size else float(walk[-1])
    return lo, hi


class Exit(NamedTuple):
    """Where the aisle the robot was last in ends, one way along it, as its last scan between two lines saw it.

    The farther of its two plant lines' unbroken ends (:func:`unbroken`: ragged beds end
    apart, and the field's edge lies the headland past the longer bed; a crate in line past
    a bed end, beyond a gap, carries neither out), rows frame, m, and the rows' direction
    there, outwards (rad): a pose more than the headland past it that way has left the field.
    """

    x: float
    y: float
    direction: float

    def past(self, pose: Pose) -> float:
        """m ``pose`` lies past the aisle's end, along the rows' direction (negative: short of it)."""
        return (pose.x - self.x) * math.cos(self.direction) + (pose.y - self.y) * math.sin(self.direction)


class FieldExtent:
    """The extent of the field seen so far, and whether a pose lies beyond it.

    Lines count once they are seen well (``min_points``, ``min_span``) and
    within ``reach`` m across of the robot (far lines are few points, and
    may be a hedge or a crate): across, their offsets; along, their ends.
    The start is on the field too (the mission starts in an aisle, between
    two plant lines). So is home, but as a place, not a bed end: home stands
    in the headland in front of its aisle, and the headland the mission may
    use lies beyond the bed ends, not beyond home. Measured from home, the
    box reached the home's depth of headland past the field's edge (issue 20:
    six of the 200 real fields left the field at the start side so, home
    0.7-1.1 m out of the beds); now the box takes in home and
    ``home_slack`` m round it, no more.

    The extent is placed by the pose estimate scan by scan, and the estimate
    along the rows drifts between visits to a headland (the commands'
    speed is not the ground's: 8 % on seed 104, 1.5 m between two visits
    of seed 56's start side), so a box placed at one visit can lie past the
    field's edge at the next (seed 56 left the field so), or 0.4 m short of
    it (seed 104 called so). :meth:`past_exit` does not drift so: it
    measures from the end of the aisle the robot has just left
    (:class:`Exit`), over the few metres driven since. Once the robot has
    been between two lines, the box bounds the pose across only, and
    :meth:`past_exit` along.

    Along, past the localiser's bed end on a side, only where the robot
    stood between two plant lines counts (:meth:`between_lines`: a fact of
    the scan): the localiser's bed end can be a long gap's end where half a
    line is hidden (a ragged canopy around the scan's height), or an outer
    aisle's end lies farther out on a curved field. A line seen beside the
    robot carries the field no farther than that: the line fitted beside the
    robot can run on over the bed end into an object in line with it (a
    crate in the headland), and taken for the field it carried the field's
    edge along with the robot (issue 20: seeds 31 and 32 of the real fields
    left the field so).
    """

    def __init__(self, min_points: int = 8, min_span: float = 0.3, reach: float = 3.0, beside: float = 0.8,
                 home_slack: float = 0.2, step: float = 0.35, line_tol: float = 0.1) -> None:
        if home_slack < 0 or step <= 0 or line_tol <= 0:
            raise ValueError("need home_slack >= 0, step > 0 and line_tol > 0")
        self.min_points, self.min_span, self.reach, self.beside = min_points, min_span, reach, beside
        self.home_slack, self.step, self.line_tol = home_slack, step, line_tol
        self.x_lo = self.x_hi = 0.0  # the start
        self.y_lo: float | None = None
        self.y_hi: float | None = None
        self.revision = 0  # counts the calls of see() that widened the extent (a caller's cache key)
        self.in_lo = self.in_hi = 0.0  # along: where the robot stood between two plant lines (the start too)
        self.exits: tuple[Exit, Exit] | None = None  # the last aisle's two ends (ahead, behind), from its last scan
        # Where the robot is since that scan, dead-reckoned from the speed asked along the estimate's heading
        # (None: the estimate's own place). The estimate's x jumps where the localiser snaps it to a bed
        # end it has seen (real field 78: 1.3 m in 4 s past a far end), and a jump is no metre driven.
        self.reckoned: tuple[float, float] | None = None
        self._when: float | None = None

    def between_lines(self, found: PlantLines) -> bool:
        """Whether the scan shows the robot in an aisle: a plant line on each side within ``beside`` m,
        each running from behind the robot to ahead of it. A fact of the scan alone, whatever the pose
        estimate says (the lines' own frame)."""
        return self._aisle_lines(found) is not None

    def _aisle_lines(self, found: PlantLines) -> tuple[Line, Line] | None:
        return aisle_lines(found, self.min_points, self.beside)

    def past_exit(self, pose: Pose) -> tuple[float, Exit] | None:
        """How far ``pose`` lies past the end of the aisle it was last in (m, the larger of the two
        ends'), and that end; None before the first scan between two lines. Where :meth:`see` is
        given the speed, the place is the one reckoned since that aisle's last scan, not ``pose``'s."""
        if self.exits is None:
            return None
        if self.reckoned is not None:
            pose = Pose(self.reckoned[0], self.reckoned[1], pose.heading)
        ahead, behind = self.exits
        a, b = ahead.past(pose), behind.past(pose)
        return (a, ahead) if a >= b else (b, behind)

    def see(self, pose: Pose, found: PlantLines, points: np.ndarray | None = None, speed: float | None = None) -> None:
        """Widen the extent by the lines of one scan, placed by the pose estimate (``points``: the
        scan's, robot frame, for where the aisle's lines run unbroken; ``speed``: m/s asked since
        the last scan, for the place reckoned since the aisle's last scan)."""
        if speed is not None and self.reckoned is not None and self._when is not None:
            dt = min(max(found.time - self._when, 0.0), 0.5)
            x, y = self.reckoned
            self.reckoned = (x + speed * dt * math.cos(pose.heading), y + speed * dt * math.sin(pose.heading))
        self._when = found.time
        if not found.found:
            return
        before = (self.x_lo, self.x_hi, self.y_lo, self.y_hi, self.in_lo, self.in_hi)
        pair = self._aisle_lines(found)
        if pair is not None:
            # In an aisle the robot is on the field, wherever the bed ends known lie: on a curved field
            # each aisle's far end is at another x of the rows frame (the outer aisles are longer).
            self.in_lo, self.in_hi = min(self.in_lo, pose.x), max(self.in_hi, pose.x)
            # The aisle's two ends, the nearer line's each way, placed by this scan's pose: the lines'
            # direction in the rows frame is the robot's heading less its heading to the lines.
            d = pose.heading + found.direction
            c, s_ = math.cos(d), math.sin(d)
            if points is None:  # no points: the nearer of the lines' own ends (never past a crate)
                fwd, back = min(ln.far for ln in pair), max(ln.near for ln in pair)
            else:
                runs = [unbroken(points, found.direction, ln.offset, self.line_tol, self.step) for ln in pair]
                fwd, back = max(r[1] for r in runs), min(r[0] for r in runs)
            self.exits = (Exit(pose.x + fwd * c, pose.y + fwd * s_, d),
                          Exit(pose.x + back * c, pose.y + back * s_, d + math.pi))
            self.reckoned = (pose.x, pose.y) if speed is not None else None
        _, lines = rows_lines(found, pose.heading)
        for v, n, lo, hi in lines:
            if n < self.min_points or hi - lo < self.min_span or abs(v) > self.reach:
                continue
            y = pose.y + v
            self.y_lo = y if self.y_lo is None else min(self.y_lo, y)
            self.y_hi = y if self.y_hi is None else max(self.y_hi, y)
            self.x_lo = min(self.x_lo, pose.x + lo)
            self.x_hi = max(self.x_hi, pose.x + hi)
        if (self.x_lo, self.x_hi, self.y_lo, self.y_hi, self.in_lo, self.in_hi) != before:
            self.revision += 1

    def extent(self, home_x: float = 0.0, lattice: Lattice | None = None) -> Extent:
        """The extent; along, the localiser's bed ends where it has them (``lattice``: landmarks made
        from sightings that agree), else the ends of the lines seen (one scan read with a wrong
        heading can push those past the bed ends), and where the robot has been in an aisle;
        home beside them (a place, see the class docstring)."""
        lo = lattice.x_lo if lattice is not None and lattice.x_lo is not None else self.x_lo
        hi = lattice.x_hi if lattice is not None and lattice.x_hi is not None else self.x_hi
        return Extent(min(lo, self.in_lo), max(hi, self.in_hi), self.y_lo, self.y_hi, home_x)

    def _along(self, e: Extent, along: float) -> tuple[float, float]:
        """x_min, x_max: ``along`` m past the bed ends, and home with ``home_slack`` round it; once
        the robot has been between two lines, no bound (:meth:`past_exit` measures along then)."""
        if self.exits is not None:
            return (-math.inf, math.inf)
        return (min(e.x_lo - along, e.home_x - self.home_slack), max(e.x_hi + along, e.home_x + self.home_slack))

    def bounds(self, along: float, across: float, home_x: float = 0.0,
               lattice: Lattice | None = None) -> tuple[float, float, float, float]:
        """The box a pose must stay in, ``(x_min, x_max, y_min, y_max)``: what :meth:`beyond` tests
        (``-inf`` / ``inf`` across while no line is seen). It changes only with the extent
        (:attr:`revision`) and the arguments, not with the pose: a caller that ticks faster than
        the scans come keeps it, and calls :meth:`beyond` only for a pose outside it."""
        e = self.extent(home_x, lattice)
        x_min, x_max = self._along(e, along)
        return (x_min, x_max,
                -math.inf if e.y_lo is None else e.y_lo - across,
                math.inf if e.y_hi is None else e.y_hi + across)

    def beyond(self, pose: Pose, along: float, across: float, home_x: float = 0.0,
               lattice: Lattice | None = None) -> str | None:
        """Why ``pose`` is beyond the known field, or None: more than ``along`` m past the bed ends
        (or the start) and more than ``home_slack`` past home, or more than ``across`` m past the
        outermost line."""
        e = self.extent(home_x, lattice)
        x_min, x_max = self._along(e, along)
        if pose.x < x_min:
            return f"{e.x_lo - pose.x:.1f} m behind the start side's bed ends"
        if pose.x > x_max:
            return f"{pose.x - e.x_hi:.1f} m beyond the far bed ends"
        if e.y_lo is not None and pose.y < e.y_lo - across:
            return f"{e.y_lo - pose.y:.1f} m right of the right-most plant line seen"
        if e.y_hi is not None and pose.y > e.y_hi + across:
            return f"{pose.y - e.y_hi:.1f} m left of the left-most plant line seen"
        return None


class SightTimer:
    """Seconds since the rows were last seen (since the first update, if never).

    ``reset`` (a call for help answered: try afresh) starts the count again,
    as does a gap of more than ``max_gap`` s between updates (by default
    none does: standing a while, Idle's, brings no plant line into sight).
    """

    def __init__(self, max_gap: float = math.inf) -> None:
        self.max_gap = max_gap
        self._since: float | None = None
        self._last: float | None = None

    def reset(self) -> None:
        self._since = self._last = None

    def update(self, now: float, seen: bool) -> float:
        if seen or self._since is None or self._last is None or now - self._last > self.max_gap:
            self._since = now
        self._last = now
        return now - self._since


class ProgressTimer:
    """Seconds the pose has stayed within ``distance`` m and ``turn`` rad of where it was.

    The anchor moves to the pose each time the robot gets that far from it.
    A gap of more than ``max_gap`` s between updates, and ``reset``, start
    the count again.
    """

    def __init__(self, distance: float = 0.2, turn: float = math.radians(15.0), max_gap: float = 0.5) -> None:
        if distance <= 0 or turn <= 0 or max_gap <= 0:
            raise ValueError("need distance > 0, turn > 0 and max_gap > 0")
        self.distance, self.turn, self.max_gap = distance, turn, max_gap
        self._anchor: Pose | None = None
        self._since = 0.0
        self._last: float | None = None

    def reset(self) -> None:
        self._anchor = self._last = None

    def update(self, now: float, pose: Pose) -> float:
        a = self._anchor
        if (a is None or self._last is None or now - self._last > self.max_gap
                or math.hypot(pose.x - a.x, pose.y - a.y) >= self.distance
                or abs(math.remainder(pose.heading - a.heading, math.tau)) >= self.turn):
            self._anchor, self._since = Pose(pose.x, pose.y, pose.heading), now
        self._last = now
        return now - self._since


class EndsWithRobot:
    """Whether the plant lines ride along with the robot instead of standing still (module docstring).

    Fed every new scan with how far the robot drove by its commands
    (``travel``, m ahead; ``turned``, rad left; dead reckoning, which does
    not read the scan it is to judge) and the scan's lines. A plant line
    seen starting ahead of the robot stands still on the field: once the
    robot has driven past where it started, it runs beside the robot (its
    near end behind it). Over each stretch of ``stretch`` m driven along
    the lines without turning ``max_turn``, the stretch is one against the
    scan when some line seen well (``min_points``, ``min_span``) at its
    start began ahead of the robot by less than the stretch (less
    ``tolerance``), and at its end no line seen well runs beside or behind
    the robot: every line still starts ahead (a tilted LIDAR meets the
    plants' tops at a fixed distance ahead and sees nothing behind).
    ``stretches`` of them in a row and it holds; a line beside the robot
    clears the count.

    A LIDAR whose view behind is blocked (an arm, a mast) sees no line
    behind either: this check is for a 360 degree scan.
    """

    def __init__(self, stretch: float = 1.0, stretches: int = 2, tolerance: float = 0.3,
                 max_turn: float = math.radians(10.0), min_points: int = 8, min_span: float = 0.3) -> None:
        if stretch <= tolerance or stretches < 1:
            raise ValueError("need stretch > tolerance, stretches >= 1")
        self.stretch, self.stretches, self.tolerance = stretch, stretches, tolerance
        self.max_turn, self.min_points, self.min_span = max_turn, min_points, min_span
        self.reset()

    def reset(self) -> None:
        self.count = 0  # stretches in a row against the scan
        self._ref: tuple[float, float, list[float]] | None = None  # travel, turned, near ends at the stretch's start

    def _nears(self, found: PlantLines) -> list[float]:
        """The near ends of the lines seen well, along the lines (within 90 deg of ahead: ahead positive)."""
        return [ln.near for ln in found.lines if ln.n >= self.min_points and ln.span >= self.min_span]

    def update(self, travel: float, turned: float, found: PlantLines) -> bool:
        """One new scan, ``travel`` m and ``turned`` rad into the run by dead reckoning. True while it holds."""
        if not found.found:
            return self.count >= self.stretches
        nears = self._nears(found)
        if any(n <= 0.0 for n in nears):
            self.count = 0  # a line beside the robot: the scan sees the field it drives through
        ref = self._ref
        if ref is None or abs(math.remainder(turned - ref[1], math.tau)) > self.max_turn:
            self._ref = (travel, turned, nears)
            return self.count >= self.stretches
        along = abs(travel - ref[0]) * abs(math.cos(found.direction))  # the robot drives along its x
        if along < self.stretch:
            return self.count >= self.stretches
        passed = any(0.0 < n < along - self.tolerance for n in ref[2])  # lines it should have reached by now
        if passed and nears and all(n > 0.0 for n in nears):
            self.count += 1
        self._ref = (travel, turned, nears)
        return self.count >= self.stretches


class AisleLength:
    """How far along the rows the robot has gone in this aisle, against the longest aisle before it.

    In an aisle of continuous plant lines with no bed end in the LIDAR's
    reach, the scan cannot tell a robot that drives from one that stands:
    both see the same two lines beside them. Pinned by something the LIDAR
    does not see (a stone under its plane, a rut), the robot's estimate runs
    on by dead reckoning and no other sign fires. What the field does tell is
    how long its aisles are: one driven much farther than any before it is
    not being driven. ``update`` is told, each tick, whether the robot is
    following an aisle, which aisle (a count that changes when a new one
    begins, at a row end) and its place along the rows (m); an aisle is too
    long once it is ``factor`` times the longest one finished before it plus
    ``slack`` m (rows bend: a curved field's outer aisles are longer, a few
    per cent an aisle; ragged bed ends differ by up to a metre).

    Only an aisle followed from its start to its row end without a break
    counts as a finished one: one left mid-way (a trip home) or counted
    afresh (:meth:`restart`: a call for help answered, the robot perhaps
    moved) is not, and neither is one shorter than ``min_aisle`` m (real
    field 30: an aisle crate's call, counted afresh from the answer, made
    the first aisle 6.4 m of its 12.8, and the next aisles too long).
    Before the first finished aisle there is no bound; after a break the
    aisle is counted from where following resumed.
    """

    def __init__(self, factor: float = 1.25, slack: float = 2.0, min_aisle: float = 2.0) -> None:
        if factor < 1 or slack < 0 or min_aisle <= 0:
            raise ValueError("need factor >= 1, slack >= 0 and min_aisle > 0")
        self.factor, self.slack, self.min_aisle = factor, slack, min_aisle
        self.longest: float | None = None  # m, the longest aisle finished so far
        self._aisle: object = None
        self._entry: float | None = None  # x where this aisle's following began (None: not following)
        self._whole = True  # this aisle followed without a break so far
        self.length = 0.0  # m along the rows in this aisle so far

    def restart(self, x: float | None) -> None:
        """Count this aisle afresh from ``x`` (the operator may have moved the robot; None: from the next tick)."""
        self._entry, self.length, self._whole = x, 0.0, False

    def update(self, following: bool, aisle: object, x: float) -> bool:
        """Whether this aisle is too long now (class docstring)."""
        if aisle != self._aisle:  # a new aisle: the last one finished at its row end
            if self._whole and self._entry is not None and self.length >= self.min_aisle:
                self.longest = self.length if self.longest is None else max(self.longest, self.length)
            self._aisle, self._entry, self.length, self._whole = aisle, None, 0.0, True
        if not following:
            if self._entry is not None:
                self._whole = False  # left mid-way: the part after counts afresh, and the aisle is no measure
            self._entry = None
            return False
        if self._entry is None:
            self._entry = x
        self.length = abs(x - self._entry)
        return self.longest is not None and self.length > self.factor * self.longest + self.slack

    @property
    def bound(self) -> float | None:
        """m along the rows this aisle may reach (None: no aisle finished yet)."""
        return None if self.longest is None else self.factor * self.longest + self.slack
