"""The closed-loop pivot: done only once a scan confirms it, the place held against a slide the scans agree on, a stall turned harder."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.core.values import Goals
from rowpilot.estimation.headland import HeadlandPose
from rowpilot.estimation.pivot import PivotControl
from rowpilot.estimation.robot import DEFAULT_ROBOT
from tests.support.field_points import field_lines, segment_points

QUARTER = math.pi / 2


def test_it_turns_towards_the_heading_and_is_faced_only_once_a_later_scan_confirms_it() -> None:
    pivot = PivotControl()
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    step = pivot.step(HeadlandPose(0.5, 0.0, 0.0), QUARTER, 0.0, scan=None)
    assert step.state == "turning" and step.goals.turning > 0 and step.goals.forward == 0.0
    assert pivot.step(HeadlandPose(0.5, 0.0, 0.0), -QUARTER, 0.01, scan=None).goals.turning < 0
    # within the tolerance by dead reckoning: it stands and waits for a scan made after that
    step = pivot.step(HeadlandPose(0.5, 0.0, QUARTER - 0.01), QUARTER, 5.0, scan=4.9)
    assert step.state == "settling" and step.goals.turning == 0.0
    # the scan corrects the heading: 10 deg short, it turns on
    step = pivot.step(HeadlandPose(0.5, 0.0, QUARTER - 0.17), QUARTER, 5.4, scan=5.3)
    assert step.state == "turning" and step.goals.turning > 0
    pivot.step(HeadlandPose(0.5, 0.0, QUARTER), QUARTER, 6.0, scan=5.3)
    assert pivot.step(HeadlandPose(0.5, 0.0, QUARTER), QUARTER, 6.3, scan=6.2).state == "faced"


LINES = field_lines(length=10.0)  # the bed ends at x = 10: the headland frame's s is x - 10, c is y


def _scan(s: float, c: float, psi: float, seed: int = 0) -> np.ndarray:
    """The points a robot at (s, c, psi) in the headland frame sees of plants 0.15 m apart, robot frame."""
    return segment_points(LINES, 10.0 + s, c, math.degrees(psi), step=0.15, reach=4.0, noise=0.005, seed=seed)


def _seen_at(pivot: PivotControl, s: float, c: float, psi: float, scans: int = 3) -> None:
    for k in range(scans):
        pivot.observe(_scan(s, c, psi, seed=k + 1), psi)


def test_a_drift_the_scans_agree_on_is_driven_back_straight_before_it_turns_on() -> None:
    pivot = PivotControl(deadband=0.05, max_hold=0.5)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    pivot.observe(_scan(0.5, 0.0, 0.0), 0.0)  # the pivot's first scan: the place it holds
    _seen_at(pivot, 0.52, 0.02, 0.3)
    assert pivot.step(HeadlandPose(0.5, 0.0, 0.3), QUARTER, 0.1, None).state == "turning"  # within 5 cm
    # slid 0.1 m towards -c, facing -c half way (psi -45 deg, turning right): ahead of the place, back up
    _seen_at(pivot, 0.5, -0.1, -math.pi / 4)
    step = pivot.step(HeadlandPose(0.5, 0.0, -math.pi / 4), -QUARTER, 0.2, None)
    assert step.state == "holding" and step.goals == (0.0, -0.5) and step.drift == pytest.approx(0.1, abs=0.01)
    # back within half the deadband along the heading: turns on, though 7 cm off across the heading
    _seen_at(pivot, 0.45, -0.05, -math.pi / 4)
    step = pivot.step(HeadlandPose(0.5, 0.0, -math.pi / 4), -QUARTER, 0.2, None)
    assert step.state == "turning" and step.goals.turning < 0 and step.goals.forward == 0.0
    # facing the other way, a slide to -c is behind it: forward
    _seen_at(pivot, 0.5, -0.1, math.pi / 4)
    assert pivot.step(HeadlandPose(0.5, 0.0, math.pi / 4), QUARTER, 0.3, None).goals == (0.0, 0.5)


def test_a_re_fit_of_the_lines_that_moves_the_pose_is_no_drift() -> None:
    # nav_single_plants seed 1 (issue 21): standing, the headland pose walked 2 cm a scan as sparse
    # lines were re-fitted; driving that back, then calling "slid". The scans show no motion.
    pivot = PivotControl(deadband=0.05, slide=0.3)
    pivot.start(HeadlandPose(0.57, 0.0, 0.0), 0.0)
    t, psi = 0.0, 0.0
    while t < 4.0:
        psi -= 0.02
        pose = HeadlandPose(0.57 - 0.2 * t, 0.0, psi)  # 0.8 m in 4 s by the pose
        if round(t * 100) % 10 == 0:
            pivot.observe(segment_points(LINES, 10.57, 0.0, math.degrees(psi), step=0.3, reach=4.0, noise=0.005,
                                         seed=int(t * 10)), psi)
        step = pivot.step(pose, -math.pi, t, None)
        assert step.state == "turning" and step.drift < 0.03
        t += 0.05


def test_one_scan_s_jump_is_not_driven_back() -> None:
    pivot = PivotControl(deadband=0.05)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    pivot.observe(_scan(0.5, 0.0, 0.0), 0.0)
    _seen_at(pivot, 0.5, 0.0, 0.2)
    _seen_at(pivot, 0.5, -0.12, 0.6, scans=1)  # one scan says 12 cm
    assert pivot.step(HeadlandPose(0.5, 0.0, 0.6), QUARTER, 0.5, None).state == "turning"
    assert pivot.drift() == pytest.approx((0.0, 0.0), abs=0.01)
    _seen_at(pivot, 0.5, -0.12, 0.6, scans=2)  # three of five agree: it is there
    assert pivot.step(HeadlandPose(0.5, 0.0, 0.6), QUARTER, 0.6, None).goals == (0.0, 0.5)


def test_the_odometry_carries_a_measurement_while_it_drives_back() -> None:
    pivot = PivotControl(deadband=0.05, max_hold=0.5)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    pivot.observe(_scan(0.5, 0.0, 0.0), 0.0)
    _seen_at(pivot, 0.55, 0.0, 0.0)
    _seen_at(pivot, 0.6, 0.0, 0.0)  # 10 cm ahead
    assert pivot.step(HeadlandPose(0.5, 0.0, 0.0), QUARTER, 1.0, None).goals == (0.0, -0.5)
    speed = DEFAULT_ROBOT.motion(Goals(0.0, 0.5))[0]
    t = 1.0 + 0.085 / speed  # the backing goals, by the model, have driven 8.5 cm back: within half the deadband
    assert pivot.drift() is not None
    assert pivot.step(HeadlandPose(0.5, 0.0, 0.0), QUARTER, t, None).state == "turning"


def test_a_slide_past_the_bound_stops_it() -> None:
    pivot = PivotControl(slide=0.3)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    pivot.observe(_scan(0.5, 0.0, 0.0), 0.0)
    for c in (-0.07, -0.14, -0.21, -0.28):  # sliding down the slope, scan by scan
        _seen_at(pivot, 0.5, c, 0.0)
    assert pivot.step(HeadlandPose(0.5, 0.0, 0.0), QUARTER, 1.0, None).state == "turning"  # across: out of reach
    _seen_at(pivot, 0.5, -0.33, 0.0, scans=5)
    step = pivot.step(HeadlandPose(0.5, 0.0, 0.0), QUARTER, 1.1, None)
    assert step.state == "slid" and step.goals.turning == 0.0 and step.goals.forward == 0.0
    pivot.start(HeadlandPose(0.5, -0.33, 0.5), 2.0)  # a new pivot from there holds that place
    pivot.observe(_scan(0.5, -0.33, 0.5), 0.5)
    _seen_at(pivot, 0.5, -0.33, 0.5)
    assert pivot.step(HeadlandPose(0.5, -0.33, 0.5), QUARTER, 2.1, None).state == "turning"


def _pivot_with(progress: float, seconds: float = 6.0) -> PivotControl:
    """A pivot whose scans (every 0.4 s) show ``progress`` of the turn asked."""
    pivot = PivotControl(stall=2.0)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    psi, t = 0.0, 0.0
    while t < seconds:
        step = pivot.step(HeadlandPose(0.5, 0.0, psi), math.pi, t, scan=round(t / 0.4) * 0.4)
        psi += progress * DEFAULT_ROBOT.motion(step.goals)[1] * 0.01
        t += 0.01
    return pivot


def test_a_stall_the_scans_show_turns_it_harder_and_a_pivot_as_asked_does_not() -> None:
    assert _pivot_with(1.0).boost == 1.0
    assert _pivot_with(0.7).boost == 1.0
    stalled = _pivot_with(0.0)
    assert stalled.boost > 1.5
    # never past the full turning goal
    assert _pivot_with(0.0, seconds=60.0).step(HeadlandPose(0.5, 0.0, 0.0), math.pi, 61.0, None).goals.turning <= 1.0


def test_bad_bounds_are_refused() -> None:
    with pytest.raises(ValueError):
        PivotControl(slide=0.05, deadband=0.05)
    with pytest.raises(ValueError):
        PivotControl(max_hold=1.5)
    with pytest.raises(ValueError):
        PivotControl(window=2, agree=3)
    with pytest.raises(ValueError):
        PivotControl(budget=0)
    with pytest.raises(ValueError):
        PivotControl(unblock=0.0)


def _ticks(pivot: PivotControl, pose: HeadlandPose, t: float, n: int) -> float:
    """``n`` ticks of 10 ms from ``t`` (turning on the spot: the odometry stands); the time after them."""
    for _ in range(n):
        pivot.step(pose, QUARTER, t, None)
        t += 0.01
    return t


def test_with_a_budget_a_scan_is_matched_over_the_ticks_after_it_to_the_same_drift() -> None:
    whole, spread = PivotControl(deadband=0.05), PivotControl(deadband=0.05, budget=2)
    for pivot in (whole, spread):
        pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    pose, t = HeadlandPose(0.5, 0.0, -0.3), 0.0
    for k, scan in enumerate([_scan(0.5, 0.0, 0.0)] + [_scan(0.5, -0.1, -0.3, seed=k + 1) for k in range(3)]):
        psi = 0.0 if k == 0 else -0.3
        whole.observe(scan, psi)
        assert spread.observe(scan, psi) is None  # queued: no tick pays for a whole match
        if k == 3:
            assert whole.drift() is not None and spread.drift() is None  # the third scan not yet counted
        _ticks(whole, pose, t, 10)
        t = _ticks(spread, pose, t, 10)  # a scan every 10 ticks: time enough at 2 steps a tick
    assert whole.drift() is not None and spread.drift() == pytest.approx(whole.drift(), abs=1e-12)
    assert spread.drift() == pytest.approx((0.0, -0.1), abs=0.01) and spread.skipped == 0


def test_with_a_budget_a_scan_that_comes_while_one_is_matched_is_counted_not_matched() -> None:
    pivot = PivotControl(budget=1)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    pivot.observe(_scan(0.5, 0.0, 0.0), 0.0)
    pivot.observe(_scan(0.5, -0.1, 0.0, seed=1), 0.0)  # the reference is still being built
    assert pivot.skipped == 1
    t = _ticks(pivot, HeadlandPose(0.5, 0.0, 0.0), 0.0, 5)  # the reference ready
    for k in range(3):
        assert pivot.observe(_scan(0.5, -0.1, 0.0, seed=k + 2), 0.0) is None
        t = _ticks(pivot, HeadlandPose(0.5, 0.0, 0.0), t, 25)
    assert pivot.skipped == 1 and pivot.drift() == pytest.approx((0.0, -0.1), abs=0.01)
    # a new place to hold drops the match under way: the next scan is the new reference
    pivot.observe(_scan(0.5, -0.2, 0.0, seed=9), 0.0)
    pivot.hold_here()
    pivot.observe(_scan(0.5, -0.2, 0.0, seed=10), 0.0)
    assert pivot.skipped == 1 and pivot.drift() is None


def test_turning_and_holding_that_get_nowhere_for_its_patience_is_a_slide() -> None:
    pivot = PivotControl(patience=20.0, gain=math.radians(5.0))
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    t, state = 0.0, ""
    while t < 30.0:  # each burst of turning slides it back: the heading wavers 60-70 deg, short of 90
        psi = -math.radians(65.0 + 5.0 * math.sin(t))
        state = pivot.step(HeadlandPose(0.5, 0.0, psi), -QUARTER, t, None).state
        if state == "slid":
            break
        t += 0.1
    assert state == "slid" and 20.0 < t < 23.0


def test_a_pivot_held_by_an_obstacle_is_not_a_slide_however_long_it_is_held() -> None:
    # Real field 22: the pivot into the next aisle held by a crate in its sweep for 30 s was called
    # "the pivot slid"; the recovery's call says what it is (an obstacle).
    pivot = PivotControl(patience=20.0, gain=math.radians(5.0))
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    here = HeadlandPose(0.5, 0.0, -math.radians(50.0))
    states = {pivot.step(here, -QUARTER, 0.1 * k, None, blocked=True).state for k in range(600)}
    assert "slid" not in states
    # Let go, it gets nowhere: the patience counts from then.
    t = 60.0
    while pivot.step(here, -QUARTER, t, None).state != "slid":
        t += 0.1
        assert t < 90.0
    assert t == pytest.approx(80.0, abs=0.2)


def test_along_continuous_lines_the_odometry_stands_and_across_them_a_slide_still_shows() -> None:
    # the default field's continuous plant lines (issue 21): where the last ray hits a line's end moves
    # with the heading, and read as 6 cm of drift along the lines that was not there
    pivot = PivotControl(deadband=0.05)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    t, psi, c, step = 0.0, 0.0, 0.0, None
    for k in range(60):
        psi -= math.radians(1.5)
        c = -0.002 * k  # sliding 2 mm a scan across the lines
        pivot.observe(segment_points(LINES, 10.5, c, math.degrees(psi), step=0.03, reach=4.0, noise=0.005,
                                     seed=k), psi)
        t += 0.1
        step = pivot.step(HeadlandPose(0.5, 0.0, psi), -math.pi, t, None)
        drift = pivot.drift()
        assert drift is None or abs(drift[0]) < 0.015  # along the lines: the odometry's nil, near enough
        if step.state != "turning":
            break
    assert step is not None and step.state == "holding" and step.goals.forward < 0  # ahead of its place: back
    assert drift is not None and drift[1] == pytest.approx(c, abs=0.015) and -0.07 < c < -0.045


def test_scans_that_disagree_a_while_leave_the_next_guess_where_they_last_agreed() -> None:
    # terrain_along_3 in the MuJoCo world (issue 21): sliding on while a few scans disagreed, the next
    # scans were laid from the odometry's nil, 15 cm behind, and three agreed on a wrong 0.47 m: "slid"
    pivot = PivotControl(deadband=0.05, slide=0.3)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    pivot.observe(_scan(0.5, 0.0, 0.0), 0.0)
    for c in (-0.03, -0.06, -0.09, -0.12):
        _seen_at(pivot, 0.5, c, 0.0)
    assert pivot.drift() == pytest.approx((0.0, -0.12), abs=0.01)
    for c in (-0.02, -0.2, -0.06, -0.18, -0.08):  # five that disagree (the window's)
        pivot._seen = (pivot._seen + [(0.0, c, 0.0, 0.0)])[-pivot.window:]
    assert pivot.drift() is None
    for c in (-0.15, -0.18, -0.21):  # on down the slope
        _seen_at(pivot, 0.5, c, 0.0)
    assert pivot.drift() == pytest.approx((0.0, -0.21), abs=0.015)


def test_a_drive_back_that_is_stopped_is_not_asked_again_until_it_has_turned_on() -> None:
    # MuJoCo terrain_across_6: slid 0.1 m down the slope mid-pivot, facing a raised bed's end face 0.15 m
    # ahead; the drive back (forward) was stopped by ObstacleStop tick after tick until the patience ran out.
    pivot = PivotControl(deadband=0.05, max_hold=0.5)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    pivot.observe(_scan(0.5, 0.0, 0.0), 0.0)
    _seen_at(pivot, 0.5, -0.1, math.pi / 4)
    here = HeadlandPose(0.5, 0.0, math.pi / 4)
    assert pivot.step(here, QUARTER, 0.1, None).goals == (0.0, 0.5)  # behind it: forward
    assert pivot.step(here, QUARTER, 0.11, None, blocked=False).goals == (0.0, 0.5)  # not stopped: on
    step = pivot.step(here, QUARTER, 0.12, None, blocked=True)  # stopped: it turns on instead
    assert step.state == "turning" and step.goals.turning > 0 and step.drift == pytest.approx(0.1, abs=0.01)
    assert pivot.step(here, QUARTER, 0.13, None, blocked=False).state == "turning"  # its turn was not stopped
    # turned on 20 deg (the drift the same): the drive back is asked again
    _seen_at(pivot, 0.5, -0.1, math.pi / 4 + 0.36)
    step = pivot.step(HeadlandPose(0.5, 0.0, math.pi / 4 + 0.36), QUARTER, 0.2, None)
    assert step.state == "holding"
    # the slide bound still counts while it turns on instead
    pivot = PivotControl(deadband=0.05, max_hold=0.5, slide=0.12)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    pivot.observe(_scan(0.5, 0.0, 0.0), 0.0)
    _seen_at(pivot, 0.5, -0.1, math.pi / 4)
    pivot.step(here, QUARTER, 0.1, None)
    assert pivot.step(here, QUARTER, 0.11, None, blocked=True).state == "turning"
    _seen_at(pivot, 0.5, -0.15, math.pi / 4)
    assert pivot.step(here, QUARTER, 0.12, None, blocked=True).state == "slid"
