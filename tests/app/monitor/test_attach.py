"""``rowpilot run --groot --web`` against emulated devices on pseudo-terminals: watched, and stopped from the page."""

from __future__ import annotations

import json
import threading
import time
import urllib.error
import urllib.request

import pytest

from rowpilot.app.cli import main
from rowpilot.hardware.emulators import AsciiLidarDevice, DeviceThread, ServoBridgeDevice, SpinningScan
from rowpilot.app.monitor.attach import TOKEN_ENV
from rowpilot.trees import TREES_DIR

from tests.support.groot2_client import Groot2Client
from tests.support.devices import wall
from tests.support.ports import free_port
from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

DRIVE = (70, 70)  # the Demo mission with a clear front


def post(url: str, body: dict) -> int:
    req = urllib.request.Request(url + "control", json.dumps(body).encode(), {"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=2) as r:
            return r.status
    except urllib.error.HTTPError as exc:
        return exc.code


def test_run_serves_groot2_and_the_pages_stop_button_holds_the_motors(monkeypatch) -> None:
    monkeypatch.setenv(TOKEN_ENV, "field-token")
    lidar, motors = AsciiLidarDevice(SpinningScan(wall, rate=3600)), ServoBridgeDevice()
    emulated = DeviceThread(lidar, motors).__enter__()
    groot, web = free_port(), free_port()
    url = f"http://127.0.0.1:{web}/"
    seen: dict[str, object] = {}

    def drives_after(t: float) -> bool:
        return any((e.left, e.right) == DRIVE and e.t > t for e in motors.events)

    def operator() -> None:  # what a person does while the run goes on (run itself needs the main thread)
        seen["drove"] = wait_until(lambda: drives_after(0), timeout=15)  # after the monitor process started
        client = Groot2Client(groot)
        try:
            seen["tree"] = client.full_tree()
            seen["statuses"] = client.statuses()
        finally:
            client.close()
        seen["no token"] = post(url, {"stop": True})
        seen["hold"] = post(url, {"stop": True, "token": "field-token"})
        held = time.monotonic()
        seen["stopped"] = wait_until(lambda: motors.events[-1].why == "stop", timeout=1)
        time.sleep(0.5)
        seen["drove while held"] = drives_after(held + 0.1)
        seen["release"] = post(url, {"stop": False, "token": "field-token"})
        released = time.monotonic()
        seen["drove after release"] = wait_until(lambda: drives_after(released), timeout=1)

    person = threading.Thread(target=operator)
    person.start()
    try:
        rc = main(["run", str(TREES_DIR / "demo.yaml"), "--lidar", f"ascii:{lidar.path}",
                   "--motors", f"servo-bridge:{motors.path}", "--duration", "4", "--groot", str(groot), "--web", str(web)])
    finally:
        person.join(timeout=10)
        emulated.close()
    assert rc == 0 and seen["drove"]
    assert "<BehaviorTree" in seen["tree"] and 2 in seen["statuses"].values()  # something succeeded this tick
    assert seen["no token"] == 403 and seen["hold"] == 200 and seen["stopped"]
    assert not seen["drove while held"]
    assert seen["release"] == 200 and seen["drove after release"]


def test_run_watch_swaps_a_saved_tree_with_no_gap_and_no_stale_command_on_the_wire(tmp_path) -> None:
    tree = tmp_path / "mission.yaml"
    text = (TREES_DIR / "demo.yaml").read_text().replace("demo_module.yaml", str(TREES_DIR / "demo_module.yaml"))
    tree.write_text(text)
    lidar, motors = AsciiLidarDevice(SpinningScan(wall, rate=3600)), ServoBridgeDevice()
    emulated = DeviceThread(lidar, motors).__enter__()
    module = tmp_path / "demo_module.yaml"
    module.write_text((TREES_DIR / "demo_module.yaml").read_text())
    tree.write_text(text.replace(str(TREES_DIR / "demo_module.yaml"), str(module)))
    marks: dict[str, float] = {}

    def edit() -> None:  # the operator saves the subtree with a slower forward goal, once the robot drives
        wait_until(lambda: any((e.left, e.right) == DRIVE for e in motors.events), timeout=15)
        time.sleep(0.5)
        marks["saved"] = time.monotonic()
        module.write_text(module.read_text().replace("forward: 1.0", "forward: 0.5"))

    editor = threading.Thread(target=edit)
    editor.start()
    try:
        rc = main(["run", str(tree), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}",
                   "--duration", "3", "--watch"])
    finally:
        editor.join()
        emulated.close()
    assert rc == 0
    # Every frame the bridge received (keepalives included), from the first drive to the end-of-run stop.
    frames = [(t, cmd) for t, cmd in motors.lines if not cmd.hello]
    first = next(i for i, (_, c) in enumerate(frames) if (c.left, c.right) == DRIVE and not c.stop)
    last = max(i for i, (_, c) in enumerate(frames) if not c.stop)
    during = frames[first:last + 1]
    commands = [(c.left, c.right) for _, c in during]
    assert not any(c.stop for _, c in during), "a stop frame while driving"
    slower = next(c for c in commands if c != DRIVE)
    assert slower[0] > DRIVE[0]  # forward 0.5 is a command nearer the 95 rest
    swapped = commands.index(slower)
    assert set(commands[:swapped]) == {DRIVE} and set(commands[swapped:]) == {slower}, "a stale command after the swap"
    # Swapped soon after the save: the reload process looks every 0.25 s (slack for a loaded machine).
    assert marks["saved"] < during[swapped][0] < marks["saved"] + 3.0
    # The old command's last frame to the new one's first: within the host's 100 ms keepalive (+ scheduling).
    assert during[swapped][0] - during[swapped - 1][0] < 0.15
