"""Calls for help end to end in the simulator: raised, standing with the motors stopped, ended by the operator
or by the cause going away; run once per call by --on-help; in the capture, the replay, the metrics, the live
view, the web page's state and control, and Groot2's blackboard.

The tree is tests/data/trees/help_when_blocked.yaml: it drives straight on and calls for help once
ObstacleStop has held it for 5 s.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import subprocess
import sys
import textwrap
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from rowpilot.app.help_calls import CLEARED, RAISED, HelpWatch, OnHelpCommand, help_environment
from rowpilot.app.live import view as liveview
from rowpilot.app.live.sim import LiveView
from rowpilot.app.monitor.attach import Monitors
from rowpilot.app.monitor.views import tree_views
from rowpilot.app.sessions.sim import STOP, Simulation
from rowpilot.core import keys
from rowpilot.core.capture import CaptureReader
from rowpilot.core.values import Help
from rowpilot.sim.field import load_field

from tests.support.groot2_client import Groot2Client
from tests.support.ports import free_port
from tests.support.waiting import wait_until

TREE = Path(__file__).resolve().parents[1] / "data" / "trees" / "help_when_blocked.yaml"

FIELD = """
beds: {count: 2, width: 0.8, length: 8.0}
aisle_width: 0.9
headland: 3.0
obstacles:
  - {name: crate, box: [3.0, -0.3, 3.4, 0.3]CRATE_TIMES}
