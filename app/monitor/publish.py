"""The tick's side of monitoring: a compact snapshot after a tick, sent without waiting to the monitor process.

:class:`SnapshotPublisher` is a runner ``after_tick`` handler. Every tick it
does two cheap things: the visitor it adds to the tree notes which nodes the
tick visited (a list append per node), and it compares the module and the
mission's state keys (trees/mission_keys.py) with the previous tick, so the web page's timeline misses no
state however briefly it held. At most every ``every`` seconds of wall time
(20 a second by default; pacing a display is the only use of the wall clock)
it also *publishes*: one pickle of

- the tick number, its clock, the tree's version (hot reload counts them);
- one status byte per node, in the tree's pre-order (0 when the node was not
  visited, else 1 running, 2 success, 3 failure);
- the nodes' non-empty feedback messages;
- the blackboard as it is (numpy arrays as raw bytes: numpy's own pickling
  costs ten times more), the pose (simulator), the operator hold, and the
  timeline entries since the last publish,

sent as one datagram (:class:`~rowpilot.app.monitor.channel.LatestSender`:
the oldest is dropped when the monitor lags). Everything the pages and Groot2
make of it (JSON, msgpack, value formatting) happens in the monitor process.

:func:`rowpilot.app.monitor.snapshot.decode` is the monitor process's side.
"""

from __future__ import annotations

import copyreg
import io
import pickle
import time
from typing import Any, Callable

import numpy as np
import py_trees

from rowpilot.app.monitor.snapshot import rebuild_array
from rowpilot.core import keys

#: Seconds of wall time between two published snapshots (the web page pushes 10 a second, Groot2 polls).
PUBLISH_EVERY = 0.05
#: Timeline entries kept between two publishes (a state machine cycling every tick cannot grow it further).
MAX_CHANGES = 64

_S = py_trees.common.Status
_CODE = {id(_S.RUNNING): 1, id(_S.SUCCESS): 2, id(_S.FAILURE): 3, id(_S.INVALID): 0}


class VisitedNodes(py_trees.visitors.VisitorBase):
    """A py_trees visitor that lists the nodes each tick visits (cheaper than SnapshotVisitor's dict of uuids)."""

    def __init__(self) -> None:
        super().__init__(full=False)
        self.nodes: list[py_trees.behaviour.Behaviour] = []

    def initialise(self) -> None:
        self.nodes = []

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        self.nodes.append(behaviour)


def preorder(root: py_trees.behaviour.Behaviour) -> list[py_trees.behaviour.Behaviour]:
    """The nodes in pre-order, the order of the web page's node ids and of the status bytes."""
    out: list[py_trees.behaviour.Behaviour] = []
    stack = [root]
    while stack:
        node = stack.pop()
        out.append(node)
        stack.extend(reversed(node.children))
    return out


def _reduce_array(a: np.ndarray) -> tuple[Any, ...]:
    if a.dtype.hasobject:  # an array of objects has no raw bytes to send
        return (list, (a.tolist(),))
    return (rebuild_array, (a.dtype.str, a.shape, a.tobytes()))


_TABLE = copyreg.dispatch_table.copy()
_TABLE[np.ndarray] = _reduce_array


def _named_tuple_reducer(kind: type) -> Callable[[Any], tuple[Any, ...]]:
    # The class and its fields as a plain tuple: what unpickling calls, without __reduce_ex__'s way round.
    return lambda value: (kind, tuple(value))


