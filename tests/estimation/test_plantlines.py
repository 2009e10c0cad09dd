"""The one plant-line finder: the lines of a scan, their direction, and the aisle the robot is in."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.estimation.plantlines import NO_LINES, AisleFit, Line, aisle, find_lines, median
from tests.support.field_points import field_lines, segment_points


def scan(x: float, y: float = 0.0, heading_deg: float = 0.0, gaps=None, noise: float = 0.01, **kw) -> np.ndarray:
    return segment_points(field_lines(gaps=gaps, **kw), x, y, heading_deg, step=0.05, noise=noise)


def offsets(found) -> list[float]:
    return [round(ln.offset, 2) for ln in found.lines]


def test_it_finds_every_line_across_and_their_direction() -> None:
    # 0.1 m left of aisle 0's middle, turned 5 deg left: the rows run 5 deg to the right of the robot.
    found = find_lines(scan(5.0, y=0.1, heading_deg=5.0), prior=0.0)
    assert found.found and math.degrees(found.direction) == pytest.approx(-5.0, abs=0.1)
    assert offsets(found) == [-2.25, -1.35, -0.55, 0.35, 1.15]  # the lines of the beds either side, robot-centred
    middle = next(ln for ln in found.lines if ln.offset > 0)
    assert middle.far == pytest.approx(3.0, abs=0.1) and middle.near == pytest.approx(-3.0, abs=0.1)  # the LIDAR's reach


def test_facing_the_other_way_the_lines_are_the_same_mirrored() -> None:
    ahead, back = find_lines(scan(5.0, heading_deg=3.0), 0.0), find_lines(scan(5.0, heading_deg=183.0), 0.0)
    assert ahead.direction == pytest.approx(back.direction, abs=0.002)  # lines have no sense: within +-pi/2
    assert offsets(back) == [-o for o in reversed(offsets(ahead))]


def test_outliers_do_not_pull_a_line() -> None:
    pts = scan(5.0)
    stray = np.array([[0.5, 0.8, 1.0, -0.6, 1.2, 0.7], [0.38, 0.39, 0.6, -0.28, -0.7, 0.52]])  # leaves, a crate corner
    found = find_lines(np.hstack((pts, stray)), 0.0)
    assert {-0.45, 0.45} <= set(offsets(found))
    assert abs(found.direction) < 0.003


def test_a_line_with_a_gap_is_one_line_reaching_past_the_gap() -> None:
    found = find_lines(scan(5.0, gaps={1: [(4.0, 6.5)]}), 0.0)
    left = next(ln for ln in found.lines if ln.offset > 0)
    assert left.near < -0.9 and left.far > 1.4 and left.n < 80  # seen either side of the 2.5 m gap


def test_it_searches_round_the_prior_only() -> None:
    pts = scan(5.0, heading_deg=-15.0)
    assert math.degrees(find_lines(pts, math.radians(14.0), math.radians(6.0)).direction) == pytest.approx(15.0, abs=0.1)
    wrong = find_lines(pts, math.radians(-20.0), math.radians(6.0))  # 35 deg off: the rows are not there
    assert abs(math.degrees(wrong.direction) - 15.0) > 5.0


def test_no_points_no_lines_and_the_prior_kept() -> None:
    found = find_lines(np.zeros((2, 0)), prior=0.3, time=2.0)
    assert not found.found and found.direction == 0.3 and found.time == 2.0 and found.lines == ()
    assert NO_LINES.lines == () and not NO_LINES.found


def test_the_aisle_is_the_nearest_line_either_side() -> None:
    pts = scan(5.0, y=0.1, heading_deg=5.0)
    fit = aisle(find_lines(pts, 0.0), pts, 0.9)
    assert fit.middle() == pytest.approx(-0.1 / math.cos(math.radians(5)), abs=0.01)
    assert fit.heading == pytest.approx(math.radians(-5.0), abs=0.002)
    assert fit.left - fit.right == pytest.approx(0.9 / math.cos(math.radians(5)), abs=0.02)
    assert fit.left_end == pytest.approx(2.8, abs=0.2)  # the farthest plant of the line ahead, x m


def test_one_line_missing_the_middle_comes_from_the_other_and_the_width() -> None:
    pts = scan(5.0, y=0.05, gaps={2: [(0.0, 10.0)]})
    fit = aisle(find_lines(pts, 0.0), pts, 0.9)
    assert fit.right is None and fit.left is not None and fit.middle() == pytest.approx(-0.05, abs=0.01)


def test_past_the_bed_end_the_lines_end_behind_and_nothing_is_ahead() -> None:
    pts = scan(10.6)
    fit = aisle(find_lines(pts, 0.0), pts, 0.9)
    assert fit.left_end == pytest.approx(-0.6, abs=0.05) and fit.right_end == pytest.approx(-0.6, abs=0.05)
    assert fit.ahead == 0
    going_on = scan(5.0)
    assert aisle(find_lines(going_on, 0.0), going_on, 0.9).ahead > 20  # the lines go on beyond reach ahead


def test_a_stub_is_no_line_to_steer_on() -> None:
    stub = AisleFit(None, None, None, None, None, 0, 0.9)
    found = find_lines(scan(5.0), 0.0)._replace(lines=(Line(0.45, 12, -0.2, 0.2),))  # 0.4 m of a line
    assert aisle(found, np.zeros((2, 0)), 0.9) == stub


def test_median() -> None:
    assert median([3.0, 1.0, 2.0]) == 2.0 and median([4.0, 1.0, 2.0, 3.0]) == 2.5
    with pytest.raises(ValueError):
        median([])


def test_a_crate_in_line_with_one_plant_line_past_the_bed_end_does_not_carry_the_line_on() -> None:
    # Real field 4: 0.6 m out of the beds, a crate 0.4-1.0 m beyond them in line with the left line.
    # The line finder joins it to the line (a gap is no row end); the row's end is the bed end.
    crate = [(10.4, 0.45, 11.0, 0.45)]
    pts = segment_points(field_lines() + crate, 10.6, 0.0, 0.0, step=0.05, noise=0.01)
    found = find_lines(pts, 0.0)
    left = min((ln for ln in found.lines if ln.offset > 0), key=lambda ln: ln.offset)
    assert left.far == pytest.approx(0.4, abs=0.05)  # the finder's line reaches the crate's far side
    fit = aisle(found, pts, 0.9)
    assert fit.left_end == pytest.approx(-0.6, abs=0.05) and fit.right_end == pytest.approx(-0.6, abs=0.05)


def test_a_crate_s_side_in_the_aisle_s_mouth_past_the_bed_end_is_not_the_aisle_s_line() -> None:
    # Real field 17: a crate 0.5-1.2 m beyond the bed ends, its side face 0.2 m inside the left line (over
    # the bed's end and the aisle's mouth). Its side is a line of its own, nearer than the plant line; it
    # begins only past the plant line's end, so the plant line stays the aisle's and the row ends there.
    crate = [(10.5, 0.25, 11.2, 0.25), (10.5, 0.25, 10.5, 0.7)]
    pts = segment_points(field_lines() + crate, 9.6, 0.0, 0.0, step=0.05, noise=0.01)
    found = find_lines(pts, 0.0)
    assert any(abs(ln.offset - 0.25) < 0.05 and ln.near > 0.5 for ln in found.lines)  # the crate's side, found
    fit = aisle(found, pts, 0.9)
    assert fit.left == pytest.approx(0.45, abs=0.03) and fit.right == pytest.approx(-0.45, abs=0.03)
    assert fit.left_end == pytest.approx(0.4, abs=0.06) and fit.right_end == pytest.approx(0.4, abs=0.06)
    # Beside the robot, a crate against the bed inside the aisle, with the plant line running on past it,
    # is the nearest line still (the follower keeps off it).
    inside = [(9.4, 0.25, 10.1, 0.25)]
    pts = segment_points(field_lines() + inside, 8.0, 0.0, 0.0, step=0.05, noise=0.01)
    assert aisle(find_lines(pts, 0.0), pts, 0.9).left == pytest.approx(0.25, abs=0.03)


def test_a_gap_in_one_line_mid_row_keeps_its_end_where_its_points_end() -> None:
    # The left line (line 1) broken from 5.4 to 6.0 m, the robot at 5 m: the right line runs on beside it.
    pts = segment_points(field_lines(gaps={1: [(5.4, 6.0)]}), 5.0, 0.0, 0.0, step=0.05, noise=0.01)
    fit = aisle(find_lines(pts, 0.0), pts, 0.9)
    assert fit.left_end == pytest.approx(fit.right_end, abs=0.1) and fit.left_end > 2.0


def test_a_hole_in_a_ragged_canopy_beside_the_robot_is_no_bed_end() -> None:
    # The MuJoCo world's canopy_straddle: canopies round the scan's height leave holes. The left line
    # seen up to the robot (a hole from there), the right broken from 1.5 m behind it to 0.1 m ahead and
    # going on: the right line ran well short of the left's end, so its part ahead is the row's.
    pts = segment_points(field_lines(gaps={1: [(8.5, 10.0)], 2: [(7.0, 8.6)]}), 8.5, 0.0, 0.0, step=0.05, noise=0.01)
    fit = aisle(find_lines(pts, 0.0), pts, 0.9)
    assert fit.right_end == pytest.approx(1.5, abs=0.1)
