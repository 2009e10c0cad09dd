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

from rowpilot.estimation.localiser import Lattice, Pose, rows_lines
from rowpilot.estimation.plantlines import PlantLines

__all__ = ["Extent", "FieldExtent", "SightTimer", "ProgressTimer", "EndsWithRobot", "sees_rows"]


def sees_rows(found: PlantLines | None, min_points: int = 8, min_span: float = 0.3) -> bool:
    """Whether a scan's lines hold one plant line worth the name (``min_points`` points over ``min_span`` m)."""
    if found is None or not found.found:
        return False
    return any(ln.n >= min_points and ln.span >= min_span for ln in found.lines)


class Extent(NamedTuple):
    """The field the robot knows, rows frame, m (None: no plant line seen yet)."""

    x_lo: float  # the start side's bed ends (else the least x of a plant line seen), the start (0) or home
    x_hi: float  # the far side's, the greatest
    y_lo: float | None  # the right-most plant line seen
    y_hi: float | None  # the left-most


class FieldExtent:
    """The extent of the field seen so far, and whether a pose lies beyond it.

    Lines count once they are seen well (``min_points``, ``min_span``) and
    within ``reach`` m across of the robot (far lines are few points, and
    may be a hedge or a crate): across, their offsets; along, their ends.
    The start and home are on the field too.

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

    def __init__(self, min_points: int = 8, min_span: float = 0.3, reach: float = 3.0, beside: float = 0.8) -> None:
        self.min_points, self.min_span, self.reach, self.beside = min_points, min_span, reach, beside
        self.x_lo = self.x_hi = 0.0  # the start
        self.y_lo: float | None = None
        self.y_hi: float | None = None
        self.revision = 0  # counts the calls of see() that widened the extent (a caller's cache key)
        self.in_lo = self.in_hi = 0.0  # along: where the robot stood between two plant lines (the start too)

    def between_lines(self, found: PlantLines) -> bool:
        """Whether the scan shows the robot in an aisle: a plant line on each side within ``beside`` m,
        each running from behind the robot to ahead of it. A fact of the scan alone, whatever the pose
        estimate says (the lines' own frame)."""
        left = right = False
        for ln in found.lines:
            if ln.n >= self.min_points and ln.near < -0.1 and ln.far > 0.1 and abs(ln.offset) <= self.beside:
                left, right = left or ln.offset > 0, right or ln.offset < 0
        return left and right

    def see(self, pose: Pose, found: PlantLines) -> None:
        """Widen the extent by the lines of one scan, placed by the pose estimate."""
        if not found.found:
            return
        before = (self.x_lo, self.x_hi, self.y_lo, self.y_hi, self.in_lo, self.in_hi)
        if self.between_lines(found):
            # In an aisle the robot is on the field, wherever the bed ends known lie: on a curved field
            # each aisle's far end is at another x of the rows frame (the outer aisles are longer).
            self.in_lo, self.in_hi = min(self.in_lo, pose.x), max(self.in_hi, pose.x)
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
        heading can push those past the bed ends), and where the robot has been in an aisle."""
        lo = lattice.x_lo if lattice is not None and lattice.x_lo is not None else self.x_lo
        hi = lattice.x_hi if lattice is not None and lattice.x_hi is not None else self.x_hi
        return Extent(min(lo, self.in_lo, home_x), max(hi, self.in_hi, home_x),
                      self.y_lo, self.y_hi)

    def bounds(self, along: float, across: float, home_x: float = 0.0,
               lattice: Lattice | None = None) -> tuple[float, float, float, float]:
        """The box a pose must stay in, ``(x_min, x_max, y_min, y_max)``: what :meth:`beyond` tests
        (``-inf`` / ``inf`` across while no line is seen). It changes only with the extent
        (:attr:`revision`) and the arguments, not with the pose: a caller that ticks faster than
        the scans come keeps it, and calls :meth:`beyond` only for a pose outside it."""
        e = self.extent(home_x, lattice)
        return (e.x_lo - along, e.x_hi + along,
                -math.inf if e.y_lo is None else e.y_lo - across,
                math.inf if e.y_hi is None else e.y_hi + across)

    def beyond(self, pose: Pose, along: float, across: float, home_x: float = 0.0,
               lattice: Lattice | None = None) -> str | None:
        """Why ``pose`` is beyond the known field, or None: more than ``along`` m past the bed ends
        (or the start or home), or more than ``across`` m past the outermost line."""
        e = self.extent(home_x, lattice)
        if pose.x < e.x_lo - along:
            return f"{e.x_lo - pose.x:.1f} m behind the start side's bed ends"
        if pose.x > e.x_hi + along:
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
