"""CallForHelp: raises /mission/help once with the reason and place, keeps it, and clears it when answered."""

from __future__ import annotations

import math

import py_trees

from rowpilot.behaviours.help import Answered, CallForHelp, CallStanding
from rowpilot.behaviours.pose import Pose
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core import keys
from rowpilot.core.values import Help


def harness(**board) -> tuple[LeafHarness, list[float]]:
    now = [12.5]
    h = LeafHarness(CallForHelp(reason="blocked in aisle"), {keys.HELP: None, keys.HELP_RESOLVED: False, **board},
                    bindings={"clock": lambda: now[0]})
    return h, now


def test_the_first_tick_raises_the_call_with_the_reason_place_and_time() -> None:
    h, _ = harness(**{keys.POSE: Pose(3.0, -1.7, 0.1), keys.POSE_AISLE: 1})
    assert h.tick() == Status.RUNNING
    assert h.get(keys.HELP) == Help("blocked in aisle", 3.0, -1.7, 1, 12.5)
    assert h.leaf.calls == 1


def test_without_a_pose_the_place_is_unknown_not_made_up() -> None:
    h, _ = harness()
    h.tick()
    call = h.get(keys.HELP)
    assert math.isnan(call.x) and math.isnan(call.y) and call.aisle is None


def test_later_ticks_keep_the_same_call_even_when_the_leaf_is_stopped_between_them() -> None:
    h, now = harness()
    h.tick()
    first = h.get(keys.HELP)
    for _ in range(5):
        h.leaf.stop(Status.INVALID)  # a running_is_success above it stops it after every tick
        now[0] += 0.01
        assert h.tick() == Status.RUNNING
    assert h.get(keys.HELP) is first and h.leaf.calls == 1


def test_resolved_answers_the_call_clears_it_and_succeeds() -> None:
    h, now = harness()
    h.tick()
    h.set_key(keys.HELP_RESOLVED, True)
    assert h.tick() == Status.SUCCESS
    assert h.get(keys.HELP) is None and h.get(keys.HELP_RESOLVED) is False
    now[0] = 20.0
    assert h.tick() == Status.RUNNING  # still ticked: the cause is still there, a new call
    assert h.get(keys.HELP).since == 20.0 and h.leaf.calls == 2


def test_a_press_made_before_the_call_does_not_answer_it() -> None:
    h, _ = harness(**{keys.HELP_RESOLVED: True})
    assert h.tick() == Status.RUNNING
    assert h.get(keys.HELP_RESOLVED) is False and h.get(keys.HELP) is not None
    assert h.tick() == Status.RUNNING


def test_another_reason_standing_is_replaced_by_this_call() -> None:
    h, _ = harness(**{keys.HELP: Help("lost", math.nan, math.nan, None, 1.0)})
    h.tick()
    assert h.get(keys.HELP).reason == "blocked in aisle"


def test_the_leaf_is_in_the_registry_with_its_reason_parameter() -> None:
    from rowpilot.trees.registry import builtin_leaf_types

    t = builtin_leaf_types()["CallForHelp"]
    assert "reason" in t.params and t.ports["help"] == keys.HELP
    py_trees.blackboard.Blackboard.clear()


def test_call_standing_succeeds_while_a_call_stands() -> None:
    h = LeafHarness(CallStanding(), {keys.HELP: None})
    assert h.tick() == Status.FAILURE
    h.set_key(keys.HELP, Help("cannot see the plant rows", 1.0, 0.0, 0, 10.0))
    assert h.tick() == Status.SUCCESS and "cannot see the plant rows" in h.leaf.feedback_message
    h.set_key(keys.HELP, None)
    assert h.tick() == Status.FAILURE


# --- the count of answers, and Answered: the re-judgement after one ---------------------------------

def test_each_answer_counts_one_more_and_a_call_ended_otherwise_none() -> None:
    h, _ = harness()
    h.tick()
    h.set_key(keys.HELP_RESOLVED, True)
    h.tick()
    assert h.get(keys.HELP_ANSWERS) == 1
    h.tick()  # a new call, standing
    h.tick()
    assert h.get(keys.HELP_ANSWERS) == 1
    h.set_key(keys.HELP_RESOLVED, True)
    h.tick()
    assert h.get(keys.HELP_ANSWERS) == 2


def test_answered_waits_for_a_scan_of_the_new_place_then_succeeds_once() -> None:
    h = LeafHarness(Answered(settle=0.5), {keys.HELP_ANSWERS: 0, keys.SCAN_TIME: 10.0})
    assert h.tick() == Status.FAILURE
    h.set_key(keys.HELP_ANSWERS, 1)
    assert h.tick() == Status.RUNNING  # the scan still holds points from before a move
    h.set_key(keys.SCAN_TIME, 10.4)
    assert h.tick() == Status.RUNNING
    h.set_key(keys.SCAN_TIME, 10.5)
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.SCAN_TIME, 10.6)
    assert h.tick() == Status.FAILURE  # once an answer


def test_answered_sees_an_answer_made_while_it_was_not_ticked() -> None:
    h = LeafHarness(Answered(settle=0.0), {keys.HELP_ANSWERS: 2, keys.SCAN_TIME: 3.0})
    assert h.tick() == Status.SUCCESS  # two answers before its first tick (another module ran)
    assert h.tick() == Status.FAILURE


def test_an_answer_is_judged_once_whichever_answered_leaf_ticks_first() -> None:
    board = {keys.HELP_ANSWERS: 1, keys.SCAN_TIME: 3.0}
    following = LeafHarness(Answered(settle=0.0), board)
    assert following.tick() == Status.SUCCESS and following.get(keys.HELP_JUDGED) == 1
    turning = LeafHarness(Answered(settle=0.5), {**board, keys.HELP_JUDGED: 1})
    assert turning.tick() == Status.FAILURE  # judged already: no stand for it
    turning.set_key(keys.HELP_ANSWERS, 2)
    assert turning.tick() == Status.RUNNING  # a new one: this leaf waits for its scan ...
    turning.set_key(keys.HELP_JUDGED, 2)  # ... which another branch judged meanwhile
    assert turning.tick() == Status.FAILURE
