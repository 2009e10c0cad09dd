"""rowpilot's own check of this folder's conftest: the suite's ticks really go through the engine."""

from __future__ import annotations

import py_trees

from rowpilot.engine import Engine

from .conftest import ENGINE_TICKS


def test_a_root_tick_once_and_a_tree_tick_are_the_engines(monkeypatch) -> None:
    compiled: list[py_trees.behaviour.Behaviour] = []
    build = Engine.recompile

    def spy(self: Engine) -> None:
        compiled.append(self.root)
        build(self)

    monkeypatch.setattr(Engine, "recompile", spy)
    root = py_trees.composites.Sequence("root", memory=False, children=[py_trees.behaviours.Success("s")])
    py_trees.logging.level = py_trees.logging.Level.DEBUG  # as the suite does: ignored here
    assert py_trees.logging.level == py_trees.logging.Level.INFO
    before = ENGINE_TICKS[0]
    root.tick_once()
    tree = py_trees.trees.BehaviourTree(root)
    tree.tick()
    assert ENGINE_TICKS[0] == before + 2 and compiled == [root, root]
    assert root.status == py_trees.common.Status.SUCCESS and tree.count == 1
