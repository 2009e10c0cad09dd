"""``--groot``: Groot2's monitor protocol served from a ticking tree, checked with a client written from the header."""

from __future__ import annotations

import argparse
import time
import xml.etree.ElementTree as ET

import pytest

from rowpilot.core import keys
from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.app.monitor.attach import Monitors
from rowpilot.app.runner import Runner
from rowpilot.trees import MISSION
from rowpilot.core.wire.lidar_ascii import encode

from tests.support.groot2_client import Groot2Client
from tests.support.ports import on_free_port

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

ROW = b"".join(encode(a, 1200) for a in range(360))  # a full turn, plants on both sides
RUNNING, SUCCESS, FAILURE = 1, 2, 3


@pytest.fixture
def monitored():
    src, flags = BufferSource(), StaticFlags()
    runner = Runner(MISSION, {"lidar": src, "flags": flags, "motors": RecordingSink()})
    port, monitors = on_free_port(  # every tick is published
        lambda p: Monitors(argparse.Namespace(groot=p, web=None), runner, publish_every=0))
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


# -- bounds (issue 18): no Groot2 client can take the monitor's memory, let alone the tick's -------------

def peak_rss_mb(pid: int) -> float:
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    raise AssertionError("no VmHWM")


def test_a_64_mb_request_is_dropped_before_it_is_buffered_and_the_next_one_is_answered(monitored) -> None:
    import zmq

    runner, src, _, client = monitored
    pid = runner.after_tick[0].__self__.process.pid  # the Monitors' _after_tick
    before = peak_rss_mb(pid)
    context = zmq.Context()
    big = context.socket(zmq.REQ)
    big.setsockopt(zmq.LINGER, 0)
    port = int(client.socket.getsockopt_string(zmq.LAST_ENDPOINT).rsplit(":", 1)[1])
    big.connect(f"tcp://127.0.0.1:{port}")
    big.send_multipart([b"\x02S\x00\x00\x00\x00", b"x" * (64 << 20)])
    time.sleep(2.0)
    big.close()
    context.term()
    src.push(ROW)
    runner.tick()
    assert client.statuses()  # answered
    assert peak_rss_mb(pid) - before < 32, "the monitor process buffered the big request"


def test_connections_of_random_bytes_do_not_stop_the_next_valid_request(monitored) -> None:
    import os
    import socket

    import zmq

    runner, src, _, client = monitored
    port = int(client.socket.getsockopt_string(zmq.LAST_ENDPOINT).rsplit(":", 1)[1])
    junk = []
    for _ in range(100):
        s = socket.create_connection(("127.0.0.1", port), timeout=5)
        s.sendall(os.urandom(200))
        junk.append(s)
    start = time.monotonic()
    fresh = Groot2Client(port, timeout_ms=3000)
    try:
        assert fresh.statuses() and time.monotonic() - start < 3.0
    finally:
        fresh.close()
        for s in junk:
            s.close()


def test_requests_are_answered_at_a_bounded_rate() -> None:
    from rowpilot.app.monitor.groot2 import GrootLimits

    runner = Runner(MISSION, {"lidar": BufferSource(), "flags": StaticFlags(), "motors": RecordingSink()})
    port, monitors = on_free_port(
        lambda p: Monitors(argparse.Namespace(groot=p, web=None), runner, groot_limits=GrootLimits(rate=50)))
    client = Groot2Client(port)
    try:
        client.statuses()
        start = time.monotonic()
        for _ in range(50):
            client.statuses()
        assert time.monotonic() - start > 0.9  # 50 a second at most
    finally:
        client.close()
        monitors.close()
def test_during_a_headland_turn_groot2_sees_the_running_path_and_the_phase() -> None:
    from rowpilot.app.sessions.sim import Simulation
    from rowpilot.sim.field import DEFAULT_FIELD, load_field
    from rowpilot.trees import FIELD_MISSION

    sim = Simulation(load_field(DEFAULT_FIELD), FIELD_MISSION)  # the first headland turn: ~56-80 s
    sim.run(70.0)
    port, monitors = on_free_port(lambda p: Monitors(argparse.Namespace(groot=p, web=None), sim.runner))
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
