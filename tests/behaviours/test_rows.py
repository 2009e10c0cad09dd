"""Row following on the plant lines: FitRows (the one finder, once a scan), the steering, and row end versus gap."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.core import keys
from rowpilot.behaviours.rows import BetweenLines, FitRows, FollowRow, RowEnded
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core.values import Goals
from rowpilot.estimation.plantlines import NO_AISLE as NO_FIT, AisleFit, aisle, find_lines

from tests.support.field_points import field_lines, segment_points


def aisle_points(x: float, y: float = 0.0, heading_deg: float = 0.0, gaps=None, noise: float = 0.01, **kw):
    return segment_points(field_lines(gaps=gaps, **kw), x, y, heading_deg, noise=noise)


def fit_rows(points, width: float) -> AisleFit:
    return aisle(find_lines(points, 0.0), points, width)


def test_fit_rows_measures_the_aisle_width() -> None:
    h = LeafHarness(FitRows(width=0.9), {keys.SCAN_POINTS: aisle_points(5.0, aisle=1.1), keys.SCAN_TIME: 1.0})
    h.tick()
    assert h.get(keys.ROW_FIT).width == pytest.approx(1.1, abs=0.02)
    assert h.get(keys.ROW_LINES).found and len(h.get(keys.ROW_LINES).lines) >= 4  # every line, for the other leaves
    # one line only: the width measured is kept and gives the middle
    h.set_key(keys.SCAN_POINTS, aisle_points(5.0, aisle=1.1, gaps={2: [(2.0, 8.0)]}))
    h.set_key(keys.SCAN_TIME, 2.0)
    h.tick()
    fit = h.get(keys.ROW_FIT)
    assert fit.right is None and fit.middle() == pytest.approx(0.0, abs=0.02)


def test_fit_rows_finds_once_a_scan_and_tracks_the_rows_as_the_robot_turns() -> None:
    h = LeafHarness(FitRows(search=6.0), {keys.SCAN_POINTS: aisle_points(5.0), keys.SCAN_TIME: 1.0,
                                           keys.GOALS: Goals(0.0, 0.0)})
    h.tick()
    first = h.get(keys.ROW_LINES)
    h.set_key(keys.SCAN_POINTS, aisle_points(5.0, heading_deg=-20.0))  # turned 20 deg right since
    h.tick()
    assert h.get(keys.ROW_LINES) is first  # the same scan time: not found again
    h.set_key(keys.SCAN_TIME, 2.0)
    h.set_key(keys.GOALS, Goals(-0.2 / 1.25 / 1.0, 0.0))  # 0.2 rad/s right for the last second (20 deg is 0.35 rad)
    h.tick()
    # Only 6 deg searched either side of 11.5 deg (0.2 rad turned): the rows at 20 deg are found, tracked.
    assert math.degrees(h.get(keys.ROW_LINES).direction) == pytest.approx(20.0, abs=0.5)


def steer(fit: AisleFit) -> float:
    h = LeafHarness(FollowRow(), {keys.ROW_FIT: fit})
    assert h.tick() == Status.SUCCESS
    return h.get(keys.GOALS).turning


def test_follow_row_holds_a_sidestep_in_its_aisle_its_way_until_past() -> None:
    from rowpilot.estimation.localiser import Pose
    from rowpilot.estimation.recovery import Sidestep

    fit = fit_rows(aisle_points(5.0), 0.9)  # centred
    step = Sidestep(-0.05, 0, 1, 5.0, 6.0)  # 5 cm right of the middle, driving +x from x 5 to 6
    h = LeafHarness(FollowRow(), {keys.ROW_FIT: fit, keys.SIDESTEP: step, keys.POSE: Pose(5.2, 0.0, 0.0),
                                  keys.POSE_AISLE: 0})
    h.tick()
    assert h.get(keys.GOALS).turning < -0.1 and "0.05 m right of the middle" in h.leaf.feedback_message
    for pose, aisle_ in ((Pose(6.1, 0.0, 0.0), 0), (Pose(5.2, 0.0, math.pi), 0), (Pose(5.2, 0.0, 0.0), 1)):
        h.set_key(keys.POSE, pose)
        h.set_key(keys.POSE_AISLE, aisle_)
        h.tick()  # past it, the other way along, another aisle: the middle again
        assert abs(h.get(keys.GOALS).turning) < 0.02 and h.leaf.feedback_message == "on the plant lines"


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


def test_follow_row_says_what_it_does_every_tick_no_message_outlives_its_tick() -> None:
    h = LeafHarness(FollowRow(), {keys.ROW_FIT: NO_FIT})
    h.tick()
    assert h.leaf.feedback_message == "no plant line: stopped"
    h.set_key(keys.ROW_FIT, fit_rows(aisle_points(5.0), 0.9))
    h.tick()
    assert h.leaf.feedback_message == "on the plant lines" and h.get(keys.GOALS).forward == 1.0


# --- BetweenLines: in an aisle by the scan alone (the re-judgement after a call answered) -------------

def between(points) -> Status:
    return LeafHarness(BetweenLines(), {keys.ROW_FIT: fit_rows(points, 0.9)}).tick()


def test_between_lines_in_an_aisle_facing_either_way_along_it() -> None:
    assert between(aisle_points(5.0)) == Status.SUCCESS
    assert between(aisle_points(9.4)) == Status.SUCCESS  # put back 0.6 m short of the bed ends
    assert between(aisle_points(5.0, heading_deg=180.0)) == Status.SUCCESS


def test_not_between_lines_in_the_headland_or_across_the_rows() -> None:
    assert between(aisle_points(10.6)) == Status.FAILURE  # out of the aisle: the lines end behind
    assert between(aisle_points(10.6, y=-0.85, heading_deg=-90.0)) == Status.FAILURE  # along the headland lane
    askew = AisleFit(math.tan(math.radians(20.0)), 0.45, -0.45, 2.0, 2.0, 0, 0.9)  # lines 20 deg off the heading
    assert LeafHarness(BetweenLines(), {keys.ROW_FIT: askew}).tick() == Status.FAILURE
    narrow = AisleFit(0.0, 0.25, -0.25, 2.0, 2.0, 0, 0.9)  # two lines 0.5 m apart: a crate's sides, no aisle
    assert LeafHarness(BetweenLines(), {keys.ROW_FIT: narrow}).tick() == Status.FAILURE
    assert LeafHarness(BetweenLines(), {keys.ROW_FIT: NO_FIT}).tick() == Status.FAILURE


def test_after_an_answer_the_first_settled_scan_is_searched_along_the_robot_too() -> None:
    # The robot turned 60 deg in its aisle (the finder tracked the rows round to -60 deg), then the
    # operator set it back along the aisle and pressed "resolved": the tracked direction is 60 deg off.
    def put_back(answered: bool) -> AisleFit:
        h = LeafHarness(FitRows(settle=0.5), {keys.SCAN_POINTS: aisle_points(5.0), keys.SCAN_TIME: 0.0,
                                              keys.GOALS: Goals(0.0, 0.0), keys.HELP_ANSWERS: 0})
        for k, deg in enumerate(range(0, 65, 5)):
            h.set_key(keys.SCAN_POINTS, aisle_points(5.0, heading_deg=float(deg)))
            h.set_key(keys.SCAN_TIME, 0.1 * (k + 1))
            h.tick()
        assert h.get(keys.ROW_LINES).direction == pytest.approx(math.radians(-60.0), abs=0.05)
        if answered:
            h.set_key(keys.HELP_ANSWERS, 1)
        for k in range(7):
            h.set_key(keys.SCAN_POINTS, aisle_points(5.0))
            h.set_key(keys.SCAN_TIME, 2.0 + 0.1 * k)
            h.tick()
        return h.get(keys.ROW_FIT)

    fit = put_back(answered=True)
    assert fit.heading == pytest.approx(0.0, abs=0.02) and fit.middle() == pytest.approx(0.0, abs=0.03)
    assert LeafHarness(BetweenLines(), {keys.ROW_FIT: fit}).tick() == Status.SUCCESS
    assert LeafHarness(BetweenLines(), {keys.ROW_FIT: put_back(answered=False)}).tick() == Status.FAILURE
