"""fastsmall's per-tick paths decide exactly as their plain formulations (plain_small.py): on generated inputs,
and tick for tick in simulated runs (the capture, the trace, the metrics and every node's status and message).
"""

from __future__ import annotations

from typing import Any

import py_trees
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rowpilot.core import keys
from rowpilot.behaviours.flags import AnyFlag
from rowpilot.behaviours.motors import MotorsOut
from rowpilot.estimation.robot import GoalMapping, RobotModel
from rowpilot.core.values import Goals
from rowpilot.engine.bound import bound_view
from rowpilot.sim.field import FIELDS_DIR, FlagWindow

from . import plain_small
from tests.support.recorded_run import simulate_field_mission as simulate

STORAGE = py_trees.blackboard.Blackboard.storage


# A go-home episode (AnyFlag's flags true); a post in the aisle (stops, straight-out runs past the line ends) is
# one of tests/test_compiled.py's long runs, against every plain reference at once.
CASES = [
    ("default.yaml", 40.0, (FlagWindow("armBusy", 3.0, 4.0), FlagWindow("basketFull", 22.0, None)), '"module": "GoHome"'),
]


@pytest.mark.parametrize("field_file,seconds,flags,shows", CASES, ids=["default.yaml"])
def test_a_field_mission_run_records_the_same_bytes_on_the_plain_small_paths(
        monkeypatch: pytest.MonkeyPatch, field_file: str, seconds: float, flags: tuple[FlagWindow, ...] | None,
        shows: str) -> None:
    fast = simulate(FIELDS_DIR / field_file, seconds, flags)
    with monkeypatch.context() as m:
        plain_small.patch(m)
        slow = simulate(FIELDS_DIR / field_file, seconds, flags)
    assert shows in fast[1] or any(shows in msg for msg in fast[4]), f"the run never shows {shows!r}"
    assert fast[0] == slow[0], "captures differ"
    assert fast[1] == slow[1], "traces differ"
    assert fast[2] == slow[2]
    assert fast[3] == slow[3], "a node's status or feedback message differs"


# --- first_true: the storage pass against the reads through the client ------------------------------------

FAULTS = [keys.LIDAR_STALE, keys.TICK_LATE, keys.LINK_DOWN, keys.TREE_FAILED]
MISSING = object()
values = st.sampled_from([MISSING, False, True, 0, 1, 0.0, "", "x", None, (), (0,)])


def _wired(bound: bool) -> MotorsOut:
    py_trees.blackboard.Blackboard.clear()
    leaf = MotorsOut(stop_on=FAULTS)
    leaf.wire()
    if bound:
        leaf.bb = bound_view(leaf.bb)  # as rowpilot.engine binds it
    return leaf


@settings(max_examples=300, deadline=None)
@given(st.lists(values, min_size=4, max_size=4), st.booleans(), st.booleans())
def test_first_true_is_the_plain_loop(state: list[Any], bound: bool, stream: bool) -> None:
    leaf = _wired(bound)
    for key, value in zip(FAULTS, state):
        if value is not MISSING:
            STORAGE[key] = value
    if stream:
        py_trees.blackboard.Blackboard.enable_activity_stream(maximum_size=1000)
    try:
        fast = leaf.first_true(leaf._stop_aliases, leaf._stop_keys)
        fast_reads = [(i.key, i.activity_type) for i in py_trees.blackboard.Blackboard.activity_stream.data] if stream else []
        if stream:
            py_trees.blackboard.Blackboard.activity_stream.clear()
        assert fast == plain_small.first_true(leaf, leaf._stop_aliases)
        if stream:  # with the stream on every read goes through the client, as before
            assert fast_reads == [(i.key, i.activity_type) for i in py_trees.blackboard.Blackboard.activity_stream.data]
            assert fast_reads
    finally:
        py_trees.blackboard.Blackboard.disable_activity_stream()
        py_trees.blackboard.Blackboard.clear()


def test_first_true_names_the_first_true_key_and_reads_no_further() -> None:
    leaf = _wired(bound=True)
    STORAGE.update({keys.LIDAR_STALE: False, keys.TICK_LATE: True})  # LINK_DOWN, TREE_FAILED never written
    assert leaf.first_true(leaf._stop_aliases, leaf._stop_keys) == "stop_1"
    STORAGE[keys.TICK_LATE] = False
    assert leaf.first_true(leaf._stop_aliases, leaf._stop_keys) is None
    STORAGE[keys.TREE_FAILED] = True
    assert leaf.first_true(leaf._stop_aliases, leaf._stop_keys) == "stop_3"
    py_trees.blackboard.Blackboard.clear()


# --- MotorsOut: the stop keys through the storage pass -----------------------


class Sink:
    def __init__(self) -> None:
        self.calls: list[tuple[Any, ...]] = []

    def command(self, left: int, right: int) -> None:
        self.calls.append(("command", left, right))

    def stop(self) -> None:
        self.calls.append(("stop",))


goal_values = st.floats(-1.0, 1.0) | st.sampled_from([0.0, -0.0, 0.5, 1.0])


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(goal_values, goal_values, st.lists(values, min_size=4, max_size=4)), min_size=1, max_size=8),
       st.floats(0.1, 1.0), st.floats(0.0, 1.0))
def test_motors_out_commands_as_the_plain_update(ticks: list[tuple[float, float, list[Any]]], multiplier: float,
                                                gain: float) -> None:
    runs = []
    for update in (MotorsOut.update, plain_small.motors_update):
        py_trees.blackboard.Blackboard.clear()
        robot = RobotModel(goals=GoalMapping(speed_multiplier=multiplier, turn_gain=gain))
        leaf = MotorsOut(stop_on=FAULTS, robot=robot)
        leaf.wire()
        sink = Sink()
        leaf.setup(motors=sink)
        leaf.bb = bound_view(leaf.bb)
        seen = []
        for turning, forward, state in ticks:
            STORAGE[keys.GOALS] = Goals(turning, forward)
            for key, value in zip(FAULTS, state):
                if value is MISSING:
                    STORAGE.pop(key, None)
                else:
                    STORAGE[key] = value
            status = update(leaf)
            seen.append((status, leaf.feedback_message, repr(STORAGE[keys.MOTORS_RAW]), STORAGE[keys.MOTORS]))
        runs.append((seen, sink.calls, leaf.updates))
    assert runs[0] == runs[1]
    py_trees.blackboard.Blackboard.clear()


def test_a_fault_key_named_relatively_reads_as_the_client_reads_it() -> None:
    """py_trees keeps a relative remapping as written and finds no such key (unwritten, false); the storage
    pass misses it too and leaves the answer to the loop through the client."""
    py_trees.blackboard.Blackboard.clear()
    leaf = MotorsOut(stop_on=["faults/relative", keys.TICK_LATE])
    leaf.wire()
    leaf.bb = bound_view(leaf.bb)
    STORAGE.update({"/faults/relative": True, keys.TICK_LATE: False})
    assert leaf._stop_keys[0] == "faults/relative"
    assert leaf.first_true(leaf._stop_aliases, leaf._stop_keys) is None
    assert plain_small.first_true(leaf, leaf._stop_aliases) is None
    STORAGE[keys.TICK_LATE] = True
    assert leaf.first_true(leaf._stop_aliases, leaf._stop_keys) == "stop_1"
    assert plain_small.first_true(leaf, leaf._stop_aliases) == "stop_1"
    py_trees.blackboard.Blackboard.clear()
