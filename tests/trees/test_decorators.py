"""Time-based decorators on the bound clock (trees/decorators.py), and the warning for one that can never fire."""

from __future__ import annotations

import json
from pathlib import Path

import py_trees
import pytest

from rowpilot.behaviours.testing import Status
from rowpilot.app.cli import main
from rowpilot.trees import TREES_DIR, load_tree
from rowpilot.trees.decorators import Timeout, may_run, needs_running

from tests.support.files import write_file


def write(tmp_path: Path, text: str, name: str = "t.yaml") -> Path:
    return write_file(tmp_path, name, text)


def test_timeout_reads_the_bound_clock_not_the_wall_clock(tmp_path: Path) -> None:
    root = load_tree(write(tmp_path, "tree: {timeout: Wait, duration: 2, child: {leaf: Running}}\n")).root
    assert isinstance(root, Timeout)
    now = [100.0]
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup(clock=lambda: now[0])
    statuses = []
    for t in (100.0, 101.0, 102.0, 102.01, 102.02):  # the wall clock barely moves; the bound clock says 2 s passed
        now[0] = t
        root.tick_once()
        statuses.append(root.status)
    assert statuses == [Status.RUNNING, Status.RUNNING, Status.RUNNING, Status.FAILURE, Status.RUNNING]


def test_timeout_without_a_clock_says_so_at_setup(tmp_path: Path) -> None:
    root = load_tree(write(tmp_path, "tree: {timeout: Wait, duration: 2, child: {leaf: Running}}\n")).root
    with pytest.raises(RuntimeError, match="needs a clock bound as 'clock'"):
        py_trees.trees.BehaviourTree(root).setup()


def test_validate_warns_when_a_timeout_can_never_fire(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = write(tmp_path, """
        tree:
          sequence: S
          children:
            - timeout: Never fires
              duration: 1
              child: {sequence: Quick, children: [{leaf: InRow}, {leaf: Set, key: module, value: Idle}]}
            - timeout: Can fire
              duration: 1
              child: {retry: Again, attempts: 2, child: {leaf: InRow}}
        """)
    assert main(["validate", str(p)]) == 0  # a warning, not an error
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].endswith("t.yaml:4:7: warning: timeout 'Never fires' can never fire: "
                                             "its child never returns RUNNING")


