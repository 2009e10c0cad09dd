"""``rowpilot run`` with a tree state that no branch handles: the motor wire sees the stop, and it holds.

The row end of an aisle (nothing near on either side) sends Picking to
TURNING, which tests/data/trees/straight_only_picking.yaml has no branch for;
"shipped" is the shipped mission's arrangement, "bare" a root sequence with
MotorsOut last and no fallback (the runner's check alone).
Before, the Module selector failed before MotorsOut ticked and the last
driving command kept being sent.
"""

from __future__ import annotations

import json
import logging
import threading
import time
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.hardware.emulators import AsciiLidarDevice, ServoBridgeDevice, SpinningScan

from tests.support.devices import wall
from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

DATA = Path(__file__).resolve().parents[2] / "data" / "trees"  # tests/data/trees

STOP_BOUND_S = 0.100
TURN_S = 0.1  # a full turn at 3600 angles/s: the table sees the row end within it


@pytest.mark.parametrize("arrangement", ["shipped", "bare"])
def test_a_state_no_branch_handles_stops_the_motors_and_keeps_them_stopped(tmp_path, devices, caplog, arrangement):
    tree = DATA / ("mission_straight_only.yaml" if arrangement == "shipped" else "bare_mission.yaml")
    scene = {"distance": wall}
    lidar = AsciiLidarDevice(SpinningScan(lambda a: scene["distance"](a), rate=3600))
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    marks: dict[str, float] = {}

    def row_end() -> None:
        scene["distance"] = lambda a: 2500  # past the bed end: nothing on either side
        marks["row_end"] = time.monotonic()

    def drive_then_row_end() -> None:  # relative to the first drive: start-up is slow on a loaded machine
        if wait_until(lambda: any(e.why == "command" and e.left < 90 for e in motors.events), timeout=10):
            time.sleep(0.5)
            row_end()

    caplog.set_level(logging.INFO, logger="rowpilot")
    threading.Thread(target=drive_then_row_end, daemon=True).start()
    capture = tmp_path / "run.capture.jsonl"
    rc = main(["run", str(tree), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}",
               "--duration", "6", "--record", str(capture)])
    assert rc == 0
    assert wait_until(lambda: motors.events[-1].why == "stop")
    assert "row_end" in marks, "the robot never drove down the aisle"
    assert [e for e in motors.events if e.why == "command" and e.left < 90 and e.t < marks["row_end"]]
    stop = [e for e in motors.events if e.why == "stop" and e.t >= marks["row_end"]][0]
    assert stop.t - marks["row_end"] < TURN_S + 2 * 0.02 + STOP_BOUND_S  # the turn that sees it, two 50 Hz ticks
    # Nothing but the stop after it, to the end of the run.
    assert [(e.left, e.right) for e in motors.events if e.t >= stop.t] == [(90, 90)] * len([e for e in motors.events if e.t >= stop.t])
    assert "faults: tree_failed" in caplog.text  # the status line (and the live view, which shows it)
    lines = [json.loads(x) for x in capture.read_text().splitlines()]
    failed = [i for i, x in enumerate(lines) if "/faults/tree_failed" in x.get("faults", [])]
    assert failed and failed == list(range(failed[0], len(lines)))  # raised, and up to the end
    # The capture replays to the same decisions, the fault derived again.
    trace = tmp_path / "trace.jsonl"
    assert main(["replay", str(capture), "--tree", str(tree), "--trace", str(trace)]) == 0
    replayed = [json.loads(x)["motors"] for x in trace.read_text().splitlines()]
    if arrangement == "shipped":  # MotorsOut itself wrote the stop on the failing tick
        assert replayed[failed[0]] == {"left": 90, "right": 90}
    assert replayed[-1] == {"left": 90, "right": 90}
