"""The field across the rows as the aisles showed it: lines seen beside, aisles visited, aisles left."""

from __future__ import annotations

import math

import pytest

from rowpilot.estimation.across import NO_ACROSS, Across, FieldAcross
from rowpilot.estimation.localiser import Lattice, Pose
from rowpilot.estimation.plantlines import Line, PlantLines

LATTICE = Lattice(0.9, 1.7, 0.0, 20.0)  # aisles 0.9 m wide, 1.7 m apart: aisle k's middle at y = -1.7 k


def _scan(offsets: list[float], near: float = -2.0, far: float = 2.0, t: float = 1.0) -> PlantLines:
    return PlantLines(0.0, tuple(Line(v, 40, near, far) for v in offsets), t, True)


def test_an_aisle_seen_beside_and_never_visited_is_left() -> None:
    # In aisle 0: its own lines (+-0.45), the bed's far line (-1.25) and aisle 1's far line (-2.15).
    field = FieldAcross(confirm=3)
    for k in range(3):
        field.see(Pose(2.0 + k, 0.0, 0.0), _scan([0.45, -0.45, -1.25, -2.15], t=k), 1.7, 0)
    assert field.value.visited == {0}
    assert field.value.unpicked(LATTICE) == [1]
    # once in aisle 1, nothing is left
    field.see(Pose(5.0, -1.7, 0.0), _scan([0.45, -0.45]), 1.7, 1)
    assert field.value.unpicked(LATTICE) == []


def test_a_line_counts_after_confirm_scans_and_only_from_inside_an_aisle() -> None:
    field = FieldAcross(confirm=3)
    for k in range(2):
        field.see(Pose(2.0, 0.0, 0.0), _scan([0.45, -0.45, -1.25, -2.15], t=k), 1.7, 0)
    assert field.value.unpicked(LATTICE) == []  # two sightings: not yet
    # in the headland (no line either side of the robot): nothing counts, even seen often
    for k in range(5):
        assert not field.see(Pose(-1.0, 0.0, math.pi / 2), _scan([-1.25, -2.15], near=0.5, far=2.0, t=10 + k), 1.7, 0)
    assert field.value.unpicked(LATTICE) == []
    field.see(Pose(2.0, 0.0, 0.0), _scan([0.45, -0.45, -1.25, -2.15], t=20), 1.7, 0)
    assert field.value.unpicked(LATTICE) == [1]


def test_a_bed_or_a_missed_line_is_no_aisle() -> None:
    # A corridor too wide (a line between missed) or centred on a bed is no aisle of the lattice.
    assert Across((0.45 / 1.7, -0.45 / 1.7, -2.9 / 1.7), frozenset({0})).unpicked(LATTICE) == []
    assert Across((-0.5 / 1.7, -1.2 / 1.7), frozenset({0})).unpicked(LATTICE) == []  # the bed's two lines
    # the field's end: the outer bed's far line alone beyond the aisle
    assert Across((0.45 / 1.7, -0.45 / 1.7, -1.25 / 1.7), frozenset({0})).unpicked(LATTICE) == []
    assert NO_ACROSS.unpicked(LATTICE) == [] and NO_ACROSS.unpicked(None) == []


def test_lines_seen_facing_back_lie_on_the_rows_frames_other_side() -> None:
    field = FieldAcross(confirm=1)
    field.see(Pose(8.0, 0.0, math.pi), _scan([-0.45, 0.45, 1.25, 2.15]), 1.7, 0)  # facing -x: its left is -y
    assert field.value.unpicked(LATTICE) == [1]


def test_lines_are_kept_in_pitches_so_a_pitch_learnt_later_moves_them_with_the_aisles() -> None:
    field = FieldAcross(confirm=1)
    field.see(Pose(2.0, 0.0, 0.0), _scan([0.45, -0.45, -1.25, -2.15]), 1.7, 0)
    # the localiser learns a 1.8 m pitch and rescales y by it: aisle 1 is at -1.8, and so are its lines
    assert field.value.unpicked(Lattice(0.9, 1.8, 0.0, 20.0)) == [1]
    assert field.value.lines[0] * 1.8 == pytest.approx(-2.15 * 1.8 / 1.7)


def test_bad_parameters_are_refused() -> None:
    with pytest.raises(ValueError):
        FieldAcross(merge=0.0)
    with pytest.raises(ValueError):
        FieldAcross(confirm=0)