class SnapshotPublisher:
    """Takes and sends a snapshot after a tick (see the module docstring); ``send`` takes the bytes."""

    def __init__(
        self,
        runner: Any,
        send: Callable[[bytes], bool],
        clock: Callable[[], float] | None = None,
        pose: Callable[[], Any] | None = None,
        held: Callable[[], bool] | None = None,
        every: float = PUBLISH_EVERY,
        wall: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.send = send
        self.clock = clock
        self.pose = pose
        self.held = held
        self.every = every
        self.wall = wall
        self.visitor = VisitedNodes()
        self.version = 0
        self.published = 0
        self.failed = 0
        self._next = 0.0
        self._unpicklable: set[str] = set()
        self._changes: list[dict[str, Any]] = []
        self._state_keys: tuple[str, ...] = ()
        self._states: tuple[Any, ...] = ()
        self._board_size = -1
        self.storage = py_trees.blackboard.Blackboard.storage
        self._table = dict(_TABLE)
        self.retarget(runner)

    def retarget(self, runner: Any) -> None:
        """Follow the runner's (new) tree: its nodes in pre-order, and this visitor among its visitors."""
        self.nodes = preorder(runner.root)
        self.index = {id(n): i for i, n in enumerate(self.nodes)}
        if self.visitor not in runner.tree.visitors:
            runner.tree.visitors.append(self.visitor)
        self.visitor.nodes = []
        self.version += 1
        self._next = 0.0  # the new tree's first tick is published
        # The timeline follows the mission's own state machines (trees/mission_keys.py), not a naming habit.
        loaded = getattr(runner, "loaded", None)
        self._mission_states = (keys.MODULE, *loaded.mission_keys().states) if loaded is not None else None
        self._board_size = -1

    def __call__(self, runner: Any) -> None:
        storage = self.storage
        if len(storage) != self._board_size:  # keys appear as leaves first write them
            self._board_size = len(storage)
            wanted = self._mission_states
            self._state_keys = tuple(k for k in wanted if k in storage) if wanted is not None else \
                tuple(sorted(k for k in storage if k == keys.MODULE or k.endswith("/state")))
            self._states = ()
            self._learn_types(storage)
        states = tuple(map(storage.get, self._state_keys))
        if states != self._states:
            self._note_change(runner, states)
        now = self.wall()
        if now >= self._next:
            self._next = now + self.every
            self.publish(runner)

    def _note_change(self, runner: Any, states: tuple[Any, ...]) -> None:
        before = dict(zip(self._state_keys, self._states))
        entry: dict[str, Any] = {"tick": runner.count - 1, "clock": self.clock() if self.clock else None}
        entry.update({k: v for k, v in zip(self._state_keys, states) if before.get(k, _MISSING) != v})
        self._states = states
        if len(self._changes) < MAX_CHANGES:
            self._changes.append(entry)

    def encode(self, runner: Any) -> bytes:
        """This tick's snapshot as the bytes sent (public for the benchmark)."""
        codes = bytearray(len(self.nodes))
        index = self.index
        for node in self.visitor.nodes:
            i = index.get(id(node))
            if i is not None:
                codes[i] = _CODE.get(id(node.status), 0)
        feedback = [(i, m) for i, n in enumerate(self.nodes) if (m := n.feedback_message)]
        board = dict(self.storage)  # one C-level copy: nothing can change it while it is pickled
        for key in self._unpicklable:
            if key in board:
                board[key] = repr(board[key])
        message = (runner.count - 1, self.clock() if self.clock else None, self.version, bytes(codes), feedback, board,
                   self.pose() if self.pose else None, self._changes, bool(self.held()) if self.held else False)
        try:
            return self._dumps(message)
        except Exception:  # noqa: BLE001 - a custom leaf's value that does not pickle is shown by its repr
            for key, value in board.items():
                try:
                    self._dumps(value)
                except Exception:  # noqa: BLE001
                    self._unpicklable.add(key)
                    board[key] = repr(value)
            return self._dumps(message)

    def _learn_types(self, storage: dict[str, Any]) -> None:
        """Named tuples the blackboard holds get a reducer of their own: (class, fields), a fifth of the pickling."""
        for value in list(storage.values()):
            kind = type(value)
            if isinstance(value, tuple) and hasattr(kind, "_fields") and kind not in self._table:
                self._table[kind] = _named_tuple_reducer(kind)

    def _dumps(self, obj: Any) -> bytes:
        out = io.BytesIO()
        pickler = pickle.Pickler(out, protocol=5)
        pickler.dispatch_table = self._table
        pickler.dump(obj)
        return out.getvalue()

    def publish(self, runner: Any) -> None:
        data = self.encode(runner)
        self._changes = []
        if self.send(data):
            self.published += 1
        else:
            self.failed += 1


_MISSING = object()
