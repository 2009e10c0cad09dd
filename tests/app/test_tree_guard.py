"""The tree cannot leave the motors driving: a failed root, or a MotorsOut that did not tick, stops them.

The trees here have a state that no branch handles: Picking whose only branch
is STRAIGHT, so at a row end (state TURNING) no module runs.
"""

from __future__ import annotations

import functools
from pathlib import Path

import py_trees
import pytest

from rowpilot.core import keys
from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.engine import ENGINES
from rowpilot.app.runner import Runner
from rowpilot.trees import MISSION, TREES_DIR
from rowpilot.core.wire.lidar_ascii import encode

ROW = b"".join(encode(a, 1200) for a in range(360))  # plants on both sides: in a row
OPEN = b"".join(encode(a, 2500) for a in range(360))  # nothing near: a row end
STOP = (90, 90)

DATA = Path(__file__).parents[1] / "data" / "trees"
#: The shipped mission's arrangement with a Picking that has no TURNING branch (its row end: no module runs).
MISSION_STRAIGHT_ONLY = DATA / "mission_straight_only.yaml"
#: The same Picking under a root sequence with no fallback: only the runner's check stops the motors.
BARE = DATA / "bare_mission.yaml"


def bare_tree(tmp_path: Path, extra: str) -> Path:
    """BARE with ``extra`` (tree-file lines) before the Module selector."""
    text = BARE.read_text().replace("../../../trees/idle.yaml", str(TREES_DIR / "idle.yaml"))
    text = text.replace("subtree: straight_only_picking.yaml", f"subtree: {DATA / 'straight_only_picking.yaml'}")
    path = tmp_path / "bare.yaml"
    path.write_text(text.replace("    - selector: Module\n", extra + "    - selector: Module\n"))
    return path


def test_the_test_mission_is_the_shipped_text_but_for_the_subtree_paths() -> None:
    ours = MISSION_STRAIGHT_ONLY.read_text().split("\n", 2)[2]  # past its two comment lines
    ours = ours.replace("../../../trees/", "").replace("straight_only_picking.yaml", "picking.yaml")
    assert ours == MISSION.read_text()


@pytest.fixture(autouse=True, params=ENGINES)
def engine(request, monkeypatch) -> str:
    """Every test here on both tick paths: the guard only reads statuses and counts after the tick."""
    monkeypatch.setattr(Runner, "__init__", functools.partialmethod(Runner.__init__, engine=request.param))
    return request.param


def start(path: Path) -> tuple[Runner, BufferSource, RecordingSink, StaticFlags]:
    src, sink, flags = BufferSource(), RecordingSink(), StaticFlags()
    return Runner(path, {"lidar": src, "flags": flags, "motors": sink}), src, sink, flags


def drive_then_reach_the_row_end(runner: Runner, src: BufferSource, sink: RecordingSink) -> tuple[int, int]:
    src.push(ROW)
    runner.tick()
    driving = tuple(runner.get(keys.MOTORS))
    assert runner.get(keys.MODULE) == "Picking" and driving[0] < 90 and not runner.faults()
    src.push(OPEN)
    runner.tick()  # the row end: Picking sets TURNING, which no branch handles from the next tick
    assert runner.get(keys.PICKING_STATE) == "TURNING" and not runner.faults()
    return driving


def test_the_shipped_arrangement_makes_motors_out_write_the_stop_in_the_failing_tick(tmp_path) -> None:
    runner, src, sink, _ = start(MISSION_STRAIGHT_ONLY)
    drive_then_reach_the_row_end(runner, src, sink)
    stops = sink.stops
    runner.tick()
    # MotorsOut itself ticked and wrote the stop, so its last command agrees with the wire.
    assert runner.get(keys.MOTORS) == STOP and sink.stops == stops + 1
    assert runner.faults() == {keys.TREE_FAILED}
    assert runner.root.status == py_trees.common.Status.SUCCESS  # the fallback ran: not a runner catch
    assert runner.guard.failed_ticks == 0
    for _ in range(5):  # a state nobody handles stays stopped, tick after tick
        runner.tick()
        assert runner.get(keys.MOTORS) == STOP and runner.faults() == {keys.TREE_FAILED}
    assert sink.stops == stops + 1  # written once: MotorsOut writes only changes


@pytest.mark.parametrize("tree", [MISSION, TREES_DIR / "mission_headland.yaml", TREES_DIR / "demo.yaml"])
def test_every_shipped_mission_ticks_motors_out_when_nothing_is_decided(tree) -> None:
    """Make the Decide branch fail after its module ran: MotorsOut must still tick and write the stop."""
    from rowpilot.trees import load_tree

    loaded = load_tree(tree)
    decide = next(n for n in loaded.root.iterate() if n.name == "Decide")
    decide.add_child(py_trees.behaviours.Failure(name="Boom"))
    src, sink = BufferSource(), RecordingSink()
    runner = Runner(loaded, {"lidar": src, "flags": StaticFlags(), "motors": sink, "clock": lambda: 0.0})
    src.push(ROW)
    runner.tick()
    assert runner.get(keys.MOTORS) == STOP and runner.faults() >= {keys.TREE_FAILED}
    assert runner.guard.failed_ticks == 0  # MotorsOut ticked: the tree handled it itself


