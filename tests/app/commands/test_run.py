"""``rowpilot run`` end to end against emulated devices: driving, recording, and stopping on every fault.

The stop bound: the stop must be on the motor wire within 100 ms of the fault
becoming detectable (a read error at once for an unplugged LIDAR; for a silent
one, once a feeler window's angles are 0.5 s old, at most 0.5 s after the last
packet). The emulators timestamp what they receive
in a thread polling every millisecond.
"""

from __future__ import annotations

import json
import re
import logging
import signal
import subprocess
import sys
import time

import pytest

from rowpilot.app.cli import main
from rowpilot.hardware.emulators import AsciiLidarDevice, FlagDevice, RplidarDevice, SabertoothDevice, SabertoothSimpleDevice, ServoBridgeDevice, SpinningScan
from rowpilot.core.wire import servo_bridge as sb

from tests.support.devices import wall
from tests.support.runs import DRIVE, STOP_BOUND_S, at, demo_tree, drives_after, stops_after
from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

def test_a_run_drives_records_and_stops_at_the_end(tmp_path, devices):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    capture = tmp_path / "run.capture.jsonl"
    rc = main(["run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--duration", "1.2", "--record", str(capture)])
    assert rc == 0
    assert wait_until(lambda: motors.events[-1].why == "stop")  # the end of the run stops
    assert drives_after(motors, 0)
    # Stale from start-up until the first full turn: the first thing after the setup commands is the stop.
    applied = [(e.left, e.right) for e in motors.events if e.why != "boot"]
    assert applied[:3] == [(90, 90), (95, 95), (90, 90)]
    # (A tick delayed 100 ms by a loaded machine writes one more stop: SafeSink's deadline.)
    assert [a for a in applied[3:] if a != (90, 90)][0] == DRIVE
    # The capture replays to the same decisions (the clock and the bytes are recorded).
    lines = [json.loads(x) for x in capture.read_text().splitlines()]
    assert len(lines) >= 20 and all("clock" in x for x in lines)
    trace = tmp_path / "trace.jsonl"
    assert main(["replay", str(capture), "--tree", str(demo_tree(tmp_path)), "--trace", str(trace)]) == 0
    replayed = [tuple(json.loads(x)["motors"].values()) for x in trace.read_text().splitlines()]
    assert replayed[0] == (90, 90) and replayed[-1] == DRIVE
    recorded = sum(len(x["lidar"]) for x in lines)
    assert 0.9 * lidar.pty.written < recorded <= lidar.pty.written  # all but the bytes after the last tick


def test_the_tick_loop_runs_with_setup_frozen_out_of_the_collector(tmp_path, devices, monkeypatch):
    """gc.freeze() before the first tick (a full collection scanning setup's objects would stall a tick), undone at the end."""
    import gc

    from rowpilot.app.commands import run as run_command

    frozen: list[int] = []
    wait = run_command.TickSchedule.wait

    def spied(self):  # what the collector holds frozen as each tick starts
        frozen.append(gc.get_freeze_count())
        return wait(self)

    monkeypatch.setattr(run_command.TickSchedule, "wait", spied)
    lidar, motors = AsciiLidarDevice(SpinningScan(wall, rate=3600)), ServoBridgeDevice()
    devices(lidar, motors)
    before = gc.get_freeze_count()
    rc = main(["run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}",
               "--duration", "0.3"])
    assert rc == 0 and len(frozen) >= 5
    assert min(frozen) > before  # the tree, the drivers, the runner: frozen from the first tick on
    assert gc.get_freeze_count() == 0  # and given back to the collector when the run ends


def test_unplugged_lidar_stops_within_100_ms_and_resumes_after_a_full_turn(tmp_path, devices, caplog):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600), link=tmp_path / "lidar")
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    marks: dict[str, float] = {}

    def unplug() -> None:
        marks["unplug"] = time.monotonic()
        lidar.unplug()

    def plug() -> None:
        marks["plug"] = time.monotonic()
        lidar.plug()

    at(1.0, unplug)
    at(1.6, plug)
    rc = main(["run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--duration", "3.5"])
    assert rc == 0
    assert drives_after(motors, 0)[0] < marks["unplug"]
    stop = stops_after(motors, marks["unplug"])[0]
    assert stop - marks["unplug"] < STOP_BOUND_S
    assert "LIDAR" in caplog.text and "lost" in caplog.text and "reconnected" in caplog.text
    resumed = drives_after(motors, marks["unplug"])
    assert resumed and resumed[0] > marks["plug"] + 0.09  # a full turn at 3600 angles/s takes 0.1 s


