"""The closed-loop pivot: done only once a scan confirms it, the place held against a slide, a stall turned harder."""

from __future__ import annotations

import math

import pytest

from rowpilot.estimation.headland import HeadlandPose
from rowpilot.estimation.pivot import PivotControl
from rowpilot.estimation.robot import DEFAULT_ROBOT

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


def test_a_drift_past_the_deadband_is_driven_back_straight_before_it_turns_on() -> None:
    pivot = PivotControl(deadband=0.05, max_hold=0.5)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    assert pivot.step(HeadlandPose(0.52, 0.02, 0.3), QUARTER, 0.1, None).state == "turning"  # within 5 cm
    # slid 0.1 m towards -c, facing -c half way (psi -45 deg, turning right): ahead of the place, back up
    step = pivot.step(HeadlandPose(0.5, -0.1, -math.pi / 4), -QUARTER, 0.2, None)
    assert step.state == "holding" and step.goals == (0.0, -0.5) and step.drift == pytest.approx(0.1)
    # still more than half the deadband ahead along the heading: on backing
    assert pivot.step(HeadlandPose(0.5, -0.04, -math.pi / 4), -QUARTER, 0.3, None).goals == (0.0, -0.5)
    # back within it: turns on, though 2 cm off across the heading
    step = pivot.step(HeadlandPose(0.5, -0.02, -math.pi / 4), -QUARTER, 0.4, None)
    assert step.state == "turning" and step.goals.turning < 0 and step.goals.forward == 0.0
    # facing the other way, the same slide is behind it: forward
    assert pivot.step(HeadlandPose(0.5, -0.1, math.pi / 4), QUARTER, 0.5, None).goals == (0.0, 0.5)
    # across the heading the slide is out of reach: it turns on
    assert pivot.step(HeadlandPose(0.5, -0.1, 0.0), QUARTER, 0.6, None).state == "turning"


def test_a_slide_past_the_bound_stops_it() -> None:
    pivot = PivotControl(slide=0.3)
    pivot.start(HeadlandPose(0.5, 0.0, 0.0), 0.0)
    assert pivot.step(HeadlandPose(0.5, -0.29, 0.0), QUARTER, 1.0, None).state == "turning"  # across: out of reach
    step = pivot.step(HeadlandPose(0.5, -0.31, 0.0), QUARTER, 1.1, None)
    assert step.state == "slid" and step.goals.turning == 0.0 and step.goals.forward == 0.0
    pivot.start(HeadlandPose(0.5, -0.31, 0.5), 2.0)  # a new pivot from there holds that place
    assert pivot.step(HeadlandPose(0.5, -0.31, 0.5), QUARTER, 2.1, None).state == "turning"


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
