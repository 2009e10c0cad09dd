"""What changed in a tick: each node's status (as BehaviorTree.CPP numbers them) and the blackboard's keys.

BehaviorTree.CPP's loggers (``StatusChangeLogger``) are called by each node
as its status changes. py_trees nodes hold their status in a plain
attribute, so :class:`StatusWatch` compares every node's status after a tick
with the one it had after the tick before: one transition per status change
that the tick's trace shows (a node that returned SUCCESS two ticks running
did not change). Reading ~100 statuses is one ``map`` and a list comparison
when nothing changed. The uids are the export's (``rowpilot export --uids``):
a ``SubTree`` and the root of its body are one py_trees node, so a change of
it is two transitions, one per uid, as in BehaviorTree.CPP.

:class:`BoardWatch` does the same for the blackboard's values (arrays, the
LIDAR table and the scan points, left out: they change every tick).
"""

from __future__ import annotations

from operator import attrgetter
from typing import Any

import py_trees
from py_trees.common import Status

from rowpilot.trees.btcpp import Export

#: BehaviorTree.CPP's NodeStatus numbers (basic_types.h): IDLE 0, RUNNING 1, SUCCESS 2, FAILURE 3.
CODES = {Status.INVALID: 0, Status.RUNNING: 1, Status.SUCCESS: 2, Status.FAILURE: 3}
NAMES = {0: "IDLE", 1: "RUNNING", 2: "SUCCESS", 3: "FAILURE", 4: "SKIPPED"}

_status = attrgetter("status")


class StatusWatch:
    """The nodes of an export, and the status each had after the last tick."""

    def __init__(self, export: Export) -> None:
        order: dict[int, int] = {}
        self.nodes: list[py_trees.behaviour.Behaviour] = []
        self.uids: list[tuple[int, ...]] = []
        for uid, node in sorted(export.nodes.items()):
            i = order.get(id(node))
            if i is None:
                order[id(node)] = len(self.nodes)
                self.nodes.append(node)
                self.uids.append((uid,))
            else:
                self.uids[i] = (*self.uids[i], uid)
        self.last: list[Status] = [Status.INVALID] * len(self.nodes)

    def changes(self) -> list[tuple[int, int, int]]:
        """``(uid, previous, status)`` of every node whose status differs from the last call's, in uid order."""
        now = list(map(_status, self.nodes))
        last = self.last
        if now == last:
            return []
        out = []
        uids = self.uids
        for i, (a, b) in enumerate(zip(last, now)):
            if a is not b:
                pa, pb = CODES[a], CODES[b]
                for uid in uids[i]:
                    out.append((uid, pa, pb))
        self.last = now
        return out


_STORAGE = py_trees.blackboard.Blackboard.storage
_UNSET = object()


class BoardWatch:
    """The blackboard keys whose value changed since the last call (arrays left out)."""

    def __init__(self) -> None:
        self.last: dict[str, Any] = {}

    def changes(self) -> list[tuple[str, Any]]:
        out = []
        last = self.last
        for key, value in _STORAGE.items():
            old = last.get(key, _UNSET)
            if old is value:
                continue
            if hasattr(value, "tobytes"):  # a numpy array: every tick, and no line of text
                continue
            try:
                same = old is not _UNSET and bool(old == value)
            except Exception:  # noqa: BLE001 - a value that cannot say whether it is equal has changed
                same = False
            last[key] = value
            if not same:
                out.append((key, value))
        return out


__all__ = ["StatusWatch", "BoardWatch", "CODES", "NAMES"]
