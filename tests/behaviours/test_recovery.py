"""Stuck and TickedFor: the recovery's clocks, as leaves."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.behaviours.recovery import SqueezePast, Stuck, TickedFor
from rowpilot.estimation.localiser import Pose
from rowpilot.estimation.plantlines import AisleFit
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core import keys


def test_stuck_succeeds_after_its_wait_and_writes_how_long() -> None:
    now = [0.0]
    h = LeafHarness(Stuck(after=5.0), {keys.OBSTACLE_BLOCKED: True, keys.OBSTACLE_AHEAD: 0.1, keys.HELP: None},
                    bindings={"clock": lambda: now[0]})
    assert h.tick() == Status.FAILURE and h.get(keys.STUCK_S) == 0.0
    now[0] = 4.9
    assert h.tick() == Status.FAILURE and h.get(keys.STUCK_S) == 4.9
    now[0] = 5.0
    assert h.tick() == Status.SUCCESS


def test_ticked_for_counts_ticks_in_a_row_and_starts_again_after_a_gap() -> None:
    now = [0.0]
    h = LeafHarness(TickedFor(seconds=1.0, max_gap=0.2), {}, bindings={"clock": lambda: now[0]})
    results = []
    for _ in range(11):
        results.append(h.tick())
        now[0] = round(now[0] + 0.1, 6)
    assert results[:10] == [Status.FAILURE] * 10 and results[10] == Status.SUCCESS
    now[0] += 0.5  # another branch ran meanwhile
    assert h.tick() == Status.FAILURE


def _canopy_ahead(y: float) -> np.ndarray:
    xs = np.arange(-1.0, 3.0, 0.05)
    return np.array([(x, 0.45) for x in xs] + [(x, -0.45) for x in xs] + [(0.6, y), (0.65, y)]).T


def test_squeeze_past_writes_where_follow_row_holds_the_robot_in_this_aisle_this_way() -> None:
    fit = AisleFit(0.0, 0.45, -0.45, 3.0, 3.0, 40, 0.9)
    h = LeafHarness(SqueezePast(), {keys.SCAN_POINTS: _canopy_ahead(0.28), keys.ROW_FIT: fit,
                                    keys.POSE: Pose(10.0, -1.8, math.pi), keys.POSE_AISLE: 2})
    assert h.tick() == Status.SUCCESS
    step = h.get(keys.SIDESTEP)
    # driving -x (heading pi) in aisle 2; 0.02 m right of the middle, until the back is past the canopy
    assert step.bias == pytest.approx(-0.02) and step.aisle == 2 and step.direction == -1
    assert step.x_from == 10.0 and step.x_to == pytest.approx(10.0 - (0.65 + 0.3 + 0.1))
    assert "0.02 m to the right" in h.leaf.feedback_message


def test_squeeze_past_writes_nothing_without_room_or_an_aisle() -> None:
    fit = AisleFit(0.0, 0.45, -0.45, 3.0, 3.0, 40, 0.9)
    both = np.hstack([_canopy_ahead(0.2), _canopy_ahead(-0.2)])
    h = LeafHarness(SqueezePast(), {keys.SCAN_POINTS: both, keys.ROW_FIT: fit, keys.POSE: Pose(1.0, 0.0, 0.0),
                                    keys.POSE_AISLE: 0})
    assert h.tick() == Status.FAILURE and h.leaf.feedback_message == "no room beside it"
    one_line = AisleFit(0.0, 0.45, None, 3.0, None, 40, 0.9)
    h = LeafHarness(SqueezePast(), {keys.SCAN_POINTS: _canopy_ahead(0.28), keys.ROW_FIT: one_line,
                                    keys.POSE: Pose(1.0, 0.0, 0.0), keys.POSE_AISLE: 0})
    assert h.tick() == Status.FAILURE and h.get(keys.SIDESTEP) is None