SECOND
start: {aisle: 0, x: 0.8, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0, dropout: 0, missed: 0}
"""


def field_file(tmp_path: Path, crate_times: str = "", second: bool = False) -> Path:
    text = FIELD.replace("CRATE_TIMES", crate_times)
    text = text.replace("SECOND", "  - {name: bucket, box: [5.5, -0.3, 5.9, 0.3]}" if second else "")
    path = tmp_path / "blocked.yaml"
    path.write_text(textwrap.dedent(text).lstrip(), encoding="utf-8")
    return path


def run_until(sim: Simulation, t: float) -> None:
    while sim.world.time < t - 1e-9:
        sim.step()


def test_blocked_the_robot_calls_for_help_stands_with_motors_stopped_and_the_operator_answers(tmp_path) -> None:
    sim = Simulation(load_field(field_file(tmp_path)), TREE, operator=10.0)
    run_until(sim, 13.0)
    assert sim.runner.get(keys.HELP) is None  # blocked at about 9 s: waiting its 5 s
    run_until(sim, 15.0)
    call = sim.runner.get(keys.HELP)
    assert call is not None and call.reason == "blocked ahead" and 14.0 <= call.since <= 15.0
    assert tuple(sim.runner.get(keys.MOTORS)) == (STOP, STOP)  # MotorsOut stops on /mission/help
    x_call = sim.world.pose[0]
    run_until(sim, 23.5)
    assert sim.runner.get(keys.HELP) is call and sim.world.pose[0] == x_call  # still standing, still calling
    run_until(sim, 40.0)
    r = sim.result()
    assert [a["action"] for a in r["operator"]] == ["removed"] and r["operator"][0]["what"] == "crate"
    assert sim.world.pose[0] > 5.0  # it drove on past where the crate was
    (i,) = r["interventions"]
    assert i["reason"] == "blocked ahead" and i["x"] == pytest.approx(x_call, abs=0.01)
    assert i["resolved_s"] == pytest.approx(10.0, abs=0.05)
    assert r["m_per_intervention"] == pytest.approx(r["distance_m"], abs=0.1)


def test_a_call_ends_by_itself_when_the_cause_goes(tmp_path) -> None:
    # the crate is taken away at 20 s (a person who walks on): no operator, no press
    sim = Simulation(load_field(field_file(tmp_path, ", to: 20")), TREE)
    run_until(sim, 19.0)
    assert sim.runner.get(keys.HELP) is not None
    run_until(sim, 30.0)
    assert sim.runner.get(keys.HELP) is None and sim.world.pose[0] > 4.0
    (i,) = sim.result()["interventions"]
    assert 5.0 < i["resolved_s"] < 7.5  # from the call (about 14 s) to the path clearing after 20 s


def test_without_an_operator_nobody_answers(tmp_path) -> None:
    sim = Simulation(load_field(field_file(tmp_path)), TREE)
    run_until(sim, 60.0)
    r = sim.result()
    assert "operator" not in r and len(r["interventions"]) == 1 and r["interventions"][0]["resolved_s"] is None


def test_when_nothing_blocks_the_operator_puts_the_robot_back_in_the_middle_of_its_aisle(tmp_path) -> None:
    sim = Simulation(load_field(field_file(tmp_path)), TREE, operator=0.0)
    sim.world.remove_obstacle(0)
    s = sim.world.tank.state
    s.x, s.y, s.heading = 2.0, 0.12, 3.0  # off the centre line, facing back along the aisle
    action = sim.operator.answer(Help("lost", math.nan, math.nan, None, 0.0))
    assert action["action"] == "placed" and action["what"] == "aisle 0"
    assert sim.world.pose == pytest.approx((2.0, 0.0, math.pi))


def test_a_robot_beyond_the_field_is_carried_back_and_what_stood_in_its_way_taken_away(tmp_path) -> None:
    # Real fields 56, 104, 168: a call "beyond the field's known edge" answered by taking a crate away left
    # the robot where it was, still beyond, and it called again; put back only, real field 56's robot
    # followed the crate's side out of the aisle again, 28 times. A farm hand does both.
    sim = Simulation(load_field(field_file(tmp_path, second=True)), TREE, operator=0.0)
    s = sim.world.tank.state
    s.x, s.y, s.heading = 2.4, 0.1, 0.0  # the crate (3.0 m) 0.6 m ahead
    action = sim.operator.answer(Help("beyond the field's known edge", math.nan, math.nan, None, 0.0))
    assert action["action"] == "placed" and action["what"] == "aisle 0" and action["removed"] == "crate"
    assert sim.world.pose == pytest.approx((2.4, 0.0, 0.0))
    assert [sim.world.field.obstacles[i].name for i in sim.world.obstacles_present()] == ["bucket"]
    s.x, s.y = 5.0, 0.1  # any other call: what stands in the way is taken away, the robot left where it is
    action = sim.operator.answer(Help("stopped by an obstacle: no way past", math.nan, math.nan, None, 0.0))
    assert action["action"] == "removed" and action["what"] == "bucket" and sim.world.pose[:2] == (5.0, 0.1)


def test_held_by_overhanging_canopy_the_operator_tucks_it_back_rather_than_put_the_robot_where_it_stands(tmp_path) -> None:
    # issue 20, seed 130: canopy reaching to the footprint's margin held the robot in its aisle; with no
    # obstacle to take away, the operator "placed" it on its aisle's centre line where it already stood,
    # which changed nothing (two answers, eight calls). A grower pushes the leaves back into their bed.
    path = tmp_path / "canopy.yaml"
    path.write_text(textwrap.dedent("""
        beds: {count: 2, width: 0.8, length: 8.0}
        aisle_width: 0.8
        headland: 3.0
        plants: {overhang: {probability: 1.0, depth: 0.12}}
        obstacles: []
        start: {aisle: 0, x: 0.8, heading: 0}
        home: {aisle: 0, x: -1.0}
        lidar: {noise: 0, dropout: 0, missed: 0}
        """).lstrip(), encoding="utf-8")
    sim = Simulation(load_field(path), TREE, operator=0.0)
    sim.world.place(3.92, 0.0, math.pi)  # beside a clump 0.03 m from its side, facing back along the aisle
    clump = "plant overhang (bed 0 lower, x 3.92)"
    before = sim.world.clearance
    assert sim.world.nearest == clump and before < 0.05
    action = sim.operator.answer(Help("stopped by an obstacle: no way past", math.nan, math.nan, None, 0.0))
    assert action["action"] == "tucked" and action["what"] == clump  # only what comes within 5 cm of the path
    assert sim.world.nearest != clump and sim.world.clearance > before
    assert sim.world.pose == pytest.approx((3.92, 0.0, math.pi))  # the robot is not moved


def test_a_robot_in_no_aisle_is_put_in_the_aisle_nearest_it_not_the_last_it_drove(tmp_path) -> None:
    # issue 20, seed 32: the robot called from the far headland five aisles from the aisle it last drove
    path = field_file(tmp_path)
    path.write_text(path.read_text().replace("count: 2", "count: 5"), encoding="utf-8")
    sim = Simulation(load_field(path), TREE, operator=0.0)
    sim.world.remove_obstacle(0)
    sim.metrics.last_aisle = 0
    s = sim.world.tank.state
    s.x, s.y, s.heading = 9.2, -3 * 1.7 - 0.5, -math.pi / 2  # in the far headland, nearest aisle 3's end
    assert sim.world.field.aisle_at(s.x, s.y) is None
    action = sim.operator.answer(Help("lost", math.nan, math.nan, None, 0.0))
    assert action["action"] == "placed" and action["what"] == "aisle 3"
    assert sim.world.pose[:2] == pytest.approx((8.0 - 0.6, -3 * 1.7))


def test_aisles_never_picked_the_operator_puts_the_robot_in_the_nearest_of_them_facing_in(tmp_path) -> None:
    # The field's end with aisles seen beside and never picked (trees/field_picking.yaml's END): a farm hand
    # carries the robot to an aisle still to pick, not back into the one it has just done.
    path = field_file(tmp_path)
    path.write_text(path.read_text().replace("count: 2", "count: 5"), encoding="utf-8")
    sim = Simulation(load_field(path), TREE, operator=0.0)
    sim.world.remove_obstacle(0)
    sim.metrics.aisles_completed.extend([{"aisle": 0}, {"aisle": 1}])
    s = sim.world.tank.state
    s.x, s.y, s.heading = 9.2, -0.2, -math.pi / 2  # in the far headland, at aisle 0's end
    action = sim.operator.answer(Help("the field's end unclear: aisles seen beside were never picked",
                                      math.nan, math.nan, None, 0.0))
    assert action["action"] == "placed" and action["what"] == "aisle 2"
    assert sim.world.pose == pytest.approx((8.0 - 0.6, -2 * 1.7, math.pi))  # at its far end, facing in
    # any other call: the nearest aisle, done or not
    s.x, s.y, s.heading = 9.2, -0.2, -math.pi / 2
    assert sim.operator.answer(Help("lost", math.nan, math.nan, None, 0.0))["what"] == "aisle 0"


@pytest.mark.slow  # rowpilot sim (and replay) as commands
def test_on_help_runs_its_command_once_per_call_with_the_call_in_its_environment(tmp_path) -> None:
    out = tmp_path / "calls.txt"
    cmd = f'echo "$ROWPILOT_HELP_REASON|$ROWPILOT_HELP_X|$ROWPILOT_HELP_AISLE|$ROWPILOT_HELP_TIME" >> {out}'
    metrics = tmp_path / "m.json"
    r = subprocess.run([sys.executable, "-m", "rowpilot", "sim", str(field_file(tmp_path, second=True)), "--tree",
                        str(TREE), "--duration", "70", "--operator", "10", "--on-help", cmd, "--metrics", str(metrics),
                        "--quiet"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    calls = json.loads(metrics.read_text())["interventions"]
    assert len(calls) == 2  # the crate, then the bucket
    lines = out.read_text().splitlines()
    assert len(lines) == 2
    for line, call in zip(lines, calls):
        reason, x, aisle, t = line.split("|")
        assert reason == "blocked ahead" and x == "nan" and aisle == ""  # this tree has no pose estimate
        assert float(t) == pytest.approx(call["t"], abs=0.02)


@pytest.mark.wallclock  # threads and sockets
def test_on_help_never_holds_the_tick_and_a_failing_command_is_reported(tmp_path) -> None:
    err = io.StringIO()
    run = OnHelpCommand("sleep 0.3; exit 3", err=err)
    call = Help("blocked", 1.0, 2.0, 0, 5.0)
    run(call)  # returns at once: the command runs on the on-help thread
    run(call)
    run.close()
    assert run.started == 2 and run.failed == 2 and err.getvalue().count("exited with status 3") == 2
    assert help_environment(call) == {"ROWPILOT_HELP_REASON": "blocked", "ROWPILOT_HELP_X": "1.000",
                                      "ROWPILOT_HELP_Y": "2.000", "ROWPILOT_HELP_AISLE": "0",
                                      "ROWPILOT_HELP_TIME": "5.000"}


def test_help_watch_reports_each_call_once_and_its_end() -> None:
    class Board:
        value = None

        def get(self, key):
            return self.value

    board, watch, seen = Board(), HelpWatch(), []
    watch.listeners.append(seen.append)
    call = Help("x", 0.0, 0.0, None, 1.0)
    events = []
    for value in (None, call, call, call, None, None, call):
        board.value = value
        watch(board)
        events.append(watch.event and watch.event[0])
    assert events == [None, RAISED, None, None, CLEARED, None, RAISED] and seen == [call, call]


@pytest.mark.slow  # rowpilot sim (and replay) as commands
def test_the_capture_holds_the_call_and_the_press_and_replays_to_the_same_trace(tmp_path) -> None:
    capture, trace, again = tmp_path / "c.jsonl", tmp_path / "t.jsonl", tmp_path / "t2.jsonl"
    field = field_file(tmp_path)
    base = [sys.executable, "-m", "rowpilot"]
    r = subprocess.run(base + ["sim", str(field), "--tree", str(TREE), "--duration", "30", "--operator", "10",
                               "--record", str(capture), "--trace", str(trace), "--quiet"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    ticks = list(CaptureReader(capture))
    raised = [t for t in ticks if t.help and "reason" in t.help]
    cleared = [t for t in ticks if t.help and t.help.get("cleared")]
    pressed = [t for t in ticks if t.resolved]
    assert len(raised) == len(cleared) == len(pressed) == 1
    assert raised[0].help["reason"] == "blocked ahead"
    assert raised[0].clock < pressed[0].clock <= cleared[0].clock
    r = subprocess.run(base + ["replay", str(capture), "--tree", str(TREE), "--trace", str(again)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert again.read_bytes() == trace.read_bytes()


def test_the_live_view_shows_the_call_and_r_answers_it(tmp_path) -> None:
    sim = Simulation(load_field(field_file(tmp_path)), TREE, render=True)
    view = LiveView(sim, out=io.StringIO(), keys_in=io.StringIO())
    run_until(sim, 15.0)
    frame = view.frame(80, 24).splitlines()
    assert frame[1].startswith("!! HELP: blocked ahead position unknown since 14 s")
    assert len(frame) <= 24 and max(map(len, frame)) <= 80
    view._keys("r")
    sim.step()
    assert sim.runner.get(keys.HELP) is None  # answered (the tree waits again before its next call)
    assert liveview.handle_keys("R", lambda f: None, lambda: None, resolve=lambda: None) is False


def page_state(url: str) -> dict:
    """The first state the page's event stream (GET /events) sends."""
    with urllib.request.urlopen(url + "events", timeout=10) as r:
        for line in r:
            if line.startswith(b"data: ") and line.strip() != b"data: {}":
                return json.loads(line[len(b"data: "):])
    raise AssertionError("the event stream ended without a state")


