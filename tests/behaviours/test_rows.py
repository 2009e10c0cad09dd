"""Row following on fitted plant lines: the fit, the steering, and row end versus gap."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.core import keys
from rowpilot.behaviours.rows import NO_FIT, FitRows, FollowRow, RowEnded, RowFit, fit_rows
from rowpilot.behaviours.testing import LeafHarness, Status

from tests.support.field_points import field_lines, segment_points


def aisle_points(x: float, y: float = 0.0, heading_deg: float = 0.0, gaps=None, noise: float = 0.01, **kw):
    return segment_points(field_lines(gaps=gaps, **kw), x, y, heading_deg, noise=noise)


def test_fit_finds_both_lines_offset_and_heading() -> None:
    fit = fit_rows(aisle_points(5.0, y=0.1, heading_deg=5.0), 0.9)
    # 0.1 m left of the middle, turned 5 deg left: the middle is 0.1 m to the right, the rows point right.
    assert fit.middle() == pytest.approx(-0.1 / math.cos(math.radians(5)), abs=0.01)
    assert fit.heading == pytest.approx(math.radians(-5.0), abs=0.01)
    assert fit.left - fit.right == pytest.approx(0.9 / math.cos(math.radians(5)), abs=0.02)


def test_outliers_do_not_pull_the_fit() -> None:
    pts = aisle_points(5.0)
    stray = np.array([[0.5, 0.8, 1.0, -0.6, 1.2], [0.3, 0.35, 0.6, -0.28, -0.7]])  # leaves, a stalk, a crate corner
    fit = fit_rows(np.hstack((pts, stray)), 0.9)
    assert fit.left == pytest.approx(0.45, abs=0.01) and fit.right == pytest.approx(-0.45, abs=0.01)
    assert fit.heading == pytest.approx(0.0, abs=0.005)


def test_one_line_missing_uses_the_other_and_the_measured_width() -> None:
    # aisle 0's lower plant line (line 2) has a gap longer than the fit's reach (1.5 m) each way
    fit = fit_rows(aisle_points(5.0, y=0.05, gaps={2: [(3.3, 6.7)]}), 0.9)
    assert fit.right is None and fit.left is not None
    assert fit.middle() == pytest.approx(-0.05, abs=0.01)


def test_no_line_no_fit() -> None:
    fit = fit_rows(np.zeros((2, 0)), 0.9)
    assert fit.middle() is None and fit.heading == 0.0


def test_fit_rows_measures_the_aisle_width() -> None:
    h = LeafHarness(FitRows(width=0.9), {keys.SCAN_POINTS: aisle_points(5.0, aisle=1.1), keys.SCAN_TIME: 1.0})
    h.tick()
    assert h.get(keys.ROW_FIT).width == pytest.approx(1.1, abs=0.02)
    # one line only: the width measured is kept and gives the middle
    h.set_key(keys.SCAN_POINTS, aisle_points(5.0, aisle=1.1, gaps={2: [(2.0, 8.0)]}))
    h.set_key(keys.SCAN_TIME, 2.0)
    h.tick()
    fit = h.get(keys.ROW_FIT)
    assert fit.right is None and fit.middle() == pytest.approx(0.0, abs=0.02)


def steer(fit: RowFit) -> float:
    h = LeafHarness(FollowRow(), {keys.ROW_FIT: fit})
    assert h.tick() == Status.SUCCESS
    return h.get(keys.GOALS).turning


def test_follow_row_steers_back_to_the_middle_and_the_heading() -> None:
    assert steer(fit_rows(aisle_points(5.0, y=0.1), 0.9)) < -0.1  # left of the middle: turn right
    assert steer(fit_rows(aisle_points(5.0, y=-0.1), 0.9)) > 0.1
    assert steer(fit_rows(aisle_points(5.0, heading_deg=8.0), 0.9)) < -0.1  # turned left: turn right
    assert abs(steer(fit_rows(aisle_points(5.0), 0.9))) < 0.02
    assert steer(NO_FIT) == 0.0


def ended(x: float, gaps=None, blocked: bool = False, **kw) -> bool:
    fit = fit_rows(aisle_points(x, gaps=gaps), 0.9)
    h = LeafHarness(RowEnded(**kw), {keys.ROW_FIT: fit, keys.OBSTACLE_BLOCKED: blocked})
    return h.tick() == Status.SUCCESS


def test_a_row_end_is_seen_once_the_lines_end_behind() -> None:
    assert not ended(9.0)
    assert not ended(10.3)  # lines end 0.3 m behind: not out far enough
    assert ended(10.6)


def test_a_gap_on_both_sides_is_not_a_row_end() -> None:
    # both plant lines of aisle 0 stop for 2.5 m; the robot 0.6 m into the gap sees them go on
    gaps = {1: [(4.0, 6.5)], 2: [(4.0, 6.5)]}
    assert not ended(4.6, gaps=gaps)
    assert not ended(5.5, gaps=gaps)


def test_an_obstacle_ends_the_run_out_early() -> None:
    assert not ended(10.4)
    assert ended(10.4, blocked=True)


def test_no_line_ends_a_row_only_after_one_was_seen() -> None:
    h = LeafHarness(RowEnded(), {keys.ROW_FIT: NO_FIT, keys.OBSTACLE_BLOCKED: False})
    assert h.tick() == Status.FAILURE  # start-up: no scan yet, no row seen
    h.set_key(keys.ROW_FIT, fit_rows(aisle_points(9.0), 0.9))
    assert h.tick() == Status.FAILURE
    h.set_key(keys.ROW_FIT, NO_FIT)  # the lines are gone (something carried the run-out on)
    assert h.tick() == Status.SUCCESS
    assert h.tick() == Status.FAILURE  # and only once
