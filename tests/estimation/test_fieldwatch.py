"""The field watch's geometry and clocks: the field seen, a pose beyond it, the rows unseen, no progress."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.estimation.fieldwatch import (AisleLength, EndsWithRobot, FieldExtent, ProgressTimer, SightTimer, sees_rows,
                                            unbroken)
from rowpilot.estimation.localiser import Lattice, Pose
from rowpilot.estimation.plantlines import NO_LINES, Line, PlantLines


def _aisle(half: float = 0.45, near: float = -1.0, far: float = 3.0, n: int = 40) -> PlantLines:
    """An aisle's two plant lines beside a robot facing along them (robot frame)."""
    return PlantLines(0.0, (Line(-half, n, near, far), Line(half, n, near, far)), 1.0, True)


def test_the_extent_is_the_lines_seen_placed_by_the_pose() -> None:
    ext = FieldExtent()
    ext.see(Pose(2.0, -1.7, 0.0), _aisle())
    e = ext.extent()
    assert e.y_lo == pytest.approx(-2.15) and e.y_hi == pytest.approx(-1.25)
    assert e.x_lo == pytest.approx(0.0) and e.x_hi == pytest.approx(5.0)  # the start (x 0) lies behind the lines
    ext.see(Pose(4.0, -1.7, 0.0), _aisle())
    assert ext.extent().x_hi == pytest.approx(7.0)
    assert ext.extent(home_x=-1.5).x_lo == pytest.approx(0.0)  # home is a place, not a bed end
    assert ext.extent(home_x=-1.5).home_x == pytest.approx(-1.5)


def test_facing_back_the_lines_left_is_the_rows_frames_right() -> None:
    ext = FieldExtent()
    lines = PlantLines(0.0, (Line(-0.2, 40, -1.0, 2.0), Line(0.7, 40, -1.0, 2.0)), 1.0, True)
    ext.see(Pose(5.0, 0.0, math.pi), lines)
    e = ext.extent()
    assert e.y_lo == pytest.approx(-0.7) and e.y_hi == pytest.approx(0.2)
    assert e.x_lo == pytest.approx(0.0) and e.x_hi == pytest.approx(6.0)


def test_weak_or_far_lines_do_not_widen_it() -> None:
    ext = FieldExtent(min_points=8, min_span=0.3, reach=3.0)
    ext.see(Pose(0.0, 0.0, 0.0), PlantLines(0.0, (Line(0.45, 5, 0.0, 2.0), Line(-0.45, 40, 0.0, 0.1),
                                                  Line(5.0, 40, 0.0, 2.0)), 1.0, True))
    assert ext.extent().y_lo is None and ext.extent().y_hi is None
    ext.see(Pose(0.0, 0.0, 0.0), NO_LINES)
    assert ext.extent().y_lo is None


def _one_side(offset: float = 0.45, near: float = -2.0, far: float = 6.0, n: int = 40) -> PlantLines:
    """One plant line beside the robot (robot frame): lines seen, but not between two of them."""
    return PlantLines(0.0, (Line(offset, n, near, far),), 1.0, True)


