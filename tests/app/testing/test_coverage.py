"""Tree coverage: ticks and statuses per node, summed over runs, on both tick paths, and what it prints."""

from __future__ import annotations

import json
from pathlib import Path

import py_trees
import pytest

from rowpilot.app.cli import main
from rowpilot.app.commands.replay import replay
from rowpilot.app.testing import coverage as cov
from rowpilot.app.testing.run import run_for_pool
from rowpilot.trees import MISSION, load_tree

from .helpers import CONFORMANCE, REPO

TREE = """
tree:
  sequence: Top
  children:
    - leaf: Success
      name: A
    - leaf: Failure
      name: B
    - leaf: Success
      name: C
"""


def test_counts_are_the_ticks_and_statuses_of_each_node(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(TREE)
    loaded = load_tree(path)
    visitor = cov.CoverageVisitor()
    tree = py_trees.trees.BehaviourTree(loaded.root)
    tree.visitors.append(visitor)
    tree.setup()
    for _ in range(4):
        tree.tick()
    c = cov.Coverage()
    c.add_run(path, visitor, loaded.root)
    report = c.report().trees[0]
    counts = {n.name: n.counts for n in report.nodes}
    assert counts == {"Top": [4, 0, 4, 0], "A": [4, 4, 0, 0], "B": [4, 0, 4, 0], "C": [0, 0, 0, 0]}
    assert [n.name for n in report.never] == ["C"] and report.percent == 75.0


def _replay_counts(engine: str, capture: str) -> dict:
    got = {}

    def prepare(runner, player) -> None:
        got["visitor"] = cov.attach(runner, runner.loaded)

    runner = replay(CONFORMANCE / capture, MISSION, engine=engine, prepare=prepare)
    return got["visitor"].by_place(runner.root)


def test_the_engine_counts_what_py_trees_counts() -> None:
    engine = _replay_counts("rowpilot", "noise.capture.jsonl")
    stock = _replay_counts("py_trees", "noise.capture.jsonl")
    assert engine == stock and engine[()] == [1500, 1500, 0, 0]  # the root: every tick, SUCCESS


def test_runs_in_other_processes_add_up() -> None:
    scenario = str(REPO / "scenarios" / "original" / "arm_busy.scenario.yaml")
    a, b = run_for_pool(scenario, True, None), run_for_pool(scenario, True, None)
    total = cov.Coverage()
    total.merge_data(a.coverage)
    total.merge_data(b.coverage)
    one = cov.Coverage()
    one.merge_data(a.coverage)
    (t2,), (t1,) = total.trees.values(), one.trees.values()
    assert t2.runs == 2 and t2.ticks == 2 * t1.ticks == 3000
    assert all(t2.nodes[p] == [2 * x for x in c] for p, c in t1.nodes.items())


def test_switch_cases_and_state_values_never_entered_are_listed() -> None:
    c = cov.Coverage()
    tc = c.tree(MISSION)
    tc.add(_replay_counts("rowpilot", "mock.capture.jsonl"), {}, 1)  # no flag: GoHome never runs
    report = c.report().trees[0]
    cases = [s for s in report.states_never if s.startswith("switch")]
    assert any("GoHome state" in s and "INROW" in s for s in cases)
    assert any("TURNTOHOME" in s for s in cases) and any("OUTOFROW" in s for s in cases)
    assert "/go_home/state: TURNTOHOME never held" in report.states_never


def test_replay_coverage_prints_the_never_ticked_first_writes_json_and_fails_under(tmp_path: Path, capsys) -> None:
    out = tmp_path / "cov.json"
    capture = str(CONFORMANCE / "mock.capture.jsonl")
    assert main(["replay", capture, "--coverage-json", str(out), "--fail-under", "99"]) == 1
    err = capsys.readouterr().err
    head = err.split("the tree (ticks")[0]
    assert "never ticked" in head and "GoHome" in head and "under --fail-under 99" in err
    data = json.loads(out.read_text())
    tree = data["trees"][0]
    assert tree["nodes_reached"] < tree["nodes_total"] and tree["percent"] == data["percent"] < 99
    assert any(p.endswith("GoHome/GoHome state") for p in tree["never_ticked"])
    root = tree["nodes"][0]
    assert root["ticks"] == 2376 and root["success"] + root["failure"] + root["running"] == 2376
    assert main(["replay", capture, "--fail-under", "10"]) == 0


def test_a_stand_in_and_what_it_replaced_count_for_nothing(write_scenario) -> None:
    path = write_scenario("""
        scenario: stand-in
        tree: {repo}/trees/mission.yaml
        world: {capture: {repo}/tests/data/conformance/noise.capture.jsonl}
        stand_ins:
          - node: GoHome
            returns: FAILURE
        expect:
          - never: module == GoHome
    """)
    out = run_for_pool(str(path), True, None)
    assert out.passed
    c = cov.Coverage()
    c.merge_data(out.coverage)
    report = c.report().trees[0]
    assert any(n.path.endswith("Module/GoHome") for n in report.never)
    assert not any(p.startswith("Mission/Decide or stop/Decide/Module/GoHome/") for p in
                   (n.path for n in report.nodes if n.counts[0]))


@pytest.mark.parametrize("command", [["sim", "--duration", "1"], ["test"]])
def test_coverage_is_offered_where_the_issue_asks(command: list[str], capsys, write_scenario) -> None:
    if command == ["test"]:
        command = ["test", str(write_scenario("""
            scenario: x
            tree: {repo}/trees/field_mission.yaml
            duration: 1 s
            expect:
              - at_end: ticks == 100
        """)), "-j", "1"]
    assert main([*command, "--coverage"]) == 0
    printed = capsys.readouterr()
    assert "coverage of " in printed.out + printed.err and "nodes reached" in printed.out + printed.err
