"""Stand-ins: nodes replaced by name, path or leaf type with leaves that return and write what a scenario says."""

from __future__ import annotations

from pathlib import Path

import py_trees
import pytest
from py_trees.common import Status

from rowpilot.app.testing.scenario import load_scenario
from rowpilot.app.testing.standins import StandIn, StandInSpec, node_path, substitute
from rowpilot.trees import load_tree

from .helpers import REPO

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING

TREE = """
initial: {rows_picked: 0}
tree:
  sequence: Top
  children:
    - selector: Pick
      children:
        - leaf: Failure
          name: First
        - leaf: Success
          name: Second
    - leaf: Increment
      name: Count
      remap: {counter: rows_picked}
"""


def built(tmp_path: Path) -> py_trees.behaviour.Behaviour:
    path = tmp_path / "t.yaml"
    path.write_text(TREE)
    loaded = load_tree(path)
    for key, value in loaded.initial.items():  # as the Runner writes them
        py_trees.blackboard.Blackboard.set(key, value)
    return loaded.root


def spec(pattern: str, by: str = "name", returns=(S,), writes=None, running_for=None) -> StandInSpec:
    return StandInSpec(pattern, by, tuple(returns), running_for, writes or {})


def tick(root: py_trees.behaviour.Behaviour, n: int, clock=None) -> list[Status]:
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup(clock=clock) if clock else tree.setup()
    out = []
    for _ in range(n):
        tree.tick()
        out.append(root.status)
    return out


@pytest.mark.parametrize("pattern, by", [("Second", "name"), ("Top/Pick/Sec*", "path"), ("Success", "type")])
def test_a_node_is_found_by_name_path_or_type_and_keeps_its_place_and_name(tmp_path, pattern, by) -> None:
    root, counts = substitute(built(tmp_path), [spec(pattern, by, returns=(F,))])
    pick = root.children[0]
    assert counts == [1] and isinstance(pick.children[1], StandIn) and pick.children[1].name == "Second"
    assert pick.children[1].parent is pick and node_path(pick.children[1]) == "Top/Pick/Second"
    assert tick(root, 2) == [F, F]  # Pick now fails: both its children fail


def test_returns_is_a_sequence_one_per_tick_the_last_repeated(tmp_path) -> None:
    root, _ = substitute(built(tmp_path), [spec("Pick", returns=(R, R, S, F))])
    assert tick(root, 6) == [R, R, S, F, F, F]


def test_writes_happen_each_time_it_completes(tmp_path) -> None:
    root, _ = substitute(built(tmp_path), [spec("Count", returns=(R, S), writes={"/rows_picked": 7})])
    storage = py_trees.blackboard.Blackboard.storage
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup()
    tree.tick()
    assert storage["/rows_picked"] == 0  # running: nothing written yet
    tree.tick()
    assert storage["/rows_picked"] == 7


def test_running_for_runs_on_the_bound_clock_after_each_start(tmp_path) -> None:
    now = [0.0]
    root, _ = substitute(built(tmp_path), [spec("Pick", returns=(S,), running_for=0.25)])

    def step() -> Status:
        tree.tick()
        now[0] += 0.1
        return root.status

    tree = py_trees.trees.BehaviourTree(root)
    tree.setup(clock=lambda: now[0])
    assert [step() for _ in range(5)] == [R, R, R, S, R]  # 0, 0.1, 0.2 running; 0.3 done; a new start at 0.4


def test_a_composite_replaced_takes_its_children_out(tmp_path) -> None:
    root, _ = substitute(built(tmp_path), [spec("Pick")])
    assert [n.name for n in root.iterate()] == ["Pick", "Count", "Top"]


def test_the_go_home_phases_scenario_replaces_the_headland_turn_by_its_name() -> None:
    sc, loaded = load_scenario(REPO / "scenarios" / "field" / "go_home_phases.scenario.yaml")
    nodes = list(loaded.root.iterate())
    stand_ins = [n for n in nodes if isinstance(n, StandIn)]
    assert len(stand_ins) == 1 and stand_ins[0].rowpilot_stand_in.name == "Headland turn"
    assert not any(type(n).__name__ in ("TrackHeadland", "DriveLane") for n in nodes)  # the subtree went with it
    assert loaded.initial["/field/state"] == "TURN"  # the scenario's initial values over the tree's
