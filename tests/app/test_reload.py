"""Hot reload (app/reload.py): a saved tree is swapped in between two ticks, keeping state."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from rowpilot.core import keys
from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.core.yamlfile import Where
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


def save_and_wait(watcher: TreeWatcher, path: Path, text: str) -> None:
    """Save ``text`` as the watched tree and wait until the watcher has swapped it in, or 20 s."""
    time.sleep(0.3)
    path.write_text(text)
    deadline = time.monotonic() + 20  # the reload process starts in seconds on a loaded machine
    while not watcher.poll() and time.monotonic() < deadline:
        time.sleep(0.05)


def test_the_watcher_reloads_a_saved_file_and_keeps_the_tree_on_an_error(running) -> None:
    path, runner, src, sink, now = running
    watcher = TreeWatcher(runner, path).start()
    try:
        save_and_wait(watcher, path, tree_text(0.5))
        assert watcher.swaps == 1 and "reloaded" in watcher.status
        runner.tick()
        assert runner.get(keys.GOALS).forward == 0.5
        path.write_text(tree_text(0.3).replace("SetGoals", "SetGoal"))  # a typo: not a leaf type
        deadline = time.monotonic() + 20  # the reload process starts in seconds on a loaded machine
        while "not reloaded" not in watcher.status and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not watcher.poll() and f"{path}:" in watcher.status and "SetGoals" in watcher.status
        runner.tick()
        assert runner.get(keys.GOALS).forward == 0.5  # the running tree went on
    finally:
        watcher.close()


def test_a_reload_builds_the_saved_tree_on_the_running_tree_s_robot_base(tmp_path: Path) -> None:
    # The simulator builds the mission on the simulated robot's geometry (a LIDAR turned round here);
    # the reload process takes it as an argument: a saved tree built on the tank's instead would read
    # every scan turned the wrong way.
    path = tmp_path / "t.yaml"
    path.write_text(tree_text(1.0))
    now = [0.0]
    base = ({"lidar.yaw": 180.0}, Where(str(path), 1, 1))
    runner = Runner(load_tree(path, robot_base=base), {"lidar": BufferSource(), "flags": StaticFlags(),
                                                       "motors": RecordingSink(), "clock": lambda: now[0]})
    runner.tick()
    watcher = TreeWatcher(runner, path).start()
    try:
        save_and_wait(watcher, path, tree_text(0.5))
        assert watcher.swaps == 1, watcher.status
        assert runner.loaded.robot_base == {"lidar.yaw": 180.0} and runner.loaded.robot.lidar.yaw == 180.0
    finally:
        watcher.close()


def test_the_preparation_thread_runs_only_in_the_idle_time_it_is_granted() -> None:
    import sys
    import threading

    from rowpilot.app.reload import IDLE_MARGIN_S, IdleSlices

    slices, counter, stop = IdleSlices(), [0], threading.Event()

    def step() -> None:  # Python calls: what the profile hook counts
        pass

    def work() -> None:
        sys.setprofile(slices.hook)
        while not stop.is_set():
            step()
            counter[0] += 1
        sys.setprofile(None)

    slices.grant(time.monotonic() + 0.1 + IDLE_MARGIN_S)  # until 0.1 s from now
    worker = threading.Thread(target=work)
    worker.start()
    try:
        time.sleep(0.3)
        paused = counter[0]
        time.sleep(0.3)
        assert counter[0] == paused > 0  # it ran, then stopped at its time and waits for the next grant
        assert slices.waits >= 1
        slices.grant(time.monotonic() + 0.2 + IDLE_MARGIN_S)
        time.sleep(0.1)
        assert counter[0] > paused  # granted again: it goes on
    finally:
        stop.set()
        slices.release()
        worker.join(timeout=5)
    assert not worker.is_alive()


def test_a_reload_prepared_in_the_idle_time_of_a_fixed_rate_loop_swaps(running) -> None:
    path, runner, src, sink, now = running
    slot = [time.monotonic()]
    watcher = TreeWatcher(runner, path, next_tick=lambda: slot[0]).start()
    try:
        time.sleep(0.3)
        path.write_text(tree_text(0.5))
        deadline = time.monotonic() + 20
        swapped = False
        while not swapped and time.monotonic() < deadline:  # a 50 Hz loop: tick, poll, sleep to the next slot
            slot[0] += 0.02
            swapped = watcher.poll()
            time.sleep(max(0.0, slot[0] - time.monotonic()))
        assert swapped and watcher.swaps == 1 and watcher.slices is None  # prepared, committed, done
        runner.tick()
        assert runner.get(keys.GOALS).forward == 0.5
    finally:
        watcher.close()


def test_a_tree_too_big_to_hand_over_between_ticks_is_not_reloaded_and_says_why(running) -> None:
    from rowpilot.app.reload import MAX_PARSED_BYTES

    path, runner, *_ = running
    watcher = TreeWatcher(runner, path).start()
    try:
        time.sleep(0.3)
        keys_block = "".join(f"  /big/k{i}: \"a key of a big tree, number {i}\"\n" for i in range(MAX_PARSED_BYTES // 60))
        path.write_text(tree_text(0.5) + "keys:\n" + keys_block)  # valid, under the file bound, over the hand-over one
        deadline = time.monotonic() + 20
        while "not reloaded" not in watcher.status and time.monotonic() < deadline:
            watcher.poll()
            time.sleep(0.05)
        assert f"{path}:1:1: the parsed tree is" in watcher.status and "restart the run" in watcher.status
        assert watcher.swaps == 0
    finally:
        watcher.close()
