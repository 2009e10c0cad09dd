"""KeepSweep, KeepSkip and InAisleLeft: a robot put back in an aisle during a turn goes on to the side the turn went,
past the aisles done, counted once."""

from __future__ import annotations

import math

import pytest

from rowpilot.behaviours.put_back import InAisleLeft, KeepSkip, KeepSweep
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


def skip_after(aisle: int | None, side: int = 1, out: float | None = 0.0, left: int | None = 8, skip: int = 4) -> int | None:
    turn = turn_map(side, out, left)._replace(skip=skip)
    h = LeafHarness(KeepSkip(), {keys.TURN_MAP: turn, keys.POSE_AISLE: aisle, keys.TURN_SKIP: None})
    assert h.tick() == Status.SUCCESS
    return h.get(keys.TURN_SKIP)


def test_put_back_during_a_turn_back_the_next_turn_passes_over_the_aisles_done() -> None:
    # issue 20, seed 39: aisles 4-8 done, the turn back from aisle 8 passing over 7, 6, 5, 4 for aisle 3
    # (facing +x, aisle 3 is to the left: side +1), put back in aisle 8
    assert skip_after(8) == 4
    assert skip_after(6) == 2  # put back part way: the aisles between it and aisle 3
    assert skip_after(3) == 0 and skip_after(2) == 0  # in the aisle it went to, or beyond: nothing to pass over
    # the same turn begun facing -x has aisle 3 on its right (side -1)
    assert skip_after(8, side=-1, out=math.pi) == 4


def test_put_back_during_a_sweep_s_turn_only_the_aisles_behind_are_passed_over() -> None:
    # a sweep's turn from aisle 3 to aisle 4 (to the right facing +x: side -1, no skip)
    assert skip_after(3, side=-1, left=3, skip=0) == 0  # the aisle it left: the next turn goes to aisle 4
    assert skip_after(2, side=-1, left=3, skip=0) == 1  # one aisle back: aisle 3 is done, passed over


def test_without_the_turn_s_aisle_or_heading_or_the_aisle_now_nothing_is_passed_over() -> None:
    assert skip_after(None) is None
    assert skip_after(8, out=None) is None
    assert skip_after(8, left=None) is None
