"""switch / when / unless / goto (trees/switch.py): what they expand to, how they tick, what validate refuses."""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

import py_trees
import pytest

from rowpilot.behaviours.testing import Status
from rowpilot.trees import TREES_DIR, load_tree

from tests.support.files import error_of, write_file

MACHINE = """
keys:
  /door/state: {doc: "the door's state", values: [SHUT, OPENING, OPEN]}
  /door/log: "what the door did last"
initial: {door/state: SHUT}
tree:
  switch: Door
  key: door/state
  cases:
    SHUT:
      - {leaf: Set, key: door/log, value: shut}
      - when: {leaf: Success}
        goto: OPENING
    OPENING:
      unless: {leaf: Failure}
      do: {leaf: Set, key: door/log, value: still closed}
      goto: OPEN
    OPEN:
      - {leaf: Set, key: door/log, value: open}
      - leaf: Failure
"""


def write(tmp_path: Path, text: str, name: str = "t.yaml") -> Path:
    return write_file(tmp_path, name, text)


@pytest.fixture
def board() -> py_trees.blackboard.Client:
    py_trees.blackboard.Blackboard.clear()
    client = py_trees.blackboard.Client(name="test")
    for key in ("/door/state", "/door/log"):
        client.register_key(key, access=py_trees.common.Access.WRITE)
    return client


def test_switch_expands_to_guarded_py_trees_composites(tmp_path: Path) -> None:
    root = load_tree(write(tmp_path, MACHINE)).root
    assert type(root) is py_trees.composites.Selector and root.name == "Door" and root.memory is False
    assert [c.name for c in root.children] == ["SHUT", "OPENING", "OPEN"]
    for case in root.children:
        assert type(case) is py_trees.composites.Sequence
        guard = case.children[0]
        assert isinstance(guard, py_trees.behaviours.CheckBlackboardVariableValue)
        assert guard.check.variable == "/door/state" and guard.check.value_generator() == case.name
    # A list case is the sequence itself: guard, then its nodes.
    assert len(root.children[0].children) == 3


def test_each_tick_runs_the_case_the_key_holds_and_goto_moves_it(tmp_path: Path, board) -> None:
    loaded = load_tree(write(tmp_path, MACHINE))
    board.set("/door/state", "SHUT")
    seen = []
    for _ in range(4):
        loaded.root.tick_once()
        seen.append((board.get("/door/state"), board.get("/door/log"), loaded.root.status))
    assert seen == [
        ("OPENING", "shut", Status.SUCCESS),
        ("OPEN", "still closed", Status.SUCCESS),  # unless Failure: do, then goto
        ("OPEN", "open", Status.FAILURE),  # the OPEN case fails: the switch fails, no fall-through
        ("OPEN", "open", Status.FAILURE),
    ]


def test_a_failing_case_never_falls_through_to_the_default(tmp_path: Path, board) -> None:
    p = write(tmp_path, """
        keys: {/door/state: {values: [SHUT, OPEN]}, /door/log: x}
        tree:
          switch: Door
          key: door/state
          cases:
            SHUT: {leaf: Failure}
          default: {leaf: Set, key: door/log, value: default ran}
        """)
    root = load_tree(p).root
    board.set("/door/state", "SHUT")
    root.tick_once()
    assert root.status == Status.FAILURE and not py_trees.blackboard.Blackboard.exists("/door/log")
    board.set("/door/state", "OPEN")
    root.tick_once()
    assert root.status == Status.SUCCESS and board.get("/door/log") == "default ran"


def test_when_without_the_condition_leaves_state_alone(tmp_path: Path, board) -> None:
    p = write(tmp_path, """
        keys: {/door/state: {values: [SHUT, OPEN]}}
        tree:
          switch: Door
          key: door/state
          cases:
            SHUT: {when: {leaf: Failure}, goto: OPEN}
            OPEN: {leaf: Success}
        """)
    root = load_tree(p).root
    board.set("/door/state", "SHUT")
    root.tick_once()
    assert root.status == Status.SUCCESS and board.get("/door/state") == "SHUT"


