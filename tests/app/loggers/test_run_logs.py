"""``rowpilot run --btlog --log`` against emulated devices: the real-time run's transitions, replayable."""

from __future__ import annotations

import pytest

from rowpilot.app.cli import main
from rowpilot.app.loggers.btlog import read_btlog
from rowpilot.hardware.emulators import AsciiLidarDevice, ServoBridgeDevice, SpinningScan

from tests.support.devices import wall
from tests.support.runs import demo_tree

pytestmark = pytest.mark.wallclock  # ptys and the tick schedule, against the wall clock


def test_a_run_logs_what_its_replay_logs(tmp_path, devices) -> None:
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    tree, capture = demo_tree(tmp_path), tmp_path / "run.capture.jsonl"
    run_log, replay_log, db = tmp_path / "run.btlog", tmp_path / "replay.btlog", tmp_path / "run.sqlite"
    assert main(["run", str(tree), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}",
                 "--duration", "1.2", "--record", str(capture), "--btlog", str(run_log), "--log", str(db)]) == 0
    assert main(["replay", str(capture), "--tree", str(tree), "--btlog", str(replay_log)]) == 0
    ran, replayed = read_btlog(run_log), read_btlog(replay_log)
    assert ran.xml == replayed.xml and ran.transitions  # the same tree, the same uids
    # The capture holds each tick's clock, so the replay's transitions are the run's, time and all.
    assert [(t.t_us, t.uid, t.status) for t in ran.transitions] == [(t.t_us, t.uid, t.status) for t in replayed.transitions]
    assert main(["log", str(db), "--summary"]) == 0


def test_a_log_that_cannot_be_written_stops_the_run_before_a_port_opens(tmp_path, capsys) -> None:
    code = main(["run", str(demo_tree(tmp_path)), "--lidar", "ascii:/dev/null-no-such", "--motors",
                 "servo-bridge:/dev/null-no-such", "--btlog", str(tmp_path / "no" / "such" / "run.btlog")])
    assert code == 2
    err = capsys.readouterr().err
    assert "--btlog" in err and "cannot write" in err and "Traceback" not in err
