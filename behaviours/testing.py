"""Tick one leaf in isolation: set blackboard values, tick, see its status and what it wrote.

For rowpilot's own tests and for users testing their own leaves::

    from rowpilot.behaviours.testing import LeafHarness
    from rowpilot.core import keys
    from rowpilot.behaviours.goals import GoalHandler

    h = LeafHarness(GoalHandler(), {keys.READINGS: (0,) * 9, keys.DIRECTION: 0})
    assert h.tick() == Status.SUCCESS
    h.written[keys.GOALS]          # what the tick wrote (py_trees' activity stream)
    h.get(keys.GOALS)              # any key's value now

The harness clears the (global) py_trees blackboard, wires a rowpilot leaf's
ports (``remap`` as in a tree file: port -> key), writes ``blackboard``,
calls ``setup(**bindings)`` and ticks the leaf with py_trees' own ``tick()``.
"""

from __future__ import annotations

from typing import Any

import py_trees

from rowpilot.behaviours.base import Leaf

Status = py_trees.common.Status
_WRITES = (py_trees.blackboard.ActivityType.WRITE.value, py_trees.blackboard.ActivityType.INITIALISED.value)


class LeafHarness:
    def __init__(
        self,
        leaf: py_trees.behaviour.Behaviour,
        blackboard: dict[str, Any] | None = None,
        bindings: dict[str, Any] | None = None,
        remap: dict[str, str] | None = None,
    ) -> None:
        py_trees.blackboard.Blackboard.clear()
        py_trees.blackboard.Blackboard.enable_activity_stream(maximum_size=10_000)
        self.leaf = leaf
        if isinstance(leaf, Leaf) and not hasattr(leaf, "bb"):
            leaf.wire(remap)
        self._client = py_trees.blackboard.Client(name="LeafHarness")
        for key, value in (blackboard or {}).items():
            self.set_key(key, value)
        leaf.setup(**(bindings or {}))
        self.written: dict[str, Any] = {}

    def set_key(self, key: str, value: Any) -> None:
        """Write ``value`` to ``key`` (an absolute blackboard name) before the next tick."""
        if not self._client.is_registered(key):
            self._client.register_key(key=key, access=py_trees.common.Access.WRITE)
        self._client.set(key, value)

    def set(self, **values: Any) -> None:
        for key, value in values.items():
            self.set_key("/" + key, value)

    def tick(self) -> Status:
        """Tick the leaf once; ``self.written`` holds the keys it wrote in this tick."""
        stream = py_trees.blackboard.Blackboard.activity_stream
        assert stream is not None
        stream.clear()
        for _ in self.leaf.tick():
            pass
        self.written = {
            item.key: py_trees.blackboard.Blackboard.storage.get(item.key)
            for item in stream.data
            if item.activity_type in _WRITES and item.client_name != "LeafHarness"
        }
        return self.leaf.status

    def get(self, key: str, default: Any = None) -> Any:
        return py_trees.blackboard.Blackboard.storage.get(key, default)

    def close(self) -> None:
        py_trees.blackboard.Blackboard.disable_activity_stream()
