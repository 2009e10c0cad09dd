"""The tree loader: what it builds, and a file:line:col error for every kind of mistake."""

from __future__ import annotations

import re
from pathlib import Path

import py_trees
import pytest

from rowpilot.behaviours.goals import GoalHandler
from rowpilot.behaviours.testing import Status
from rowpilot.trees import MISSION, load_tree

from tests.support.files import error_of, write_file as write

HERE = Path(__file__).resolve().parent


# -- what it builds ----------------------------------------------------------

def test_composites_decorators_and_parameters(tmp_path: Path) -> None:
    p = write(tmp_path, "t.yaml", """
        tree:
          parallel: Both
          policy: success_on_selected
          selected: [Goals]
          children:
            - leaf: GoalHandler
              name: Goals
              side_goal: 300
            - timeout: Limit
              duration: 2
              child:
                retry: Again
                attempts: 3
                child:
                  selector: Pick
                  memory: true
                  children:
                    - inverter: Not
                      child: {leaf: Failure}
        """)
    root = load_tree(p).root
    assert isinstance(root, py_trees.composites.Parallel)
    assert isinstance(root.policy, py_trees.common.ParallelPolicy.SuccessOnSelected)
    goals = root.children[0]
    assert isinstance(goals, GoalHandler) and goals.name == "Goals" and goals.side_goal == 300
    timeout = root.children[1]
    assert isinstance(timeout, py_trees.decorators.Timeout) and timeout.duration == 2.0
    retry = timeout.decorated
    assert isinstance(retry, py_trees.decorators.Retry) and retry.num_failures == 3
    assert retry.decorated.memory is True


def test_shipped_mission_shape() -> None:
    loaded = load_tree(MISSION)
    assert [c.name for c in loaded.root.children] == ["Decide or stop", "MotorsOut"]
    decide, nothing = loaded.root.children[0].children  # MotorsOut ticks even when no module ran
    assert [c.name for c in decide.children] == ["LidarIn", "FlagsIn", "GoalHandler", "Module"]
    assert [c.name for c in decide.children[3].children] == ["Idle", "GoHome", "Picking"]
    assert nothing.name == "Nothing decided"
    assert loaded.initial["/next_turn"] == 1 and loaded.initial["/picking/state"] == "STRAIGHT"
    assert {p.name for p in loaded.files} == {"mission.yaml", "idle.yaml", "go_home.yaml", "picking.yaml"}


def test_named_subtree_and_subtree_remap(tmp_path: Path) -> None:
    p = write(tmp_path, "t.yaml", """
        subtrees:
          Flip:
            sequence: Flip
            children:
              - leaf: FlipNextTurn
        tree:
          sequence: Root
          children:
            - subtree: Flip
            - subtree: Flip
              name: Flip initial
              remap: {next_turn: initial_turn}
        """)
    root = load_tree(p).root
    client = py_trees.blackboard.Client(name="t")
    for key in ("/next_turn", "/initial_turn"):
        client.register_key(key, access=py_trees.common.Access.WRITE)
        client.set(key, 1)
    root.tick_once()
    assert (client.get("/next_turn"), client.get("/initial_turn")) == (-1, -1)
    assert root.children[1].name == "Flip initial"


def test_leaf_remap_and_include_relative_to_the_including_file(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    write(tmp_path, "sub/count.yaml", """
        initial: {go_home/counter: 7}
        tree:
          leaf: Increment
          remap: {counter: go_home/counter}
        """)
    p = write(tmp_path, "main.yaml", """
        tree:
          subtree: sub/count.yaml
        """)
    loaded = load_tree(p)
    assert loaded.initial == {"/go_home/counter": 7}
    assert loaded.root.key_of("counter") == "/go_home/counter"


def test_custom_leaf_by_import_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(HERE / "custom_leaves"))
    p = write(tmp_path, "t.yaml", """
        keys: {/sprayer/on: "is the sprayer on"}
        tree:
          leaf: sprayer:Sprayer
          distance: 700
        """)
    leaf = load_tree(p).root
    client = py_trees.blackboard.Client(name="t")
    client.register_key("/lidar/readings", access=py_trees.common.Access.WRITE)
    client.set("/lidar/readings", (0, 0, 0, 0, 600, 0, 0, 0, 0))
    leaf.tick_once()
    assert leaf.status == Status.SUCCESS
    assert py_trees.blackboard.Blackboard.storage["/sprayer/on"] is True


# -- errors: file:line:col for each ------------------------------------------

