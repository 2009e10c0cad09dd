"""Leaf types (trees/registry.py): custom leaves by import path, and every mistake in one as file:line:col."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from rowpilot.core import keys
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core.values import Goals
from rowpilot.app.cli import main
from rowpilot.trees import load_tree
from rowpilot.core.yamlfile import FileError

from tests.support.files import error_of, write_file as write

HERE = Path(__file__).resolve().parent


def test_an_import_path_is_found_next_to_the_tree_without_pythonpath(tmp_path: Path, monkeypatch) -> None:
    shutil.copy(HERE / "custom_leaves" / "creep.py", tmp_path / "creep_beside.py")
    tree = write(tmp_path, "t.yaml", "tree: {leaf: 'creep_beside:Creep', near: 600}\n")
    monkeypatch.chdir(HERE)  # somewhere else: the tree's own folder is searched
    leaf = load_tree(tree).root
    assert leaf.name == "Creep" and leaf.near == 600


def test_an_import_path_is_found_in_the_current_folder(tmp_path: Path, monkeypatch) -> None:
    shutil.copy(HERE / "custom_leaves" / "creep.py", tmp_path / "creep_cwd.py")
    tree = write(tmp_path / "trees", "t.yaml", "tree: {leaf: 'creep_cwd:Creep'}\n")
    monkeypatch.chdir(tmp_path)
    assert load_tree(tree).root.factor == 0.5


def test_an_in_out_port_reads_and_writes_one_key(monkeypatch) -> None:
    monkeypatch.syspath_prepend(str(HERE / "custom_leaves"))
    from creep import Creep

    h = LeafHarness(Creep(factor=0.25), {keys.READINGS: (0, 0, 0, 0, 500, 0, 0, 0, 0), keys.GOALS: Goals(0.1, 0.8)})
    assert h.tick() == Status.SUCCESS
    assert h.written == {keys.GOALS: Goals(0.1, 0.2)}


def test_only_a_behaviour_subclass_is_accepted_and_nothing_else_is_called(tmp_path: Path) -> None:
    target = tmp_path / "made"
    msg = error_of(write(tmp_path, "t.yaml", f"tree: {{leaf: 'os:makedirs', name: '{target}'}}\n"))
    assert re.search(r"t\.yaml:1:14: os:makedirs is not a py_trees Behaviour subclass", msg), msg
    assert not target.exists()


def test_a_plain_py_trees_behaviour_keeps_its_own_default_name(tmp_path: Path) -> None:
    write(tmp_path, "plain_leaves.py", """
        import py_trees

        class Wave(py_trees.behaviour.Behaviour):
            def __init__(self, name: str = "Waving", times: int = 1):
                super().__init__(name=name)
                self.times = times

            def update(self):
                return py_trees.common.Status.SUCCESS

        class Named(py_trees.behaviour.Behaviour):
            def __init__(self, name: str):
                super().__init__(name=name)

            def update(self):
                return py_trees.common.Status.SUCCESS
        """)
    tree = write(tmp_path, "t.yaml", """
        tree:
          sequence: S
          children:
            - {leaf: 'plain_leaves:Wave', times: 3}
            - {leaf: 'plain_leaves:Wave', name: Hello}
            - {leaf: 'plain_leaves:Named'}
        """)
    root = load_tree(tree).root
    assert [c.name for c in root.children] == ["Waving", "Hello", "Named"]
    assert root.children[0].times == 3


CUSTOM_ERRORS = {
    "port in both": ("""
        from py_trees.ports import PortInformation
        from rowpilot.behaviours.base import Leaf
        class Both(Leaf):
            INPUT_PORTS = {"goals": PortInformation(object)}
            OUTPUT_PORTS = {"goals": PortInformation(object)}
            def update(self):
                return None
        """, "Both", r"t\.yaml:1:14: cannot import '\w+': ValueError: Port 'goals' appears in both input and output "
                      r"ports; a port the leaf reads and writes is declared once, in OUTPUT_PORTS"),
    "no INPUT_PORTS": ("""
        from py_trees.ports import PortInformation
        from rowpilot.behaviours.base import Leaf
        class Half(Leaf):
            OUTPUT_PORTS = {"goals": PortInformation(object)}
        """, "Half", r"t\.yaml:1:14: \w+:Half declares no INPUT_PORTS"),
    "raises in __init__": ("""
        import py_trees
        class Boom(py_trees.behaviour.Behaviour):
            def __init__(self, name="Boom"):
                raise RuntimeError("no sprayer fitted")
            def update(self):
                return None
        """, "Boom", r"t\.yaml:1:7: leaf \w+:Boom failed to build: RuntimeError: no sprayer fitted"),
    "syntax error in the module": ("def broken(:\n", "X", r"t\.yaml:1:14: cannot import '\w+': SyntaxError"),
    "no such class": ("""
        import py_trees
        class Sprayer(py_trees.behaviour.Behaviour):
            pass
        """, "Sprayr", r"t\.yaml:1:14: module '\w+' has no 'Sprayr' \(did you mean 'Sprayer'\?\)"),
    "a function": ("def Leafy(name=None):\n    return None\n", "Leafy", r"is not a py_trees Behaviour subclass"),
    "missing annotation type": ("""
        import py_trees
        class Odd(py_trees.behaviour.Behaviour):
            def __init__(self, name: "Unknown" = "Odd", size: "Nope" = 1):
                super().__init__(name=name)
            def update(self):
                return None
        """, "Odd", None),  # an annotation that cannot be resolved only loses the type check
}


@pytest.mark.parametrize("case", list(CUSTOM_ERRORS))
def test_every_mistake_in_a_custom_leaf_is_a_file_line_col_error(tmp_path: Path, case: str) -> None:
    source, cls, pattern = CUSTOM_ERRORS[case]
    module = "custom_" + re.sub(r"\W", "_", case)
    write(tmp_path, f"{module}.py", source)
    tree = write(tmp_path, "t.yaml", f"tree: {{leaf: '{module}:{cls}'}}\n")
    if pattern is None:
        assert load_tree(tree).root.name == cls
        return
    message = error_of(tree)
    assert re.search(pattern, message), message
    assert main(["validate", str(tree)]) == 2


def test_validate_reports_every_error_of_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = write(tmp_path, "t.yaml", """
        tree:
          sequence: S
          children:
            - {leaf: InRow, treshold: 5}
            - {leaf: Set, key: picking/state, value: TURNNG}
            - {leaf: GoalHandlr}
            - sequence: Inner
              children:
                - {leaf: SetDirection, to: rigth}
        """)
    assert main(["validate", str(tree)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert [re.search(r"t\.yaml:(\d+):\d+", line).group(1) for line in err] == ["4", "5", "6", "9"], err
    with pytest.raises(FileError) as info:  # a command that runs the tree stops at the first
        load_tree(tree)
    assert "\n" not in str(info.value)
