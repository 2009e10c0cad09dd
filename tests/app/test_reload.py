"""Hot reload (app/reload.py): a saved tree is swapped in between two ticks, keeping state."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from rowpilot.core import keys
from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.app.reload import TreeWatcher, swap
from rowpilot.app.runner import Runner
from rowpilot.trees import TREES_DIR, load_tree
from rowpilot.core.wire.lidar_ascii import encode

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

ROW = b"".join(encode(a % 360, 1200) for a in range(361))  # a full turn, proven as it comes round


def tree_text(forward: float, name: str = "Drive") -> str:
    return f"""initial: {{direction: 0, next_turn: 1, initial_turn: 1, rows_picked: 0}}
tree:
  sequence: Mission
  children:
    - leaf: LidarIn
    - leaf: FlagsIn
    - leaf: GoalHandler
    - selector: Module
      children:
        - subtree: {TREES_DIR / 'idle.yaml'}
        - {{leaf: SetGoals, name: {name}, turning: 0.0, forward: {forward}}}
    - leaf: MotorsOut
"""


@pytest.fixture
def running(tmp_path: Path):
    path = tmp_path / "t.yaml"
    path.write_text(tree_text(1.0))
    now = [0.0]
    src, sink = BufferSource(), RecordingSink()
    runner = Runner(path, {"lidar": src, "flags": StaticFlags(), "motors": sink, "clock": lambda: now[0]})
    src.push(ROW)
    now[0] = 0.2
    runner.tick()
    return path, runner, src, sink, now


def test_a_swap_keeps_the_blackboard_and_the_io_leaves_state(running) -> None:
    path, runner, src, sink, now = running
    lidar_before = next(n for n in runner.root.iterate() if n.name == "LidarIn")
    assert runner.get(keys.MODULE) == "Picking" or runner.get(keys.MOTORS).left < 90
    driving = runner.get(keys.MOTORS)
    path.write_text(tree_text(0.5))
    kept = swap(runner, load_tree(path))
    assert kept >= 4  # LidarIn, FlagsIn, GoalHandler, MotorsOut and Idle's leaves
    assert next(n for n in runner.root.iterate() if n.name == "LidarIn") is lidar_before
    now[0] = 0.25
    runner.tick()  # no new LIDAR bytes: the kept LidarIn's table and freshness still hold
    assert not runner.get(keys.LIDAR_STALE)
    assert runner.get(keys.GOALS).forward == 0.5 and runner.get(keys.MOTORS) != driving
    assert sink.stops == 0  # driving from the first tick, and the swap wrote no stop


def test_the_watcher_reloads_a_saved_file_and_keeps_the_tree_on_an_error(running) -> None:
    path, runner, src, sink, now = running
    watcher = TreeWatcher(runner, path).start()
    try:
        time.sleep(0.3)
        path.write_text(tree_text(0.5))
        deadline = time.monotonic() + 5
        while not watcher.poll() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert watcher.swaps == 1 and "reloaded" in watcher.status
        runner.tick()
        assert runner.get(keys.GOALS).forward == 0.5
        path.write_text(tree_text(0.3).replace("SetGoals", "SetGoal"))  # a typo: not a leaf type
        deadline = time.monotonic() + 5
        while "not reloaded" not in watcher.status and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not watcher.poll() and f"{path}:" in watcher.status and "SetGoals" in watcher.status
        runner.tick()
        assert runner.get(keys.GOALS).forward == 0.5  # the running tree went on
    finally:
        watcher.close()
