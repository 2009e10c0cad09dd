"""The live view: keys from a terminal (a pty standing in for the operator's), redraws."""

from __future__ import annotations

import io
import os
import termios
import time

import pytest

from rowpilot.app.live.terminal import LiveView

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock


def test_keys_arrive_without_enter_and_the_terminal_is_restored():
    master, slave = os.openpty()
    inp = os.fdopen(slave, "r", closefd=False)
    before = termios.tcgetattr(slave)
    out = io.StringIO()
    view = LiveView(out=out, inp=inp)
    view.start()
    assert not termios.tcgetattr(slave)[3] & termios.ICANON  # cbreak: one key at a time
    os.write(master, b"b q")
    deadline = time.monotonic() + 2
    got = ""
    while "q" not in got and time.monotonic() < deadline:
        got += view.keys()
    assert got == "b q"
    view.show("TREE")
    assert "TREE" in out.getvalue() and "flag letter or 1-6" in out.getvalue()
    view.close()
    assert termios.tcgetattr(slave) == before
    os.close(master)
    os.close(slave)


def test_without_a_terminal_there_are_no_keys_and_no_error():
    view = LiveView(out=io.StringIO(), inp=io.StringIO())
    view.start()
    assert view.keys() == ""
    view.close()


class Keys:
    def __init__(self, keys: str) -> None:
        self._keys = keys

    def keys(self) -> str:
        out, self._keys = self._keys, ""
        return out

    def due(self) -> bool:
        return False


def test_live_keys_toggle_flags_hold_the_motors_and_quit():
    from rowpilot.app.cli import build_parser
    from rowpilot.app.commands.run import Robot, _live_step

    argv = ["run", "--lidar", "ascii:/dev/null", "--motors", "servo-bridge:/dev/null"]
    args = build_parser(argv).parse_args(argv)
    robot = Robot(args)
    assert _live_step(Keys("ba "), None, robot, None) is False
    assert robot.keyboard.read() == {"basketFull", "armBusy"}
    assert robot.safe.holds == {"operator"}
    _live_step(Keys(" "), None, robot, None)
    assert robot.safe.holds == set()
    assert _live_step(Keys("q"), None, robot, None) is True


def test_run_live_frame_is_the_sim_views_header_and_tree_panel():
    from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
    from rowpilot.app.cli import build_parser
    from rowpilot.app.commands.run import Robot, _frame
    from rowpilot.hardware.safety import TickSchedule
    from rowpilot.app.runner import Runner
    from rowpilot.trees import MISSION

    argv = ["run", "--lidar", "ascii:/dev/null", "--motors", "servo-bridge:/dev/null"]
    robot = Robot(build_parser(argv).parse_args(argv))
    runner = Runner(MISSION, {"lidar": BufferSource(), "flags": StaticFlags(), "motors": RecordingSink()}, render=True)
    runner.tick()
    robot.safe.hold("operator")
    lines = _frame(runner, robot, TickSchedule(50), 80, 24).splitlines()
    assert len(lines) <= 24 and max(map(len, lines)) <= 80
    assert lines[0].startswith("module ") and "picking STRAIGHT" in lines[0] and "HELD" in lines[1]
    assert any("flags on: none" in line for line in lines) and any("Mission" in line for line in lines)
    assert lines[-1].startswith("tick 1:")