ERRORS = {
    "yaml syntax": ("tree:\n  sequence: [unclosed\n", r"t\.yaml:2:13: YAML syntax: the '\[' opened here is never closed"),
    "unknown type": ("tree:\n  leaf: GoalHandlr\n", r"t\.yaml:2:9: unknown leaf type 'GoalHandlr' \(did you mean 'GoalHandler'\?\)"),
    "missing parameter": ("tree:\n  leaf: Set\n  key: module\n", r"t\.yaml:2:3: leaf Set needs parameter 'value'"),
    "unknown parameter": ("tree:\n  leaf: InRow\n  treshold: 5\n", r"t\.yaml:3:3: unknown field 'treshold' for leaf InRow \(did you mean 'threshold'\?\)"),
    "mistyped parameter": ("tree:\n  leaf: InRow\n  threshold: far\n", r"t\.yaml:3:14: 'threshold' must be a whole number, not 'far'"),
    "bad literal": ("tree:\n  leaf: SetDirection\n  to: rigth\n", r"t\.yaml:3:7: 'to' must be one of .* \(did you mean 'right'\?\)"),
    "bad flag": ("tree:\n  leaf: AnyFlag\n  flags: [basketFul]\n", r"t\.yaml:3:10: 'flags' item 'basketFul': must be a flag name .*did you mean 'basketFull'"),
    "bad remap port": ("tree:\n  leaf: InRow\n  remap: {reading: lidar/readings}\n", r"t\.yaml:3:11: leaf InRow has no port 'reading' \(did you mean 'readings'\?\)"),
    "bad remap key": ("tree:\n  leaf: InRow\n  remap: {readings: lidar/reading}\n", r"t\.yaml:3:21: unknown blackboard key '/lidar/reading' \(did you mean '/lidar/readings'\?\)"),
    "unknown key in Set": ("tree:\n  leaf: Set\n  key: modul\n  value: x\n", r"t\.yaml:3:8: unknown blackboard key '/modul'"),
    "unknown node kind": ("tree:\n  sequense: X\n  children: []\n", r"t\.yaml:2:3: a node needs one of: .*\(did you mean 'sequence'\?\)"),
    "two kinds": ("tree:\n  sequence: X\n  leaf: InRow\n", r"t\.yaml:3:3: a node has one kind"),
    "empty children": ("tree:\n  sequence: X\n  children: []\n", r"t\.yaml:3:13: 'children' must be a non-empty list"),
    "memory not bool": ("tree:\n  selector: X\n  memory: yes please\n  children: [{leaf: InRow}]\n", r"t\.yaml:3:11: 'memory' must be true or false"),
    "decorator without child": ("tree:\n  inverter: X\n", r"t\.yaml:2:3: a inverter decorator needs 'child'"),
    "duplicate key": ("tree:\n  leaf: InRow\n  leaf: Set\n", r"t\.yaml:3:3: duplicate key 'leaf' \(first at line 2\)"),
    "no tree": ("subtrees: {}\n", r"t\.yaml:1:1: missing 'tree'"),
    "top level typo": ("tree: {leaf: InRow}\ninital: {}\n", r"t\.yaml:2:1: unknown top-level key 'inital' \(did you mean 'initial'\?\)"),
    "missing file": ("tree:\n  subtree: nowhere.yaml\n", r"t\.yaml:2:12: no such tree file: .*nowhere\.yaml"),
    "unknown named subtree": ("subtrees: {A: {leaf: InRow}}\ntree:\n  subtree: B\n", r"t\.yaml:3:12: no subtree 'B' in this file"),
    "named cycle": ("subtrees:\n  A: {subtree: B}\n  B: {subtree: A}\ntree:\n  subtree: A\n", r"t\.yaml:\d+:\d+: subtree cycle: A -> B -> A"),
    "bad import": ("tree:\n  leaf: no_such_pkg.x:Leaf\n", r"t\.yaml:2:9: cannot import 'no_such_pkg.x'"),
    "leaf rejects value": ("tree:\n  leaf: SetGoals\n  forward: 3\n", r"t\.yaml:2:3: leaf SetGoals: turning and forward must be in -1..1"),
    "mistyped initial": ("initial:\n  direction: left\ntree: {leaf: InRow}\n", r"t\.yaml:2:14: initial value of /direction must be a whole number, not 'left'"),
    "not a mapping": ("- just\n- a list\n", r"t\.yaml:1:1: the file must hold a YAML mapping"),
}


@pytest.mark.parametrize("case", list(ERRORS))
def test_errors_name_file_line_and_column(tmp_path: Path, case: str) -> None:
    text, pattern = ERRORS[case]
    message = error_of(write(tmp_path, "t.yaml", text))
    assert re.search(pattern, message), message


def test_include_cycle_names_the_chain(tmp_path: Path) -> None:
    write(tmp_path, "a.yaml", "tree:\n  subtree: b.yaml\n")
    write(tmp_path, "b.yaml", "tree:\n  sequence: B\n  children:\n    - subtree: a.yaml\n")
    msg = error_of(tmp_path / "a.yaml")
    assert "b.yaml:4:16: include cycle: a.yaml -> b.yaml -> a.yaml" in msg


def test_error_in_an_included_file_names_that_file(tmp_path: Path) -> None:
    write(tmp_path, "inner.yaml", "tree:\n  leaf: InRow\n  threshold: -\n")
    msg = error_of(write(tmp_path, "outer.yaml", "tree:\n  subtree: inner.yaml\n"))
    assert "inner.yaml:3:14:" in msg
