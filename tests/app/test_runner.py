"""The runner with the shipped mission: bindings, faults the tree sees, motors that stop."""

from __future__ import annotations

import pytest

from rowpilot.core import keys
from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.app.runner import Runner
from rowpilot.trees import MISSION
from rowpilot.core.wire.lidar_ascii import encode

ROW = b"".join(encode(a % 360, 1200) for a in range(361))  # a full turn, plants on both sides, proven as it comes round


def mission(clock=None) -> tuple[Runner, BufferSource, RecordingSink]:
    src, sink = BufferSource(), RecordingSink()
    bindings = {"lidar": src, "flags": StaticFlags(), "motors": sink}
    if clock is not None:
        bindings["clock"] = clock
    return Runner(MISSION, bindings), src, sink


def test_with_a_clock_the_robot_waits_for_a_full_turn_and_stops_when_data_goes_stale() -> None:
    now = [0.0]
    runner, src, sink = mission(lambda: now[0])
    runner.tick()
    assert runner.get(keys.MODULE) == "Idle" and sink.stops == 1  # no data yet: stopped
    src.push(ROW)
    now[0] = 0.2
    runner.tick()
    assert runner.get(keys.MODULE) == "Picking" and runner.get(keys.MOTORS).left < 90  # driving
    now[0] = 0.8  # silence for 0.6 s
    runner.tick()
    assert runner.get(keys.LIDAR_STALE) and runner.get(keys.MODULE) == "Idle"
    assert sink.stops == 2 and runner.get(keys.MOTORS) == (90, 90)


def test_a_run_time_fault_stops_the_motors_until_cleared() -> None:
    runner, src, sink = mission()
    src.push(ROW)
    runner.tick()
    driving = runner.get(keys.MOTORS)
    runner.set_fault(keys.TICK_LATE, True)
    runner.tick()
    assert sink.stops == 1 and runner.faults() == {keys.TICK_LATE}
    runner.set_fault(keys.TICK_LATE, False)
    runner.tick()
    assert runner.get(keys.MOTORS) == driving and sink.writes[-1] == tuple(driving)


def test_missing_binding_names_what_is_missing() -> None:
    with pytest.raises(RuntimeError, match="no motor sink bound as 'motors'"):
        Runner(MISSION, {"lidar": BufferSource(), "flags": StaticFlags()})


def test_trace_line_shape() -> None:
    runner, src, _ = mission()
    runner.tick()
    line = runner.trace()
    assert set(line) == {"tick", "module", "direction", "next_turn", "rows_picked", "readings", "goals", "motors",
                         "state", "motors_raw"}
    assert line["tick"] == 0 and line["state"] == {"picking": "STRAIGHT", "go_home": "INROW"}
