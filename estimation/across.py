"""The field across the rows as the aisles showed it: which aisles the robot has seen, which it has been in.

A headland turn judges the field's end from what it sees at the bed ends,
and ragged or curved bed ends can hide the next aisle there (issue 20: real
field 152 judged the end one aisle past its start, and the mission said
"done" after 2 of 7 aisles, nothing called). What the robot saw from the
aisles is the other witness: following an aisle, the LIDAR sees the plant
lines of the aisles beside it, up to its reach. An aisle of the localiser's
lattice seen so (a corridor between two lines seen), that the robot has
never been in, is an aisle left: a mission that ends with one is not done, and says so.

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
    """What the aisles showed across: plant lines (rows frame ``y`` in pitches), the aisles the robot was in."""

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
    """Gather the plant lines seen across from inside aisles, and the aisles the robot was in.

    A scan counts only with the robot between two plant lines (a fact of
    the scan, :func:`~rowpilot.estimation.fieldwatch.aisle_lines`): there the
    localiser's ``y`` is an aisle's. A line counts once ``confirm`` such scans
    saw it within ``merge`` m (one scan's stray line is not a bed), seen well
    (``min_points`` over ``min_span`` m) and within ``reach`` m across.
    """

    def __init__(self, merge: float = 0.15, confirm: int = 3, min_points: int = 8, min_span: float = 0.5,
                 reach: float = 3.0) -> None:
        if merge <= 0 or confirm < 1:
            raise ValueError("need merge > 0 and confirm >= 1")
        self.merge, self.confirm, self.min_points, self.min_span, self.reach = merge, confirm, min_points, min_span, reach
        self._lines: list[list[float]] = []  # [y / pitch, sightings]
        self._visited: set[int] = set()
        self.value = NO_ACROSS

    def see(self, pose: Pose, found: PlantLines, pitch: float, aisle: int | None) -> bool:
        """Count one scan; True when :attr:`value` changed."""
        if not found.found or pitch <= 0 or aisle_lines(found, self.min_points) is None:
            return False
        changed = aisle is not None and aisle not in self._visited
        if aisle is not None:
            self._visited.add(aisle)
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