def test_a_pose_beyond_the_headland_or_past_the_outer_line_is_beyond() -> None:
    # Before the robot has stood between two lines the box bounds it along too.
    ext = FieldExtent()
    ext.see(Pose(2.0, 0.0, 0.0), _one_side(0.45))  # lines from x 0 to 8, y -0.45 and 0.45
    ext.see(Pose(2.0, 0.0, 0.0), _one_side(-0.45))
    assert ext.exits is None
    ok = [Pose(9.9, 0.0, 0.0), Pose(-1.9, 0.0, 0.0), Pose(4.0, 1.3, 0.0), Pose(4.0, -1.3, 0.0)]
    assert [ext.beyond(p, along=2.0, across=0.9) for p in ok] == [None] * 4
    assert "beyond the far bed ends" in ext.beyond(Pose(10.1, 0.0, 0.0), along=2.0, across=0.9)
    assert "start side" in ext.beyond(Pose(-2.1, 0.0, 0.0), along=2.0, across=0.9)
    assert "right of the right-most" in ext.beyond(Pose(4.0, -1.4, 0.0), along=2.0, across=0.9)
    assert "left of the left-most" in ext.beyond(Pose(4.0, 1.4, 0.0), along=2.0, across=0.9)
    # Home in the headland is on the field, with home_slack (0.2 m) round it, but no headland lies
    # beyond it: the box along is the bed ends' headland (issue 20: home 0.9 m out of the beds
    # carried the box 0.9 m past the field's edge).
    assert ext.beyond(Pose(-1.9, 0.0, 0.0), along=2.0, across=0.9, home_x=-1.5) is None
    assert ext.beyond(Pose(-2.1, 0.0, 0.0), along=2.0, across=0.9, home_x=-1.5) is not None
    assert ext.beyond(Pose(-2.6, 0.0, 0.0), along=2.0, across=0.9, home_x=-2.5) is None  # home deeper than the headland
    assert ext.beyond(Pose(-2.8, 0.0, 0.0), along=2.0, across=0.9, home_x=-2.5) is not None
    # Between two lines once, the box bounds it across only: along, past_exit measures.
    ext.see(Pose(2.0, 0.0, 0.0), _aisle(near=-2.0, far=6.0))
    assert ext.beyond(Pose(10.1, 0.0, 0.0), along=2.0, across=0.9) is None
    assert "right of the right-most" in ext.beyond(Pose(4.0, -1.4, 0.0), along=2.0, across=0.9)

def test_nothing_seen_across_is_no_limit_across() -> None:
    assert FieldExtent().beyond(Pose(0.0, -50.0, 0.0), along=2.0, across=0.9) is None


def test_sees_rows_needs_one_line_worth_the_name() -> None:
    assert sees_rows(_aisle())
    assert not sees_rows(None) and not sees_rows(NO_LINES)
    assert not sees_rows(PlantLines(0.0, (Line(0.4, 7, 0.0, 2.0), Line(-0.4, 30, 0.0, 0.2)), 1.0, True))


def test_the_sight_timer_counts_from_the_last_line_seen_and_restarts_on_reset() -> None:
    t = SightTimer()
    assert t.update(0.0, False) == 0.0
    assert t.update(4.0, False) == 4.0
    assert t.update(30.0, False) == 30.0  # a gap (standing for Idle) does not restart it
    assert t.update(31.0, True) == 0.0
    assert t.update(33.0, False) == 2.0
    t.reset()
    assert t.update(40.0, False) == 0.0


def test_the_progress_timer_counts_still_time_and_restarts_on_a_move_a_turn_or_a_gap() -> None:
    t = ProgressTimer(distance=0.2, turn=math.radians(15.0), max_gap=0.5)
    assert t.update(0.0, Pose(0.0, 0.0, 0.0)) == 0.0
    assert t.update(0.4, Pose(0.1, 0.1, 0.1)) == pytest.approx(0.4)  # within 0.2 m and 15 deg
    assert t.update(0.8, Pose(0.19, 0.0, 0.0)) == pytest.approx(0.8)
    assert t.update(1.2, Pose(0.25, 0.0, 0.0)) == 0.0  # moved
    assert t.update(1.6, Pose(0.25, 0.0, math.radians(16.0))) == 0.0  # turned
    assert t.update(2.0, Pose(0.25, 0.0, math.radians(16.0))) == pytest.approx(0.4)
    assert t.update(3.0, Pose(0.25, 0.0, math.radians(16.0))) == 0.0  # a gap of 1 s: not ticked meanwhile
    t.reset()
    assert t.update(3.2, Pose(0.25, 0.0, math.radians(16.0))) == 0.0
    with pytest.raises(ValueError):
        ProgressTimer(distance=0.0)


def test_along_the_localisers_bed_ends_win_over_the_lines_ends() -> None:
    ext = FieldExtent()
    ext.see(Pose(2.0, 0.0, 0.0), _one_side(near=-2.0, far=6.0))  # a line to x 8
    ext.see(Pose(9.0, -0.5, math.pi), _one_side(near=-4.0, far=0.5))  # a scan read half a turn wrong: to x 13
    assert ext.extent().x_hi == pytest.approx(13.0)
    lattice = Lattice(0.9, 1.7, -0.5, 9.5)  # the bed ends the localiser made landmarks of
    assert ext.extent(lattice=lattice).x_hi == pytest.approx(9.5)
    assert ext.extent(lattice=lattice).x_lo == pytest.approx(-0.5)
    assert ext.beyond(Pose(11.2, 0.0, 0.0), along=1.5, across=0.7, lattice=lattice) is not None
    assert ext.beyond(Pose(10.9, 0.0, 0.0), along=1.5, across=0.7, lattice=lattice) is None