def test_silent_lidar_goes_stale_and_stops_within_100_ms_of_the_timeout(tmp_path, devices):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    marks: dict[str, float] = {}

    def hush() -> None:
        lidar.silent = True
        marks["silent"] = time.monotonic()

    def speak() -> None:
        lidar.silent = False
        marks["speak"] = time.monotonic()

    at(1.0, hush)
    at(2.0, speak)
    rc = main(["run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--duration", "3"])
    assert rc == 0
    stop = stops_after(motors, marks["silent"])[0]
    # Stale once a feeler window's angles are 0.5 s old (LidarIn's stale_after): they were
    # refreshed 0 to 0.1 s (one turn at 3600 angles/s) before the LIDAR went silent.
    assert 0.5 - 0.1 - 0.02 < stop - marks["silent"] < 0.5 + STOP_BOUND_S
    resumed = drives_after(motors, stop)
    assert resumed and resumed[0] > marks["speak"] + 0.09  # only after a fresh full turn


def test_unplugged_motor_port_reconnects_with_the_stop_first(tmp_path, devices, caplog):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = ServoBridgeDevice(link=tmp_path / "motors")
    devices(lidar, motors)
    marks: dict[str, float] = {}

    def unplug() -> None:
        marks["unplug"] = time.monotonic()
        motors.unplug()

    def plug() -> None:
        motors.plug()
        marks["plug"] = time.monotonic()
        marks["received"] = len(motors.pty.received)

    at(1.0, unplug)
    at(1.5, plug)
    rc = main(["run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--duration", "3"])
    assert rc == 0  # the process survived
    assert "motors" in caplog.text and "lost" in caplog.text and "reconnected" in caplog.text
    after = bytes(motors.pty.received[marks["received"]:])
    assert after.startswith(sb.STOP)  # the first frame on the new connection is the stop
    ready = [e.t for e in motors.events if e.why == "boot" and e.t >= marks["plug"]][0] + motors.boot_time
    first_line = [t for t, _ in motors.lines if t >= marks["plug"]][0]
    assert first_line - ready < STOP_BOUND_S + 0.1  # ready line, then the stop within a tick and a backoff step
    assert drives_after(motors, marks["plug"])  # and driving resumed


def test_rplidar_and_sabertooth_drive_too(tmp_path, devices):
    lidar = RplidarDevice(SpinningScan(wall, rate=3600))
    motors = SabertoothDevice(address=130)
    devices(lidar, motors)
    rc = main(["run", str(demo_tree(tmp_path)), "--lidar", f"rplidar:{lidar.path}", "--motors", f"sabertooth:{motors.path}",
               "--sabertooth-address", "130", "--motors-baud", "38400", "--duration", "1"])
    assert rc == 0
    assert motors.timeout == 0.5 and motors.bad_checksum == 0 and motors.other_address == 0
    assert (28, 28) in [(e.m1, e.m2) for e in motors.events]  # servo 70 on both treads: 20 * 127 / 90
    assert wait_until(lambda: (motors.events[-1].m1, motors.events[-1].m2) == (0, 0))  # and the stop at the end