ERRORS = {
    "case not a declared value": (
        "tree:\n  switch: P\n  key: picking/state\n  cases:\n    STRAIGHT: {leaf: Success}\n    TURNNG: {leaf: Success}\n",
        r"t\.yaml:6:5: case 'TURNNG' is not a value of /picking/state \(STRAIGHT, TURNING\) \(did you mean 'TURNING'\?\)"),
    "goto a value with no case": (
        "tree:\n  switch: P\n  key: picking/state\n  cases:\n    STRAIGHT: {goto: TURNNG}\n    TURNING: {leaf: Success}\n",
        r"t\.yaml:5:22: goto 'TURNNG' is not a value of /picking/state \(STRAIGHT, TURNING\) \(did you mean 'TURNING'\?\)"),
    "goto outside a switch": ("tree:\n  goto: X\n", r"t\.yaml:2:3: 'goto' changes the state of an enclosing switch"),
    "switch without key": ("tree:\n  switch: P\n  cases: {A: {leaf: Success}}\n", r"t\.yaml:2:3: a switch needs 'key'"),
    "switch without cases": ("tree:\n  switch: P\n  key: module\n", r"t\.yaml:2:3: 'cases' maps each value"),
    "when without goto or do": ("tree:\n  when: {leaf: Success}\n", r"t\.yaml:2:3: a 'when' transition needs"),
    "Set of an undeclared state": ("tree:\n  leaf: Set\n  key: go_home/state\n  value: OUTOFRWO\n",
                                   r"t\.yaml:4:10: value 'OUTOFRWO' is not a value of /go_home/state .*did you mean 'OUTOFROW'"),
    "Check of an undeclared state": ("tree:\n  leaf: Check\n  key: picking/state\n  value: STRAIGT\n",
                                     r"t\.yaml:4:10: compared value 'STRAIGT' is not a value of /picking/state"),
    "eternal_guard of an undeclared state": (
        "tree:\n  eternal_guard: G\n  condition: {key: go_home/state, value: INROWW}\n  child: {leaf: Success}\n",
        r"t\.yaml:3:42: compared value 'INROWW' is not a value of /go_home/state .*did you mean 'INROW'"),
    "initial undeclared state": ("initial: {headland/state: CLAER}\ntree: {leaf: Success}\n",
                                 r"t\.yaml:1:27: initial value 'CLAER' is not a value of /headland/state .*did you mean 'CLEAR'"),
    "YAML booleans as values": ("keys: {/x/s: {values: [ON, OFF]}}\ntree: {leaf: Success}\n",
                                r"t\.yaml:1:23: 'values' are strings or integers; ON, OFF, yes and no are YAML booleans: quote them"),
    "user key values": ("keys: {/x/s: {values: ['ON', 'OFF']}}\ntree: {leaf: Set, key: x/s, value: 'OF'}\n",
                        r"t\.yaml:2:36: value 'OF' is not a value of /x/s \(ON, OFF\) \(did you mean 'OFF'\?\)"),
    "Set through a remapped subtree": (
        "subtrees:\n  S: {leaf: Set, key: picking/state, value: GOING}\ntree:\n  subtree: S\n  remap: {picking/state: go_home/state}\n",
        r"t\.yaml:2:45: value 'GOING' is not a value of /go_home/state"),
}


@pytest.mark.parametrize("case", list(ERRORS))
def test_state_mistakes_are_file_line_col_errors(tmp_path: Path, case: str) -> None:
    text, pattern = ERRORS[case]
    message = error_of(write(tmp_path, text))
    assert re.search(pattern, message), message


def test_a_switch_that_misses_a_declared_value_warns(tmp_path: Path) -> None:
    p = write(tmp_path, "tree:\n  switch: P\n  key: picking/state\n  cases:\n    STRAIGHT: {leaf: Success}\n")
    warnings = [str(w) for w in load_tree(p).warnings]
    assert len(warnings) == 1 and re.search(r"t\.yaml:2:3: warning: switch 'P' has no case for TURNING", warnings[0])


def test_comparisons_other_than_equality_are_not_checked_against_values(tmp_path: Path) -> None:
    load_tree(write(tmp_path, "tree:\n  leaf: Check\n  key: go_home/counter\n  op: '>'\n  value: 900\n"))


def test_the_shipped_state_machines_are_switches_without_default_memory() -> None:
    lines = 0
    for name in ("picking.yaml", "go_home.yaml", "headland_rows.yaml"):
        text = (TREES_DIR / name).read_text()
        assert "switch:" in text and "memory: false" not in text
        lines += len(text.splitlines())
    # 337 lines before the rewrite (52 + 106 + 179): at least 40 % fewer.
    assert lines <= 0.6 * 337, lines
    # memory: false is py_trees' default; the trees written with switch do not repeat it.
    for name in ("mission.yaml", "mission_headland.yaml", "idle.yaml", "demo.yaml", "demo_module.yaml",
                 "picking_headland.yaml", "go_home_headland.yaml"):
        assert "memory: false" not in (TREES_DIR / name).read_text(), name


def test_a_leaf_parameter_that_writes_a_state_key_is_checked(tmp_path: Path) -> None:
    (tmp_path / "state_leaves.py").write_text(textwrap.dedent('''
        from rowpilot.behaviours.base import Leaf, PortInformation, Status

        class Enter(Leaf):
            """Write ``state`` to the state port."""
            INPUT_PORTS = {}
            OUTPUT_PORTS = {"state": PortInformation(str)}
            WIRING = {"state": "/picking/state"}
            VALUE_WRITES = {"state": "state"}  # the parameter 'state' is written through the port 'state'

            def __init__(self, name=None, state: str = "STRAIGHT"):
                super().__init__(name)
                self.value = state

            def update(self):
                self.bb.state = self.value
                return Status.SUCCESS
        '''))
    ok = write(tmp_path, "tree: {leaf: 'state_leaves:Enter', state: TURNING}\n", "ok.yaml")
    load_tree(ok)
    bad = write(tmp_path, "tree: {leaf: 'state_leaves:Enter', state: TURNING, remap: {state: go_home/state}}\n", "bad.yaml")
    assert re.search(r"bad\.yaml:1:43: value 'TURNING' is not a value of /go_home/state", error_of(bad))
