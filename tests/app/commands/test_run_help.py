"""``rowpilot run --on-help``: a call for help on the real robot's path runs the command once, off the tick."""

from __future__ import annotations

from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.core.capture import CaptureReader
from rowpilot.hardware.emulators import AsciiLidarDevice, ServoBridgeDevice, SpinningScan

from tests.support.devices import wall
from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock

TREE = """
tree:
  sequence: Call at once
  children:
    - leaf: LidarIn
    - leaf: FlagsIn
    - {leaf: SetGoals, turning: 0.0, forward: 1.0}
    - running_is_success: Calling
      child: {leaf: CallForHelp, reason: test call}
    - leaf: MotorsOut
      stop_on: [/mission/help]
"""


def test_run_on_help_runs_the_command_once_and_the_call_is_in_the_capture(tmp_path: Path, devices) -> None:
    tree = tmp_path / "call.yaml"
    tree.write_text(TREE)
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    out, capture = tmp_path / "calls.txt", tmp_path / "run.jsonl"
    rc = main(["run", str(tree), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}",
               "--duration", "1.0", "--record", str(capture),
               "--on-help", f'echo "$ROWPILOT_HELP_REASON at $ROWPILOT_HELP_TIME" >> {out}'])
    assert rc == 0
    assert wait_until(out.exists)
    (line,) = out.read_text().splitlines()
    assert line.startswith("test call at ")
    raised = [t for t in CaptureReader(capture) if t.help]
    assert [t.help["reason"] for t in raised] == ["test call"]
    # the call stops the motors however the goals ask to drive: nothing but stops and the setup's rest
    assert {(e.left, e.right) for e in motors.events if e.why != "boot"} <= {(90, 90), (95, 95)}
