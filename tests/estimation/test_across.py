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
    for k in range(7):  # 3 m along it, half a metre a scan
        field.see(Pose(2.0 + 0.5 * k, 0.0, 0.0), _scan([0.45, -0.45, -1.25, -2.15], t=k), 1.7, 0)
    assert field.value.visited == {0}
    assert field.value.unpicked(LATTICE) == [1]
    # once it ran along aisle 1, nothing is left
    for k in range(7):
        field.see(Pose(8.0 - 0.5 * k, -1.7, math.pi), _scan([0.45, -0.45], t=10 + k), 1.7, 1)
    assert field.value.unpicked(LATTICE) == []


def test_a_line_counts_after_confirm_scans_and_only_from_inside_an_aisle() -> None:
    field = FieldAcross(confirm=3, run=0.0)  # a scan in an aisle is a visit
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
    field = FieldAcross(confirm=1, run=0.0)
    field.see(Pose(8.0, 0.0, math.pi), _scan([-0.45, 0.45, 1.25, 2.15]), 1.7, 0)  # facing -x: its left is -y
    assert field.value.unpicked(LATTICE) == [1]


def test_lines_are_kept_in_pitches_so_a_pitch_learnt_later_moves_them_with_the_aisles() -> None:
    field = FieldAcross(confirm=1, run=0.0)
    field.see(Pose(2.0, 0.0, 0.0), _scan([0.45, -0.45, -1.25, -2.15]), 1.7, 0)
    # the localiser learns a 1.8 m pitch and rescales y by it: aisle 1 is at -1.8, and so are its lines
    assert field.value.unpicked(Lattice(0.9, 1.8, 0.0, 20.0)) == [1]
    assert field.value.lines[0] * 1.8 == pytest.approx(-2.15 * 1.8 / 1.7)


def test_an_aisle_put_back_into_at_its_end_and_left_after_a_metre_is_not_visited() -> None:
    # Issue 20, generated field 186: lost in the headland, the robot was put back 0.76 m inside aisle 0
    # (the localiser's -1), facing out of it; it drove out, turned and never came back, and the mission
    # said "done". Aisle 0 (its index 0 here) was seen from aisle 1 and only stood in: it is left.
    field = FieldAcross(confirm=3)
    for k in range(40):  # aisle 1 run along, 0.1 m a scan: aisle 0's lines seen beside
        field.see(Pose(1.0 + 0.1 * k, -1.7, 0.0), _scan([0.45, -0.45, 1.25, 2.15], t=k), 1.7, 1)
    assert field.value.unpicked(LATTICE) == [0]
    for k in range(12):  # put back at x = 1.2 in aisle 0 facing -x, out by x = 0: still left
        field.see(Pose(1.2 - 0.1 * k, 0.0, math.pi), _scan([0.45, -0.45], near=-2.0, far=1.2 - 0.1 * k, t=50 + k),
                  1.7, 0)
    assert 0 not in field.value.visited and field.value.unpicked(LATTICE) == [0]
    # a re-fix of x after the move (the localiser took the far bed end: x from 1.2 to 18.8) is no run
    field.see(Pose(18.8, 0.0, 0.0), _scan([0.45, -0.45], t=70), 1.7, 0)
    field.see(Pose(18.9, 0.0, 0.0), _scan([0.45, -0.45], t=71), 1.7, 0)
    assert field.value.unpicked(LATTICE) == [0]
    # run along it, it is picked
    for k in range(30):
        field.see(Pose(19.0 - 0.1 * k, 0.0, math.pi), _scan([0.45, -0.45], t=80 + k), 1.7, 0)
    assert field.value.visited == {0, 1} and field.value.unpicked(LATTICE) == []


def test_bad_parameters_are_refused() -> None:
    with pytest.raises(ValueError):
        FieldAcross(merge=0.0)
    with pytest.raises(ValueError):
        FieldAcross(confirm=0)
    with pytest.raises(ValueError):
        FieldAcross(run=-1.0)
    with pytest.raises(ValueError):
        FieldAcross(max_step=0.0)
