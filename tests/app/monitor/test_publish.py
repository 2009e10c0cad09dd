"""app/monitor/publish.py and snapshot.py: what a tick publishes is what it did, and the monitor can always read it."""

from __future__ import annotations

import threading

import numpy as np
import py_trees

from rowpilot.app.monitor.publish import SnapshotPublisher, preorder
from rowpilot.app.monitor.snapshot import decode, plain
from rowpilot.app.monitor.views import tree_json, tree_views
from rowpilot.app.runner import Runner
from rowpilot.core import keys
from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.core.wire.lidar_ascii import encode
from rowpilot.trees import MISSION

ROW = b"".join(encode(a, 1200) for a in range(360))
CODE = {py_trees.common.Status.RUNNING: 1, py_trees.common.Status.SUCCESS: 2, py_trees.common.Status.FAILURE: 3}


def published(runner: Runner, **kwargs) -> tuple[SnapshotPublisher, list[bytes]]:
    sent: list[bytes] = []
    publisher = SnapshotPublisher(runner, lambda data: sent.append(data) or True, every=0, **kwargs)
    runner.after_tick.append(publisher)
    return publisher, sent


def test_a_snapshot_holds_the_status_of_each_visited_node_in_pre_order_and_zero_for_the_others() -> None:
    src, flags = BufferSource(), StaticFlags()
    runner = Runner(MISSION, {"lidar": src, "flags": flags, "motors": RecordingSink()})
    _, sent = published(runner, clock=lambda: 1.5)
    runner.watch_visits()  # py_trees' own record of the visited nodes, to check against
    src.push(ROW)
    flags.current = frozenset({"armBusy"})
    runner.tick()
    snap = decode(sent[-1])
    nodes = preorder(runner.root)
    visited = runner.visited()
    assert snap.tick == 0 and snap.clock == 1.5 and len(snap.codes) == len(nodes)
    expected = bytes(CODE.get(n.status, 0) if n.id in visited else 0 for n in nodes)
    assert snap.codes == expected and 0 < snap.codes.count(0) < len(nodes)  # some ran, some did not
    assert snap.blackboard[keys.MODULE] == "Idle" and snap.blackboard[keys.FLAGS] == frozenset({"armBusy"})
    # The web page's node ids are these indices.
    ids = []

    def walk(n: dict) -> None:
        ids.append((n["id"], n["name"]))
        for c in n.get("children", ()):
            walk(c)

    walk(tree_json(runner.root))
    assert ids == [(i, n.name) for i, n in enumerate(nodes)]


def test_the_timeline_misses_no_state_between_two_publishes() -> None:
    src, flags = BufferSource(), StaticFlags()
    runner = Runner(MISSION, {"lidar": src, "flags": flags, "motors": RecordingSink()})
    publisher, sent = published(runner)
    publisher.every = 1e9  # publish once, then not again
    src.push(ROW)
    runner.tick()
    for raised in (frozenset({"armBusy"}), frozenset(), frozenset({"armBusy"})):  # Idle for one tick, twice
        flags.current = raised
        runner.tick()
    publisher.publish(runner)
    modules = [c.get(keys.MODULE) for c in decode(sent[-1]).changes]
    assert modules == ["Idle", "Picking", "Idle"]


class Unpicklable:
    def __init__(self) -> None:
        self.lock = threading.Lock()

    def __repr__(self) -> str:
        return "Unpicklable()"


def test_a_value_that_does_not_pickle_is_sent_as_its_repr_and_arrays_come_back_equal() -> None:
    runner = Runner(MISSION, {"lidar": BufferSource(), "flags": StaticFlags(), "motors": RecordingSink()})
    _, sent = published(runner)
    writer = py_trees.blackboard.Client(name="custom")
    writer.register_key("/custom/thing", access=py_trees.common.Access.WRITE)
    writer.register_key("/custom/array", access=py_trees.common.Access.WRITE)
    writer.set("/custom/thing", Unpicklable())
    writer.set("/custom/array", np.arange(12, dtype=np.int16).reshape(3, 4))
    runner.tick()
    board = decode(sent[-1]).blackboard
    assert board["/custom/thing"] == "Unpicklable()"
    assert np.array_equal(board["/custom/array"], np.arange(12, dtype=np.int16).reshape(3, 4))
    assert plain(board["/custom/array"]) == [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10, 11]]


def test_a_class_the_monitor_cannot_import_is_shown_by_name() -> None:
    import pickle

    data = pickle.dumps((0, None, 1, b"", [], {"/k": Unpicklable.__new__(Unpicklable)}, None, [], False))
    data = data.replace(b"test_publish", b"gone_modules")  # (same length) as if the class were a custom leaf's, not importable here
    board = decode(data).blackboard
    assert "Unpicklable" in repr(board["/k"]) and "gone_modules" in repr(board["/k"])


def test_the_groot_views_map_every_uid_to_a_node_in_pre_order() -> None:
    runner = Runner(MISSION, {"lidar": BufferSource(), "flags": StaticFlags(), "motors": RecordingSink()})
    views = tree_views(runner.loaded)
    nodes = preorder(runner.root)
    assert views.node_count == len(nodes) and "<BehaviorTree" in views.groot_xml
    assert {i for _, i in views.groot_uids} == set(range(len(nodes)))  # every node shown by some uid
    assert len({u for u, _ in views.groot_uids}) == len(views.groot_uids)


def test_every_value_of_a_field_mission_run_comes_back_equal() -> None:
    from rowpilot.app.sessions.sim import Simulation
    from rowpilot.sim.field import DEFAULT_FIELD, load_field
    from rowpilot.trees import FIELD_MISSION

    sim = Simulation(load_field(DEFAULT_FIELD), FIELD_MISSION, rate=50)
    _, sent = published(sim.runner)
    sim.run(5)
    board, storage = decode(sent[-1]).blackboard, py_trees.blackboard.Blackboard.storage
    assert set(board) == set(storage)
    for key, value in storage.items():
        got = board[key]
        assert type(got) is type(value), key  # named tuples stay named tuples, arrays arrays
        assert np.array_equal(got, value) if isinstance(value, np.ndarray) else got == value or value != value, key
