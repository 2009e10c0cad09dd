"""KeepSweep and InAisleLeft: a robot put back in an aisle during a turn goes on to the side the turn went, counted once."""

from __future__ import annotations

import math

import pytest

from rowpilot.behaviours.put_back import InAisleLeft, KeepSweep
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core import keys
from rowpilot.estimation.headland import HeadlandMap
from rowpilot.estimation.localiser import Pose


def turn_map(side: int, out: float | None, aisle: int | None = 3) -> HeadlandMap:
    return HeadlandMap(side, 0.9, (-1.25, -0.45, 0.45), None, False, -1.25, 100.0, out=out, aisle=aisle)


def next_turn(side: int, out: float | None, heading: float, before: int = 5) -> int:
    h = LeafHarness(KeepSweep(), {keys.TURN_MAP: turn_map(side, out), keys.POSE: Pose(4.0, -5.1, heading),
                                  keys.NEXT_TURN: before})
    assert h.tick() == Status.SUCCESS
    return h.get(keys.NEXT_TURN)


@pytest.mark.parametrize("out", [0.05, math.pi - 0.05])
def test_put_back_facing_the_way_it_left_the_turn_is_the_same(out: float) -> None:
    # side -1: the turn began to the right (next_turn +1), as TrackHeadland's frame makes it
    assert next_turn(-1, out, out + 0.1) == 1
    assert next_turn(1, out, out - 0.1) == -1


@pytest.mark.parametrize("out", [0.05, math.pi - 0.05])
def test_put_back_facing_the_other_way_it_turns_the_other_way_to_the_same_side_of_the_field(out: float) -> None:
    assert next_turn(-1, out, out + math.pi) == -1
    assert next_turn(1, out, out + math.pi) == 1


def test_without_the_turns_heading_the_next_turn_stays() -> None:
    assert next_turn(-1, None, 0.0, before=-1) == -1


def in_left(aisle: int | None, left: int | None) -> Status:
    return LeafHarness(InAisleLeft(), {keys.TURN_MAP: turn_map(-1, 0.0, left), keys.POSE_AISLE: aisle}).tick()


def test_in_the_aisle_the_turn_left_or_another() -> None:
    assert in_left(3, 3) == Status.SUCCESS
    assert in_left(4, 3) == Status.FAILURE
    assert in_left(3, None) == Status.FAILURE