def test_between_two_lines_the_robot_is_on_the_field_past_the_bed_ends_known() -> None:
    # A curved field: the outer aisles are longer, their far ends at a greater x of the rows frame than the
    # end the localiser made a landmark of in the first aisle (issue 20, seed 3 of the real fields).
    ext = FieldExtent()
    lattice = Lattice(0.85, 1.7, -0.6, 32.0)
    for x in (30.0, 32.0, 34.0, 35.0):  # aisle 2, its far end at 35.2 (seen up to 1.5 m ahead)
        ext.see(Pose(x, -3.4, 0.0), _aisle(near=-2.0, far=min(1.5, 35.2 - x)))
    assert ext.in_hi == pytest.approx(35.0)  # where it stood between the lines
    assert ext.extent(lattice=lattice).x_hi == pytest.approx(35.0)
    # Along, from the end of the aisle it left (35.2): not from the lattice's 32.0
    assert ext.beyond(Pose(36.6, -3.4, 0.0), along=1.5, across=0.7, lattice=lattice) is None
    assert ext.past_exit(Pose(36.6, -3.4, 0.0))[0] == pytest.approx(1.4)
    assert ext.past_exit(Pose(36.8, -3.4, 0.0))[0] == pytest.approx(1.6)

def test_lines_on_one_side_only_or_ending_ahead_are_not_between_lines() -> None:
    ext = FieldExtent()
    one_side = PlantLines(0.0, (Line(0.45, 40, -1.0, 3.0),), 1.0, True)
    ahead = _aisle(near=0.4, far=3.0)  # the bed ends ahead: in the headland, facing the beds
    wide = _aisle(half=1.2)  # no aisle: lines far beside (a headland lane between two fields' ends)
    assert not ext.between_lines(one_side) and not ext.between_lines(ahead) and not ext.between_lines(wide)
    assert ext.between_lines(_aisle())
    for found in (one_side, ahead, wide):
        ext.see(Pose(20.0, 0.0, 0.0), found)
    assert (ext.in_lo, ext.in_hi) == (0.0, 0.0)


def test_the_bounds_are_beyonds_own_test_and_the_revision_counts_what_widened_the_extent() -> None:
    """BeyondField compares the pose with ``bounds`` every tick and asks ``beyond`` only outside them:
    the two must agree on every pose, before any line is seen and after, with and without a lattice."""
    ext = FieldExtent()
    lattice = Lattice(0.9, 1.7, -0.5, 6.0)
    poses = [Pose(x, y, 0.0) for x in (-3.0, -1.6, -0.2, 0.0, 2.5, 6.9, 7.2, 9.0)
             for y in (-4.0, -2.5, -2.3, -1.7, 0.0, 0.1, 1.0, 3.0)] + [Pose(math.nan, 0.0, 0.0)]

    def agree() -> None:
        for lat in (None, lattice):
            x_min, x_max, y_min, y_max = ext.bounds(1.5, 0.7, -1.0, lat)
            for p in poses:
                inside = x_min <= p.x <= x_max and y_min <= p.y <= y_max
                on_field = ext.beyond(p, 1.5, 0.7, -1.0, lat) is None
                # Inside is on the field; outside is beyond, but for a NaN x (no comparison holds: the
                # leaf asks beyond() for every pose outside the box, and beyond() has the last word).
                assert on_field == inside or (math.isnan(p.x) and not inside), (p, lat)

    agree()  # nothing seen across: no limit across
    assert ext.revision == 0
    ext.see(Pose(2.0, -1.7, 0.0), _aisle())
    assert ext.revision == 1
    agree()
    ext.see(Pose(2.0, -1.7, 0.0), _aisle())  # the same lines again: nothing widened
    assert ext.revision == 1
    ext.see(Pose(4.0, -1.7, 0.0), _aisle())
    assert ext.revision == 2
    agree()


