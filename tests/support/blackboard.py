"""A clean blackboard holding a loaded tree's ``initial:`` values, for tests that tick a tree file by hand.

The runner writes them itself (app/runner.py); a test that builds ``loaded.behaviour_tree()`` directly
needs them written the same way first.
"""

from __future__ import annotations

import py_trees

from rowpilot.trees.loader import LoadedTree


def write_initial(loaded: LoadedTree) -> None:
    """Clear the blackboard, then write every ``initial:`` value of ``loaded``."""
    py_trees.blackboard.Blackboard.clear()
    writer = py_trees.blackboard.Client(name="test")
    for key, value in loaded.initial.items():
        writer.register_key(key, access=py_trees.common.Access.WRITE)
        writer.set(key, value)