def published_now(sim: Simulation) -> None:
    """A tick after the publisher's interval, so the monitor process gets this moment's snapshot."""
    time.sleep(0.15)
    sim.step()


@pytest.mark.wallclock  # a monitor process, sockets
def test_the_web_page_state_carries_the_call_and_resolved_with_the_token_answers_it(tmp_path) -> None:
    sim = Simulation(load_field(field_file(tmp_path)), TREE)
    port = free_port()
    monitors = Monitors(argparse.Namespace(groot=None, web=str(port)), sim.runner, clock=sim.clock,
                        on_flag=sim.flags.toggle, on_stop=sim.hold, on_help=lambda _resolved: sim.resolve_help(),
                        out=io.StringIO())
    url = f"http://127.0.0.1:{port}/"
    try:
        run_until(sim, 15.0)
        published_now(sim)
        assert wait_until(lambda: (page_state(url).get("help") or {}).get("reason") == "blocked ahead",
                          timeout=10, interval=0.1)
        assert page_state(url)["can_resolve"] is True

        def post(body: dict) -> int:
            req = urllib.request.Request(url + "control", data=json.dumps(body).encode(),
                                         headers={"Content-Type": "application/json"})
            try:
                return urllib.request.urlopen(req, timeout=10).status
            except urllib.error.HTTPError as exc:
                return exc.code

        assert post({"token": "wrong", "help": "resolved"}) == 403
        assert post({"token": monitors.token, "help": "yes"}) == 400
        assert sim.runner.get(keys.HELP) is not None
        assert post({"token": monitors.token, "help": "resolved"}) == 200

        def answered() -> bool:
            sim.step()  # the press is applied between ticks and read by the next tick
            return sim.runner.get(keys.HELP) is None

        assert wait_until(answered, timeout=10, interval=0.1)
        published_now(sim)
        assert wait_until(lambda: page_state(url)["help"] is None, timeout=10, interval=0.1)
    finally:
        monitors.close()


@pytest.mark.wallclock  # a monitor process, sockets
def test_groot2s_blackboard_shows_the_call(tmp_path) -> None:
    sim = Simulation(load_field(field_file(tmp_path)), TREE)
    port = free_port()
    monitors = Monitors(argparse.Namespace(groot=port, web=None), sim.runner, clock=sim.clock, out=io.StringIO())
    client = Groot2Client(port)
    try:
        run_until(sim, 15.0)
        published_now(sim)
        main = tree_views(sim.runner.loaded).groot_main

        def call() -> dict | None:
            return client.blackboard(main).get(main, {}).get("mission__help")

        assert wait_until(lambda: call() is not None, timeout=10, interval=0.1)
        got = call()
        assert got["reason"] == "blocked ahead" and got["x"] is None and got["since"] == pytest.approx(14.08, abs=0.05)
    finally:
        client.close()
        monitors.close()