def test_between_a_plant_line_either_side_the_robot_is_on_the_field_whatever_the_bed_ends_known() -> None:
    # A ragged canopy around the scan's height: the localiser took a long gap's end at x 6.3 for
    # the far bed ends, but the robot at x 7.9 still has plant lines either side, running 0.5 m past it.
    ext = FieldExtent()
    lattice = Lattice(0.9, 1.7, 0.0, 6.3)
    assert ext.beyond(Pose(7.9, 0.0, 0.0), along=1.5, across=0.7, lattice=lattice) is not None
    ext.see(Pose(7.9, 0.0, 0.0), _aisle(near=-3.0, far=0.5))
    assert ext.extent(lattice=lattice).x_hi == pytest.approx(7.9)  # where it stands, not where the lines end
    assert ext.beyond(Pose(9.5, 0.0, 0.0), along=1.5, across=0.7, lattice=lattice) is None  # along: past_exit's
    assert ext.past_exit(Pose(9.5, 0.0, 0.0))[0] == pytest.approx(1.1)  # from the lines' end at 8.4
    # facing back, the same lines read the other way round: the end ahead of it is the start side's
    ext.see(Pose(7.9, 0.0, math.pi), _aisle(near=-0.5, far=3.0))
    assert ext.extent(lattice=lattice).x_hi == pytest.approx(7.9)
    d, end = ext.past_exit(Pose(9.5, 0.0, math.pi))
    assert d == pytest.approx(1.1) and math.cos(end.direction) > 0.99
    # the start side likewise
    ext.see(Pose(-0.5, 0.0, 0.0), _aisle(near=-1.0, far=3.0))
    assert ext.extent(lattice=lattice).x_lo == pytest.approx(-0.5)
    # lines that end behind or start ahead of the robot are no aisle it is in: the ends stay
    before = ext.exits
    ext.see(Pose(12.0, 0.0, 0.0), _aisle(near=-3.0, far=-0.5))
    ext.see(Pose(12.0, 0.0, 0.0), _aisle(near=0.5, far=3.0))
    assert ext.extent(lattice=lattice).x_hi == pytest.approx(7.9) and ext.exits == before

def test_a_line_beside_the_robot_carries_the_field_no_farther_than_the_bed_ends() -> None:
    # Issue 20, seed 32: a crate 1.7 m past the bed ends (est 22.2), in line with the aisle's left plant
    # line. The line fitted beside the robot in the aisle ran on over the gap into the crate's side (from
    # 2.6 m behind the robot to 3.4 m ahead); past the bed ends the crate's side alone rode along with it.
    ext = FieldExtent()
    lattice = Lattice(0.9, 1.7, 0.0, 22.2)
    ext.see(Pose(20.0, 0.0, 0.0), PlantLines(0.0, (Line(0.45, 60, -2.6, 3.4), Line(-0.45, 40, -2.6, 2.2)), 1.0, True))
    assert ext.extent(lattice=lattice).x_hi == pytest.approx(22.2)  # the localiser's bed end: not 22.6, not 23.4
    for x in (23.0, 24.0, 25.0, 26.0):  # past the bed ends: the crate's side beside it, nothing on the right
        ext.see(Pose(x, 0.0, 0.0), PlantLines(0.0, (Line(0.45, 30, -0.6, 0.6),), x, True))
    assert ext.extent(lattice=lattice).x_hi == pytest.approx(22.2)
    # no points given: the end of the aisle it left is the nearer line's (22.2), never the crate's
    assert ext.past_exit(Pose(23.8, 0.0, 0.0))[0] == pytest.approx(1.6)

def _line_ahead(near: float, far: float, offset: float = 0.45, n: int = 30) -> Line:
    return Line(offset, n, near, far)


def _ride(ends: "EndsWithRobot", scans: list[tuple[float, tuple[Line, ...]]], direction: float = 0.0) -> list[bool]:
    return [ends.update(travel, 0.0, PlantLines(direction, lines, travel, True)) for travel, lines in scans]


def test_lines_that_come_to_run_beside_the_robot_as_it_drives_are_the_field() -> None:
    # Entering an aisle: the bed ends 0.5 m ahead, then beside the robot, then behind it.
    ends = EndsWithRobot(stretch=1.0, stretches=1)
    scans = [(0.1 * k, (_line_ahead(0.5 - 0.1 * k, 2.9), _line_ahead(0.5 - 0.1 * k, 2.9, -0.45))) for k in range(40)]
    assert not any(_ride(ends, scans)) and ends.count == 0


