"""What a tick left behind, copied once so monitor threads can serve it while the next tick runs."""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
import py_trees

from rowpilot.trees.mission_keys import MissionKeys, mission_keys

Status = py_trees.common.Status


def plain(value: Any) -> Any:
    """A blackboard value as JSON/msgpack-friendly data (numpy, tuples, sets, namedtuples)."""
    if isinstance(value, np.ndarray):
        return [plain(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return plain(value.item())
    if isinstance(value, (frozenset, set)):
        return sorted(plain(v) for v in value)
    if hasattr(value, "_asdict"):
        return {k: plain(v) for k, v in value._asdict().items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)


@dataclass
class Snapshot:
    tick: int = -1
    clock: float | None = None
    statuses: dict[int, Status] = field(default_factory=dict)  # id(node) -> status after the tick
    visited: frozenset[int] = frozenset()  # id(node) of the nodes ticked this tick
    blackboard: dict[str, Any] = field(default_factory=dict)  # key -> plain value
    arrays: dict[str, np.ndarray] = field(default_factory=dict)  # copies of the array keys left out above


class SnapshotTaker:
    """Takes a :class:`Snapshot` after each tick (a py_trees post-tick handler) and hands out the latest.

    ``array_keys`` (the 360-entry LIDAR table and its stamps) are copied as
    numpy arrays into ``arrays`` rather than converted with the rest: as lists
    they would cost more than every other key together.
    """

    def __init__(self, root: py_trees.behaviour.Behaviour, array_keys: frozenset[str] = frozenset(),
                 keys: MissionKeys | None = None) -> None:
        self.array_keys = array_keys
        self.version = 0
        self.retarget(root, keys)
        self._lock = threading.Lock()
        self._latest = Snapshot()
        #: Called in the tick thread after each snapshot (the web view builds its page state here).
        self.after: list[Callable[[], None]] = []

    def retarget(self, root: py_trees.behaviour.Behaviour, keys: MissionKeys | None = None) -> None:
        """Watch another tree (after a hot reload swapped it in); ``version`` counts the trees.

        ``keys``: the mission's state keys and the keys it uses, which every display shows
        (``LoadedTree.mission_keys()``; without it, what the tree alone says).
        """
        self.root = root
        self.nodes = list(root.iterate())
        self.keys = keys if keys is not None else mission_keys(root)
        self.version += 1

    def take(self, tick: int, clock: float | None, visited: set[Any] | None = None) -> None:
        """Copy the tree's statuses and the blackboard; ``visited`` holds the ``node.id`` of the nodes ticked."""
        storage = py_trees.blackboard.Blackboard.storage
        snap = Snapshot(
            tick=tick,
            clock=clock,
            statuses={id(n): n.status for n in self.nodes},
            visited=frozenset(id(n) for n in self.nodes if (n.id in visited if visited is not None else n.status != Status.INVALID)),
            blackboard={k: plain(v) for k, v in storage.items() if k not in self.array_keys},
            arrays={k: np.array(storage[k]) for k in self.array_keys if k in storage},
        )
        with self._lock:
            self._latest = snap
        for callback in self.after:
            callback()

    @property
    def latest(self) -> Snapshot:
        with self._lock:
            return self._latest
