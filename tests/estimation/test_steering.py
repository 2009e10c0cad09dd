"""The steering laws: onto an aisle's middle, and towards a line far off without circling."""

from __future__ import annotations

import math

import pytest

from rowpilot.estimation.steering import APPROACH, HEADING_GAIN, LATERAL_GAIN, approach_rate, lane_rate


def test_near_the_line_the_approach_is_the_lane_law() -> None:
    for offset, err in ((0.1, 0.05), (-0.3, -0.2), (0.36, 0.4), (0.0, 1.0)):
        assert approach_rate(offset, err) == pytest.approx(lane_rate(offset, -err))


def test_far_off_the_robot_holds_the_steepest_approach_and_turns_back_past_it() -> None:
    assert approach_rate(2.0, APPROACH) == pytest.approx(0.0, abs=1e-12)  # 60 degrees towards it: held
    assert approach_rate(2.0, math.radians(90.0)) < 0  # past it: back, where the lane law turns on
    assert lane_rate(2.0, -math.radians(90.0)) > 0


def _drive(rate, offset: float, seconds: float = 60.0) -> tuple[float, float]:
    """A unicycle at the tank's 0.175 m/s cruise, turning at most 1 rad/s: (the largest heading error, the offset at
    the end); the line runs along +x, the robot ``offset`` m right of it (the line to its left)."""
    y, h, worst, dt = -offset, 0.0, 0.0, 0.01
    for _ in range(int(seconds / dt)):
        w = max(-1.0, min(1.0, rate(-y, h, LATERAL_GAIN, HEADING_GAIN)))
        h = math.remainder(h + w * dt, math.tau)
        y += 0.175 * math.sin(h) * dt
        worst = max(worst, abs(h))
    return worst, -y


def test_a_line_a_pitch_away_is_reached_where_the_lane_law_circles() -> None:
    worst, left = _drive(approach_rate, 2.0)
    assert worst <= APPROACH + 0.05 and abs(left) < 0.02
    worst, left = _drive(lambda off, err, kl, kh: lane_rate(off, -err, kl, kh), 2.0)
    assert worst > 3.0 and abs(left) > 1.0  # the unbounded law: round and round, never there