def test_lines_that_keep_starting_ahead_ride_along_and_are_not_the_field() -> None:
    # A tilted scan: the canopies' tops seen from 0.3 to 1.4 m ahead, whatever the robot drives.
    ends = EndsWithRobot(stretch=1.0, stretches=2)
    scans = [(0.1 * k, (_line_ahead(0.3 + 0.2 * (k % 3), 1.4), _line_ahead(0.4, 2.8, -0.45))) for k in range(31)]
    held = _ride(ends, scans)
    assert not any(held[:20]) and held[-1] and ends.count == 3
    # a line beside the robot clears the count
    assert not _ride(ends, [(3.2, (_line_ahead(-0.7, 0.4),))])[0] and ends.count == 0


def test_lines_far_ahead_or_driving_across_them_or_a_turn_prove_nothing() -> None:
    # lines starting farther ahead than the stretch: not yet reached
    ends = EndsWithRobot(stretch=1.0, stretches=1)
    assert not any(_ride(ends, [(0.1 * k, (_line_ahead(2.0 - 0.1 * k, 2.9),)) for k in range(10)]))
    # driving along the headland, across the lines: the robot never reaches them
    ends = EndsWithRobot(stretch=1.0, stretches=1)
    assert not any(_ride(ends, [(0.2 * k, (_line_ahead(0.3, 1.2),)) for k in range(20)], direction=math.pi / 2))
    # a turn restarts the stretch
    ends = EndsWithRobot(stretch=1.0, stretches=1)
    assert not ends.update(0.0, 0.0, PlantLines(0.0, (_line_ahead(0.3, 1.2),), 0.0, True))
    assert not ends.update(1.5, 0.5, PlantLines(0.0, (_line_ahead(0.3, 1.2),), 1.0, True))
    assert ends.update(2.6, 0.5, PlantLines(0.0, (_line_ahead(0.3, 1.2),), 2.0, True))


def _points(*runs: tuple[float, float, float], step: float = 0.25) -> np.ndarray:
    """Scan points (robot frame) every ``step`` m along x from a to b at y, per (y, a, b)."""
    xs, ys = [], []
    for y, a, b in runs:
        n = int(round((b - a) / step)) + 1
        xs += list(np.linspace(a, b, n))
        ys += [y] * n
    return np.array([xs, ys])


def test_a_line_runs_unbroken_to_its_first_gap_either_way() -> None:
    pts = _points((0.45, -2.0, 1.5), (0.45, 2.5, 3.0), (-0.45, -3.0, 3.0))
    assert unbroken(pts, 0.0, 0.45, 0.1, 0.6) == pytest.approx((-2.0, 1.5))  # the 1 m gap ends it
    assert unbroken(pts, 0.0, 0.45, 0.1, 1.2) == pytest.approx((-2.0, 3.0))  # a longer step bridges it
    assert unbroken(pts, 0.0, -0.45, 0.1, 0.6) == pytest.approx((-3.0, 3.0))
    assert unbroken(pts, 0.0, 1.5, 0.1, 0.6) == (0.0, 0.0)  # no such line: the robot's place
    # a gap beside the robot: the line runs on neither way from it
    assert unbroken(_points((0.45, -3.0, -1.0), (0.45, 1.0, 3.0)), 0.0, 0.45, 0.1, 0.6) == (0.0, 0.0)
    # turned: lines at 30 degrees in the robot frame
    d = math.radians(30.0)
    rot = np.array([[math.cos(d), -math.sin(d)], [math.sin(d), math.cos(d)]])
    assert unbroken(rot @ pts, d, 0.45, 0.1, 0.6) == pytest.approx((-2.0, 1.5))


