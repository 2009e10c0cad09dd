"""SetDirection and FlipNextTurn."""

from __future__ import annotations

import pytest

from rowpilot.core import keys
from rowpilot.behaviours.direction import FlipNextTurn, SetDirection
from rowpilot.behaviours.testing import LeafHarness


@pytest.mark.parametrize("to,expected", [("left", -1), ("straight", 0), ("right", 1), ("next_turn", -1), ("initial_turn", 1)])
def test_set_direction(to: str, expected: int) -> None:
    h = LeafHarness(SetDirection(to=to), {keys.DIRECTION: 0, keys.NEXT_TURN: -1, keys.INITIAL_TURN: 1})
    h.tick()
    assert h.written == {keys.DIRECTION: expected}


@pytest.mark.parametrize("before,after", [(1, -1), (-1, 1), (0, 0)])
def test_flip_next_turn(before: int, after: int) -> None:
    h = LeafHarness(FlipNextTurn(), {keys.NEXT_TURN: before})
    h.tick()
    assert h.get(keys.NEXT_TURN) == after


def test_remapped_port_writes_another_key() -> None:
    h = LeafHarness(FlipNextTurn(), {keys.INITIAL_TURN: 1, keys.NEXT_TURN: 1}, remap={"next_turn": keys.INITIAL_TURN})
    h.tick()
    assert (h.get(keys.INITIAL_TURN), h.get(keys.NEXT_TURN)) == (-1, 1)
