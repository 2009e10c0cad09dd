"""The py_trees blackboard leaves offered to tree files."""

from __future__ import annotations

from rowpilot.core import keys
from rowpilot.behaviours.blackboard import Check, Compare, Set
from rowpilot.behaviours.testing import LeafHarness, Status


def test_set_check_compare() -> None:
    h = LeafHarness(Set(key=keys.PICKING_STATE, value="TURNING"))
    h.tick()
    assert h.get(keys.PICKING_STATE) == "TURNING"
    assert LeafHarness(Check(key=keys.ROWS_PICKED, op=">", value=2), {keys.ROWS_PICKED: 3}).tick() == Status.SUCCESS
    assert LeafHarness(Check(key=keys.ROWS_PICKED, op=">", value=2), {keys.ROWS_PICKED: 2}).tick() == Status.FAILURE
    state = {keys.NEXT_TURN: 1, keys.INITIAL_TURN: 1}
    assert LeafHarness(Compare(key=keys.NEXT_TURN, op="!=", other=keys.INITIAL_TURN), state).tick() == Status.FAILURE
    state[keys.NEXT_TURN] = -1
    assert LeafHarness(Compare(key=keys.NEXT_TURN, op="!=", other=keys.INITIAL_TURN), state).tick() == Status.SUCCESS