def test_validate_warns_of_what_a_running_converter_restarts_every_tick(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = write(tmp_path, """
        tree:
          running_is_success: This tick's module
          child:
            sequence: Module
            children:
              - timeout: Restarted
                duration: 1
                child: {leaf: Running}
              - sequence: Resumes
                memory: true
                children: [{leaf: Running}]
              - running_is_failure: Inner
                child: {timeout: Judged below, duration: 1, child: {leaf: Running}}
        """)
    assert main(["validate", str(p)]) == 0  # warnings, not errors
    err = capsys.readouterr().err.splitlines()
    assert [e.split(": warning: ")[1].split(" (")[0] for e in err] == [  # inner decorators are built first
        "running_is_failure 'Inner' stops 'Judged below' every tick it is RUNNING",
        "running_is_success \"This tick's module\" stops 'Restarted' every tick it is RUNNING",
        "running_is_success \"This tick's module\" stops 'Resumes' every tick it is RUNNING",
    ]
    assert err[1].startswith(f"{p}:2:3: warning: ")
    assert "(a timeout's clock starts when it starts)" in err[1]


def test_the_field_mission_s_old_root_is_warned_for(tmp_path: Path) -> None:
    # The field mission's root before issue 19 stopped a running headland turn every tick.
    p = write(tmp_path, f"""
        tree:
          running_is_success: This tick's module
          child: {{subtree: {TREES_DIR / 'field_turn.yaml'}}}
        """)
    [warning] = load_tree(p).warnings
    assert "stops 'Enter the aisle' every tick it is RUNNING" in str(warning)


def test_a_leaf_that_must_keep_running_says_so_and_is_warned_for() -> None:
    class Keeps(py_trees.behaviour.Behaviour):
        NEEDS_RUNNING = True

        def update(self) -> Status:
            return Status.RUNNING

    tree = py_trees.decorators.RunningIsSuccess("r", child=py_trees.composites.Sequence(
        "s", memory=False, children=[Keeps("k"), py_trees.behaviours.Running("plain")]))
    assert [n.name for n in needs_running(tree.decorated)] == ["k"]
    assert needs_running(tree) == []  # the converter itself: what is under it is judged where it is built


def test_may_run_follows_the_tree_shape() -> None:
    d, b = py_trees.decorators, py_trees.behaviours
    assert not may_run(d.Inverter("i", b.Success("s")))
    assert may_run(d.Inverter("i", b.Running("r")))
    assert may_run(d.FailureIsRunning("f", b.Failure("x")))
    assert not may_run(d.RunningIsSuccess("r", b.Running("r")))
    assert may_run(py_trees.composites.Sequence("s", memory=False, children=[b.Success("a"), b.Running("b")]))
    assert not may_run(load_tree(TREES_DIR / "mission.yaml").root)  # no shipped leaf ever returns RUNNING


# The root stays RUNNING while the timeout runs (py_trees re-initialises a timeout whose parent finishes);
# every 1.5 s of the bound clock it fails once, and the module is written as Idle on that one tick.
TIMED = """
initial: {direction: 0, next_turn: 1, initial_turn: 1, rows_picked: 0}
tree:
  sequence: Timed mission
  children:
    - leaf: LidarIn
    - leaf: FlagsIn
    - leaf: GoalHandler
    - subtree: {picking}
    - leaf: MotorsOut
    - selector: Every 1.5 s
      children:
        - {timeout: Wait, duration: 1.5, child: {leaf: Running}}
        - {leaf: Set, key: module, value: Idle}
"""


def test_two_identical_sim_runs_with_timeouts_give_identical_traces(tmp_path: Path) -> None:
    tree = write(tmp_path, TIMED.replace("{picking}", str(TREES_DIR / "picking.yaml")))
    traces = []
    for run in range(2):
        out = tmp_path / f"trace{run}.jsonl"
        assert main(["sim", "--tree", str(tree), "--duration", "5", "--seed", "1", "--trace", str(out), "--quiet"]) == 0
        traces.append(out.read_text())
    assert traces[0] == traces[1]
    lines = [json.loads(line) for line in traces[0].splitlines()]
    idle = [i for i, line in enumerate(lines) if line["module"] == "Idle"]
    # Simulated time at 100 Hz: the timeout fires on the first tick more than 1.5 s after it started, then
    # restarts; wall-clock time (the sim runs far faster than real time) would not have fired in 5 s at all.
    assert idle == [150, 302, 454], idle


def test_the_clocked_timeout_exports_as_behaviortree_cpps_timeout(tmp_path: Path) -> None:
    from rowpilot.trees.btcpp import export

    loaded = load_tree(write(tmp_path, "tree: {timeout: Wait, duration: 2.5, child: {leaf: Running}}\n"))
    assert '<Timeout name="Wait" msec="2500">' in export(loaded).xml


def test_replaying_a_capture_without_a_clock_through_a_timed_tree_is_one_line(tmp_path: Path) -> None:
    import subprocess
    import sys

    from rowpilot.trees import TREES_DIR as trees

    capture = Path(__file__).resolve().parents[1] / "data" / "conformance" / "mock.capture.jsonl"
    r = subprocess.run([sys.executable, "-m", "rowpilot", "replay", str(capture), "--tree", str(trees / "mission_headland.yaml")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().endswith("needs a clock bound as 'clock' (simulator and 'rowpilot run' bind one)")


def test_a_timeout_of_no_time_is_an_error(tmp_path: Path) -> None:
    from rowpilot.core.yamlfile import FileError

    with pytest.raises(FileError, match=r"t\.yaml:1:30: 'duration' must be more than 0, not -1"):
        load_tree(write(tmp_path, "tree: {timeout: W, duration: -1, child: {leaf: Running}}\n"))
