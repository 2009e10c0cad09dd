"""MotorsOut: the spec's formula, write-on-change, start-up sequence, stop on faults."""

from __future__ import annotations

import pytest

from rowpilot.core import keys
from rowpilot.core.io import RecordingSink
from rowpilot.behaviours.motors import MotorsOut, servo_commands
from rowpilot.behaviours.testing import LeafHarness
from rowpilot.core.values import Goals, MotorCommand


def harness(goals: Goals, **params) -> tuple[LeafHarness, RecordingSink]:
    sink = RecordingSink()
    return LeafHarness(MotorsOut(**params), {keys.GOALS: goals}, bindings={"motors": sink}), sink


def test_startup_writes_stop_then_rest() -> None:
    h, sink = harness(Goals(0.0, 0.0))
    assert sink.writes == [(90, 90), (95, 95)]
    assert h.get(keys.MOTORS) == MotorCommand(95, 95)


@pytest.mark.parametrize(
    "goals,expected",
    [
        (Goals(0.0, 1.0), (70, 70)),  # full forward: both 70
        (Goals(0.0, 0.0), (95, 95)),
        (Goals(1.0, 0.0), (130, 60)),  # turning left: left tread back, right forward
        (Goals(-0.3, 0.5), (int(95 - 70 * (0.175 + 0.15)), int(95 - 70 * (0.175 - 0.15)))),
    ],
)
def test_formula_truncates_toward_zero(goals: Goals, expected: tuple[int, int]) -> None:
    h, sink = harness(goals)
    h.tick()
    assert h.get(keys.MOTORS) == MotorCommand(*expected)
    assert h.get(keys.MOTORS_RAW) == pytest.approx(servo_commands(goals, 95, 70, 0.35, 0.5))


def test_writes_only_when_a_command_changes() -> None:
    h, sink = harness(Goals(0.0, 1.0))
    h.tick()
    h.tick()
    assert sink.writes[2:] == [(70, 70)]
    h.set_key(keys.GOALS, Goals(0.0, 0.0))
    h.tick()
    assert sink.writes[2:] == [(70, 70), (95, 95)]
    h.tick()
    assert len(sink.writes) == 4


def test_a_fault_stops_the_motors_until_it_clears() -> None:
    h, sink = harness(Goals(0.0, 1.0))
    h.tick()
    h.set_key(keys.LIDAR_STALE, True)
    h.tick()
    assert sink.stops == 1 and h.get(keys.MOTORS) == MotorCommand(90, 90)
    h.tick()
    assert sink.stops == 1  # already stopped: not written again
    h.set_key(keys.LIDAR_STALE, False)
    h.tick()
    assert sink.writes[-1] == (70, 70) and h.get(keys.MOTORS) == MotorCommand(70, 70)


def test_stop_keys_are_a_parameter() -> None:
    h, sink = harness(Goals(0.0, 1.0), stop_on=[])
    h.set_key(keys.LIDAR_STALE, True)
    h.tick()
    assert sink.stops == 0


def test_the_mapping_and_the_stop_are_the_robot_model_s() -> None:
    from rowpilot.estimation.robot import Command, GoalMapping, RobotModel

    robot = RobotModel(command=Command(neutral=100, span=50, stop=92), goals=GoalMapping(speed_multiplier=0.5))
    h, sink = harness(Goals(0.0, 1.0), robot=robot)
    assert sink.writes == [(92, 92), (100, 100)]
    h.tick()
    assert h.get(keys.MOTORS) == MotorCommand(75, 75)  # 100 - 50 * 0.5