def test_the_end_of_the_aisle_left_is_the_longer_beds_and_never_a_crate_beyond_a_gap() -> None:
    # Ragged ends: the left bed ends at x 10.0, the right at 9.4; a crate's side 1.2 m past the left
    # bed end, in line with it (issue 20, real field 104). The finder joins the crate to the left line.
    ext = FieldExtent()
    pose = Pose(9.3, 0.0, 0.0)
    pts = _points((0.45, 6.3, 10.0), (0.45, 11.2, 11.6), (-0.45, 6.3, 9.4)) - np.array([[9.3], [0.0]])
    lines = PlantLines(0.0, (Line(0.45, 20, -3.0, 2.3), Line(-0.45, 14, -3.0, 0.12)), 1.0, True)
    ext.see(pose, lines, pts)
    ahead, behind = ext.exits
    assert ahead.x == pytest.approx(10.0) and behind.x == pytest.approx(6.3)
    assert ext.past_exit(Pose(11.5, 0.0, 0.0))[0] == pytest.approx(1.5)
    # without the points, the nearer line's end: never the crate's
    ext2 = FieldExtent()
    ext2.see(pose, lines)
    assert ext2.exits[0].x == pytest.approx(9.42)


def test_the_end_of_the_aisle_left_does_not_drift_with_the_estimate() -> None:
    # The estimate along the rows runs 8 % over (real field 104): placed by each scan's pose, the end
    # of the aisle just left is where that pose put it, so the metres past it are those driven since.
    ext = FieldExtent()
    for k in range(20):
        x = -1.08 * k  # driving -x at 1.08 m per true m
        ext.see(Pose(x, 0.0, math.pi), _aisle(near=-3.0, far=min(3.0, 1.08 * (19 - k) + 0.1)))
    end_x = ext.exits[0].x
    assert end_x == pytest.approx(-1.08 * 19 - 0.1)
    assert ext.past_exit(Pose(end_x - 1.0, 0.0, math.pi))[0] == pytest.approx(1.0)


def test_an_aisle_driven_farther_than_any_before_it_by_a_quarter_and_two_metres_is_too_long() -> None:
    lengths = AisleLength(factor=1.25, slack=2.0)
    for x in np.arange(0.0, 10.01, 0.5):  # aisle 0: 10 m, no bound yet however far
        assert not lengths.update(True, 0, float(x))
    assert lengths.bound is None
    assert not lengths.update(False, 1, 10.5)  # the turn: aisle 0 finished
    assert lengths.longest == pytest.approx(10.0) and lengths.bound == pytest.approx(14.5)
    # Aisle 1, driven back down the rows (x falling): too long past 14.5 m.
    assert not lengths.update(True, 1, 10.0) and not lengths.update(True, 1, -4.4)
    assert lengths.update(True, 1, -4.6)
    # A trip home out of an aisle and back: the part after counts afresh, the bound the same.
    lengths = AisleLength()
    lengths.update(True, 0, 0.0), lengths.update(True, 0, 10.0), lengths.update(False, 1, 10.0)
    lengths.update(True, 1, 10.0), lengths.update(True, 1, 4.0)
    lengths.update(False, 1, 4.0)  # home and back
    assert not lengths.update(True, 1, 4.0) and not lengths.update(True, 1, -9.0)  # 13 m from where it came back
    assert lengths.longest == pytest.approx(10.0)
    lengths.restart(-9.0)  # the operator answered a call: this aisle from here
    assert not lengths.update(True, 1, -20.0) and lengths.update(True, 1, -24.6)


def test_an_aisle_with_a_break_is_no_measure_of_the_aisles() -> None:
    # Real field 30: an aisle crate's call in the first aisle (12.8 m), counted afresh from the answer,
    # made that aisle 6.4 m; the next aisles were "too long" at 10 m.
    lengths = AisleLength(factor=1.25, slack=2.0)
    lengths.update(True, 0, 0.7), lengths.update(True, 0, 7.0)
    lengths.restart(7.0)  # the call answered: counted afresh
    lengths.update(True, 0, 13.1)
    assert not lengths.update(False, 1, 13.5) and lengths.longest is None  # no measure: no bound yet
    for x in np.arange(13.0, -0.01, -0.5):  # aisle 1, whole: 13 m
        assert not lengths.update(True, 1, float(x))
    lengths.update(False, 2, -0.5)
    assert lengths.longest == pytest.approx(13.0) and lengths.bound == pytest.approx(18.25)
    # Aisle 2 left mid-way for a trip home: the part before and after are no measure either.
    lengths.update(True, 2, 0.0), lengths.update(True, 2, 5.0), lengths.update(False, 2, 5.0)
    lengths.update(True, 2, 5.0), lengths.update(True, 2, 6.0), lengths.update(False, 3, 6.0)
    assert lengths.longest == pytest.approx(13.0)