def test_without_the_arrangement_the_runner_stops_the_motors_and_raises_the_fault(tmp_path) -> None:
    runner, src, sink, _ = start(BARE)
    drive_then_reach_the_row_end(runner, src, sink)
    stops, motors = sink.stops, runner.get(keys.MOTORS)
    runner.tick()  # the Module selector fails: the root fails before MotorsOut
    assert runner.root.status == py_trees.common.Status.FAILURE
    assert sink.stops == stops + 1 and runner.faults() == {keys.TREE_FAILED}
    assert motors != STOP and runner.get(keys.MOTORS) == STOP  # MotorsOut did not tick, but knows of the stop
    assert runner.guard.failed_ticks == 1
    writes = len(sink.writes)
    for _ in range(3):
        runner.tick()
        assert runner.faults() == {keys.TREE_FAILED}
    assert len(sink.writes) == writes  # never a driving command while the tree fails
    assert sink.stops == stops + 4  # the stop again after every failed tick


def test_a_tree_that_recovers_drives_again_one_tick_later_with_motors_out_in_step(tmp_path) -> None:
    # armBusy makes the Idle? guard... inverted here: a leaf that fails while armBusy is set.
    extra = "    - inverter: Not while busy\n      child:\n        leaf: AnyFlag\n        flags: [armBusy]\n"
    runner, src, sink, flags = start(bare_tree(tmp_path, extra))
    src.push(ROW)
    runner.tick()
    driving = runner.get(keys.MOTORS)
    assert driving[0] < 90
    flags.current = frozenset({"armBusy"})
    runner.tick()
    assert sink.stops == 1 and runner.faults() == {keys.TREE_FAILED}
    assert runner.get(keys.MOTORS) == STOP  # MotorsOut was skipped; the runner's stop is its last command
    writes = len(sink.writes)
    flags.current = frozenset()
    runner.tick()  # works again; the fault is still up for this tick, so MotorsOut holds the stop
    assert runner.get(keys.MOTORS) == STOP and len(sink.writes) == writes and runner.faults() == {keys.TREE_FAILED}
    runner.tick()
    assert runner.get(keys.MOTORS) == driving and sink.writes[-1] == tuple(driving) and not runner.faults()


def test_motors_out_that_did_not_tick_is_a_failure_even_when_the_root_succeeds(tmp_path) -> None:
    path = tmp_path / "skip.yaml"
    path.write_text("""\
initial: {direction: 0, next_turn: 1, initial_turn: 1, rows_picked: 0}
tree:
  selector: Either
  children:
    - leaf: Success
    - leaf: MotorsOut
""")
    sink = RecordingSink()
    runner = Runner(path, {"lidar": BufferSource(), "flags": StaticFlags(), "motors": sink})
    runner.tick()
    assert runner.root.status == py_trees.common.Status.SUCCESS
    assert sink.stops == 1 and runner.faults() == {keys.TREE_FAILED}  # the runner's stop


def test_the_shipped_missions_never_raise_the_fault_on_a_normal_run() -> None:
    src, sink = BufferSource(), RecordingSink()
    runner = Runner(MISSION, {"lidar": src, "flags": StaticFlags(), "motors": sink})
    for data in (ROW, OPEN, OPEN, ROW, ROW):
        src.push(data)
        runner.tick()
        assert not runner.faults()
    assert runner.guard.failed_ticks == 0


def test_the_shipped_mission_with_a_state_no_case_handles_writes_the_stop() -> None:
    """The issue's case: Picking (the last module) in a state no case of its switch handles.

    validate refuses such a typo in a tree file; a custom leaf or a remap can still write one.
    """
    src, sink = BufferSource(), RecordingSink()
    runner = Runner(MISSION, {"lidar": src, "flags": StaticFlags(), "motors": sink})
    src.push(ROW)
    runner.tick()
    assert runner.get(keys.MOTORS)[0] < 90 and not runner.faults()
    writer = py_trees.blackboard.Client(name="custom leaf")
    writer.register_key(key=keys.PICKING_STATE, access=py_trees.common.Access.WRITE)
    writer.set(keys.PICKING_STATE, "TRUNING")
    runner.tick()
    assert runner.get(keys.MOTORS) == STOP and sink.stops == 1 and runner.faults() == {keys.TREE_FAILED}
    writer.set(keys.PICKING_STATE, "STRAIGHT")
    runner.tick()
    assert runner.get(keys.MOTORS)[0] < 90 and not runner.faults()  # handled again: drives at once


def test_after_a_hot_reload_the_guard_checks_the_new_tree(tmp_path) -> None:
    from rowpilot.app.reload import swap
    from rowpilot.trees import load_tree

    runner, src, sink, _ = start(MISSION_STRAIGHT_ONLY)
    drive_then_reach_the_row_end(runner, src, sink)
    swap(runner, load_tree(BARE))  # the same Picking, no fallback: only the guard can stop it now
    stops = sink.stops
    runner.tick()
    assert runner.root.status == py_trees.common.Status.FAILURE
    assert sink.stops == stops + 1 and runner.get(keys.MOTORS) == STOP and runner.guard.failed_ticks == 1
    swap(runner, load_tree(MISSION))  # and a good tree: the guard follows it, no false stop
    for _ in range(3):
        src.push(ROW)
        runner.tick()
    assert runner.guard.root is runner.root and runner.get(keys.TREE_FAILED) is False
    assert runner.get(keys.MOTORS)[0] < 90