def test_sabertooth_simple_drives_and_warns_once(tmp_path, devices, caplog):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = SabertoothSimpleDevice()
    devices(lidar, motors)
    rc = main(["run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"sabertooth-simple:{motors.path}", "--duration", "1"])
    assert rc == 0
    sent = [b for _, b in motors.bytes]
    assert sent[0] == 0  # stop on open
    assert 64 + 14 in sent and 192 + 14 in sent  # servo 70 on both treads
    assert wait_until(lambda: motors.bytes[-1][1] == 0)  # and the stop at the end
    assert caplog.text.count("no watchdog") == 1


def test_an_exception_in_a_leaf_stops_the_motors_before_exit(tmp_path, devices, caplog):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    tree = demo_tree(tmp_path, "    - leaf: tests.support.leaves:Boom\n      after: 20\n")
    rc = main(["run", str(tree), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--duration", "5"])
    assert rc == 1
    assert "a leaf failed" in caplog.text
    assert drives_after(motors, 0)
    assert wait_until(lambda: motors.events[-1].why == "stop")


def test_a_tick_far_too_late_stops_the_motors_until_ticks_are_on_time(tmp_path, devices, caplog):
    caplog.set_level(logging.INFO, logger="rowpilot")
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    tree = demo_tree(tmp_path, "    - leaf: tests.support.leaves:Nap\n      at: 20\n      seconds: 0.4\n")
    rc = main(["run", str(tree), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--duration", "2.5"])
    assert rc == 0
    first_drive = drives_after(motors, 0)[0]
    stops = stops_after(motors, first_drive)
    assert stops and stops[0] < motors.events[-1].t  # a stop mid-run, not only at the end
    assert drives_after(motors, stops[0])  # then driving again
    assert re.search(r"overruns [1-9]\d*, late [1-9]", caplog.text)  # counted and shown


def test_bad_arguments_and_missing_ports_are_one_line_exit_2(tmp_path, capsys):
    assert main(["run", "--lidar", "lidar:/dev/x", "--motors", "servo-bridge:/dev/y"]) == 2
    assert "unknown driver 'lidar'" in capsys.readouterr().err
    assert main(["run", "--lidar", "ascii", "--motors", "servo-bridge:/dev/y"]) == 2
    assert "DRIVER:URL" in capsys.readouterr().err
    assert main(["run", "--lidar", f"ascii:{tmp_path}/none", "--motors", f"servo-bridge:{tmp_path}/none"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot open" in err
    assert main(["run", "--lidar", "ascii:/dev/x", "--motors", "sabertooth:/dev/y", "--motors-baud", "4800"]) == 2
    assert "baud 4800" in capsys.readouterr().err


def test_a_motor_controller_that_never_answers_is_exit_2(tmp_path, devices, capsys):
    lidar = AsciiLidarDevice(SpinningScan(wall))
    motors = ServoBridgeDevice(answers=False)
    devices(lidar, motors)
    assert main(["run", "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}"]) == 2
    assert "no ready line" in capsys.readouterr().err


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_a_run_ends_with_the_stop_written(tmp_path, devices, sig, code):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    cmd = [sys.executable, "-m", "rowpilot", "run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}"]
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    try:
        assert wait_until(lambda: drives_after(motors, 0), timeout=15), "the run never drove"
        proc.send_signal(sig)
        assert proc.wait(timeout=10) == code
    finally:
        if proc.poll() is None:
            proc.kill()
    assert wait_until(lambda: motors.events[-1].why == "stop")
    assert bytes(motors.pty.received).endswith(sb.STOP)
    assert "Traceback" not in proc.stderr.read()


def test_a_lidar_that_never_sends_keeps_the_robot_stopped(tmp_path, devices):
    lidar = AsciiLidarDevice(SpinningScan(wall), silent=True)
    motors = ServoBridgeDevice()
    devices(lidar, motors)
    assert main(["run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--duration", "1"]) == 0
    assert not drives_after(motors, 0)
    applied = [(e.left, e.right) for e in motors.events if e.why != "boot"]
    assert applied[-1] == (90, 90) and set(applied) <= {(90, 90), (95, 95)}


def test_a_flag_controller_gone_quiet_stops_the_motors(tmp_path, devices, caplog):
    lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    motors = ServoBridgeDevice()
    flags = FlagDevice(lambda: set(), period=0.05)
    devices(lidar, motors, flags)
    marks: dict[str, float] = {}

    def hush() -> None:
        flags.silent = True
        marks["silent"] = time.monotonic()

    at(1.0, hush)
    at(1.8, lambda: setattr(flags, "silent", False))
    rc = main(["run", str(demo_tree(tmp_path)), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}",
               "--flags", flags.path, "--flags-timeout", "0.3", "--duration", "2.5"])
    assert rc == 0
    stop = stops_after(motors, marks["silent"])[0]
    assert stop - marks["silent"] < 0.3 + 0.05 + STOP_BOUND_S  # timeout, the controller's 50 ms period, the bound
    assert drives_after(motors, stop)  # back when the controller speaks again
    assert "no flag line" in caplog.text
