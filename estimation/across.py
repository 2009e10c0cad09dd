"""The field across the rows as the aisles showed it: which aisles the robot has seen, which it has been in.

A headland turn judges the field's end from what it sees at the bed ends,
and ragged or curved bed ends can hide the next aisle there (issue 20: real
field 152 judged the end one aisle past its start, and the mission said
"done" after 2 of 7 aisles, nothing called). What the robot saw from the
aisles is the other witness: following an aisle, the LIDAR sees the plant
lines of the aisles beside it, up to its reach. An aisle of the localiser's
lattice seen so (a corridor between two lines seen), that the robot has
never run along, is an aisle left: a mission that ends with one is not done, and says so.
Being in an aisle is not running along it: a robot put back by the operator at
an aisle's end, facing out of it, leaves it after a metre (issue 20: generated
field 186 said "done" with that aisle never picked).

Plain Python, no py_trees: ``behaviours/across.py`` holds its leaves.
Lines are kept in the localiser's rows frame in pitches of its lattice (as
``estimation/headland.py`` keeps its memory): the localiser rescales ``y``
when it learns a pitch, and a line kept in metres would slide across.
"""

from __future__ import annotations

from typing import NamedTuple

from rowpilot.estimation.fieldwatch import aisle_lines
from rowpilot.estimation.localiser import Lattice, Pose, rows_lines
from rowpilot.estimation.plantlines import PlantLines

__all__ = ["Across", "FieldAcross", "NO_ACROSS"]


class Across(NamedTuple):
    """What the aisles showed across: plant lines (rows frame ``y`` in pitches), the aisles the robot ran along."""

    lines: tuple[float, ...]
    visited: frozenset[int]

    def unpicked(self, lattice: Lattice | None, narrow: float = 0.5, wide: float = 1.5) -> list[int]:
        """The aisles of ``lattice`` seen and never visited: between two lines seen, nothing seen between them.

        Aisle ``k``'s middle is at ``y = -k * pitch``. Seen from beside it, its lines show their near
        faces only (plants are discs: seen across a bed and through its gaps, a line lies up to a plant's
        width off where the aisle's own scans put it), so an aisle seen is a corridor: two lines seen
        one after the other across, ``narrow`` to ``wide`` aisle widths apart, its middle within a
        quarter pitch of the aisle's (a bed's middle lies half a pitch off).
        """
        if lattice is None or lattice.pitch <= 0 or lattice.aisle_width <= 0:
            return []
        pitch, width = lattice.pitch, lattice.aisle_width
        ys = sorted(m * pitch for m in self.lines)
        left = set()
        for a, b in zip(ys, ys[1:]):
            if narrow * width <= b - a <= wide * width:
                k = round(-0.5 * (a + b) / pitch)
                if abs(0.5 * (a + b) + k * pitch) <= 0.25 * pitch and k not in self.visited:
                    left.add(k)
        return sorted(left)


NO_ACROSS = Across((), frozenset())


class FieldAcross:
    """Gather the plant lines seen across from inside aisles, and the aisles the robot ran along.

    A scan counts only with the robot between two plant lines (a fact of
    the scan, :func:`~rowpilot.estimation.fieldwatch.aisle_lines`): there the
    localiser's ``y`` is an aisle's. A line counts once ``confirm`` such scans
    saw it within ``merge`` m (one scan's stray line is not a bed), seen well
    (``min_points`` over ``min_span`` m) and within ``reach`` m across. An
    aisle counts as visited once the robot has run ``run`` m along it between
    its lines (the span of the localiser's ``x`` over each stretch of such
    scans in that aisle, added up; a step of more than ``max_step`` m between
    two scans is a re-fix of ``x``, not a run, and starts a new stretch): the
    run-out of a put-back at an aisle's end, facing out, is no visit.
    """

    def __init__(self, merge: float = 0.15, confirm: int = 3, min_points: int = 8, min_span: float = 0.5,
                 reach: float = 3.0, run: float = 3.0, max_step: float = 0.5) -> None:
        if merge <= 0 or confirm < 1 or run < 0 or max_step <= 0:
            raise ValueError("need merge > 0, confirm >= 1, run >= 0 and max_step > 0")
        self.merge, self.confirm, self.min_points, self.min_span, self.reach = merge, confirm, min_points, min_span, reach
        self.run, self.max_step = run, max_step
        self._lines: list[list[float]] = []  # [y / pitch, sightings]
        self._visited: set[int] = set()
        self._runs: dict[int, float] = {}  # m run along each aisle between its lines, stretches ended
        self._stretch: tuple[int, float, float, float] | None = None  # this stretch: aisle, x lowest, highest, last
        self.value = NO_ACROSS

    def see(self, pose: Pose, found: PlantLines, pitch: float, aisle: int | None) -> bool:
        """Count one scan; True when :attr:`value` changed."""
        if not found.found or pitch <= 0 or aisle_lines(found, self.min_points) is None:
            return False
        changed = False
        if aisle is not None:
            x, st = pose.x, self._stretch
            if st is not None and st[0] == aisle and abs(x - st[3]) <= self.max_step:
                st = (aisle, min(st[1], x), max(st[2], x), x)
            else:
                if st is not None:
                    self._runs[st[0]] = self._runs.get(st[0], 0.0) + st[2] - st[1]
                st = (aisle, x, x, x)
            self._stretch = st
            if aisle not in self._visited and self._runs.get(aisle, 0.0) + st[2] - st[1] >= self.run:
                self._visited.add(aisle)
                changed = True
        _, lines = rows_lines(found, pose.heading)
        for v, n, lo, hi in lines:
            if n < self.min_points or hi - lo < self.min_span or abs(v) > self.reach:
                continue
            y = pose.y + v
            for kept in self._lines:
                if abs(kept[0] * pitch - y) <= self.merge:
                    kept[1] += 1
                    changed = changed or kept[1] == self.confirm
                    break
            else:
                self._lines.append([y / pitch, 1])
                changed = changed or self.confirm == 1
        if changed:
            self.value = Across(tuple(sorted(m for m, n in self._lines if n >= self.confirm)),
                                frozenset(self._visited))
        return changed
