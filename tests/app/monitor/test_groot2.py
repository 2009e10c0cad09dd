"""``--groot``: Groot2's monitor protocol served from a ticking tree, checked with a client written from the header."""

from __future__ import annotations

import argparse
import xml.etree.ElementTree as ET

import pytest

from rowpilot.core import keys
from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.app.monitor.attach import Monitors
from rowpilot.app.runner import Runner
from rowpilot.trees import MISSION
from rowpilot.core.wire.lidar_ascii import encode

from tests.support.groot2_client import Groot2Client
from tests.support.ports import free_port

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

ROW = b"".join(encode(a, 1200) for a in range(360))  # a full turn, plants on both sides
RUNNING, SUCCESS, FAILURE = 1, 2, 3


@pytest.fixture
def monitored():
    src, flags = BufferSource(), StaticFlags()
    runner = Runner(MISSION, {"lidar": src, "flags": flags, "motors": RecordingSink()})
    port = free_port()
    monitors = Monitors(argparse.Namespace(groot=port, web=None), runner)
    client = Groot2Client(port)
    yield runner, src, flags, client
    client.close()
    monitors.close()


def uids_by_name(xml: str) -> dict[str, int]:
    return {e.get("name"): int(e.get("_uid")) for e in ET.fromstring(xml).iter() if e.get("_uid") and e.tag != "SubTree"}


def test_the_full_tree_is_the_export_with_a_uid_on_every_node(monitored) -> None:
    runner, _, _, client = monitored
    xml = client.full_tree()
    doc = ET.fromstring(xml)
    assert doc.get("BTCPP_format") == "4"
    nodes = [e for bt in doc.findall("BehaviorTree") for e in bt.iter() if e is not bt]
    uids = [int(e.get("_uid")) for e in nodes]
    assert sorted(uids) == list(range(1, len(uids) + 1))
    # every py_trees node has a uid; each SubTree element adds one more
    assert len(uids) == sum(1 for _ in runner.root.iterate()) + sum(1 for e in nodes if e.tag == "SubTree")


def test_statuses_follow_the_ticks(monitored) -> None:
    runner, src, flags, client = monitored
    uid = uids_by_name(client.full_tree())
    assert set(client.statuses().values()) == {0}  # nothing ticked yet: all idle
    src.push(ROW)
    runner.tick()
    st = client.statuses()
    assert runner.get(keys.MODULE) == "Picking"
    assert st[uid["Mission"]] == SUCCESS and st[uid["Picking"]] == SUCCESS
    assert st[uid["Idle"]] == FAILURE and st[uid["Idle?"]] == FAILURE
    flags.current = frozenset({"armBusy"})
    runner.tick()
    st = client.statuses()
    assert runner.get(keys.MODULE) == "Idle"
    assert st[uid["Idle"]] == SUCCESS
    assert st[uid["Picking"]] == 10 + SUCCESS  # not ticked this time: idle, last seen succeeding


def test_the_blackboard_request_answers_msgpack_per_subtree(monitored) -> None:
    runner, src, _, client = monitored
    src.push(ROW)
    runner.tick()
    board = client.blackboard("mission", "GoHome", "nosuchtree")
    assert board["mission"]["module"] == "Picking"
    assert board["mission"]["lidar__readings"] == list(runner.get(keys.READINGS))
    assert set(board["GoHome"]) >= {"go_home__state", "module"} and "nosuchtree" not in board
    used = {k.lstrip("/").replace("/", "__") for k in runner.loaded.mission_keys().used}
    assert set(board["mission"]) <= used and {"picking__state", "go_home__state"} <= set(board["mission"])


def test_breakpoints_are_refused_with_the_protocols_error_reply(monitored) -> None:
    client = monitored[3]
    with pytest.raises(RuntimeError, match="not supported"):
        client.request("I", b'{"uid": 1}')
    assert client.statuses()  # the server still answers after an error


def test_a_port_in_use_is_one_line(monitored) -> None:
    from rowpilot.app.commands import UsageError

    runner, *_ = monitored
    port = int(monitored[3].socket.getsockopt_string(__import__("zmq").LAST_ENDPOINT).rsplit(":", 1)[1])
    with pytest.raises(UsageError, match="cannot listen"):
        Monitors(argparse.Namespace(groot=port, web=None), runner)


def test_during_a_headland_turn_groot2_sees_the_running_path_and_the_phase() -> None:
    from rowpilot.app.sessions.sim import Simulation
    from rowpilot.sim.field import DEFAULT_FIELD, load_field
    from rowpilot.trees import FIELD_MISSION

    sim = Simulation(load_field(DEFAULT_FIELD), FIELD_MISSION)  # the first headland turn: ~56-80 s
    sim.run(70.0)
    port = free_port()
    monitors = Monitors(argparse.Namespace(groot=port, web=None), sim.runner)
    client = Groot2Client(port)
    try:
        sim.step()  # a tick with the monitor attached: its snapshot
        uid = uids_by_name(client.full_tree())
        st = client.statuses()
        assert all(st[uid[name]] == RUNNING for name in ("Mission", "Picking", "Turn phase", "Drive the lane"))
        board = client.blackboard("field_mission")
        assert board["field_mission"]["turn__phase"] == "CROSS" and board["field_mission"]["field__state"] == "TURN"
    finally:
        client.close()
        monitors.close()
        sim.close()
