"""Localise: the localiser's adapter: it predicts every tick, corrects once a scan, writes pose, lattice and aisle."""

from __future__ import annotations

import math

import pytest

from rowpilot.core import keys
from rowpilot.behaviours.pose import Localise
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core.values import MotorCommand
from rowpilot.estimation.robot import RobotModel
from tests.estimation.scans import lines_at


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_it_corrects_once_a_scan_and_dead_reckons_between() -> None:
    clock = Clock()
    h = LeafHarness(Localise(), {keys.ROW_LINES: lines_at(0.5, 0.10, 0.0), keys.MOTORS: MotorCommand(95, 95)},
                    bindings={"clock": clock})
    assert h.tick() == Status.SUCCESS
    assert h.get(keys.POSE).y == pytest.approx(0.10, abs=0.01) and h.get(keys.POSE_AISLE) == 0
    assert h.get(keys.POSE_LATTICE).aisle_width == pytest.approx(0.9, abs=0.02)
    h.set_key(keys.MOTORS, MotorCommand(70, 70))
    for _ in range(50):  # the same scan: no correction, dead reckoning alone
        clock.t += 0.01
        h.tick()
    assert h.get(keys.POSE).x == pytest.approx(0.5 * 25 / 70 * 0.5, rel=1e-6)  # 0.5 s at command 70


def test_the_robot_model_s_treads_drive_the_prediction() -> None:
    clock = Clock()
    wide = Localise(robot=RobotModel(track_width=0.5))
    h = LeafHarness(wide, {keys.ROW_LINES: lines_at(0.5, 0.0, 0.0), keys.MOTORS: MotorCommand(82, 108)},
                    bindings={"clock": clock})
    h.tick()
    for _ in range(100):
        clock.t += 0.01
        h.tick()
    turned = -(2 * 0.5 * 13 / 70) / 0.50  # 1 s: the wider track turns slower
    assert h.get(keys.POSE).heading == pytest.approx(turned, rel=1e-3)


def test_needs_a_clock() -> None:
    with pytest.raises(RuntimeError, match="clock"):
        LeafHarness(Localise(), {})


def test_before_any_scan_it_stands_at_the_origin() -> None:
    h = LeafHarness(Localise(), {}, bindings={"clock": Clock()})
    assert h.tick() == Status.SUCCESS
    assert h.get(keys.POSE) == (0.0, 0.0, 0.0) and math.isclose(h.get(keys.POSE_LATTICE).pitch, 1.7)


def test_the_pitch_a_headland_turn_measured_is_taken_once_a_map() -> None:
    from rowpilot.estimation.headland import HeadlandMap

    clock = Clock()
    h = LeafHarness(Localise(), {keys.ROW_LINES: lines_at(0.5, 0.0, 0.0, time=0.0), keys.MOTORS: MotorCommand(95, 95)},
                    bindings={"clock": clock})
    h.tick()
    lines = (-2.47, -1.57, -0.45, 0.45)
    unsure = HeadlandMap(-1, 0.9, lines, -2.02, False, -2.47, 0.0, pitch=None)
    h.set_key(keys.TURN_MAP, unsure)
    clock.t = 0.1
    h.set_key(keys.ROW_LINES, lines_at(0.5, 0.0, 0.0, time=0.1))
    h.tick()
    assert h.get(keys.POSE_LATTICE).pitch == pytest.approx(1.7)  # the next aisle not seen whole: nothing learnt
    seen = unsure._replace(found=True, pitch=2.02)
    h.set_key(keys.TURN_MAP, seen)
    for scan in range(2, 6):  # the same map, four scans: taken once
        clock.t = 0.1 * scan
        h.set_key(keys.ROW_LINES, lines_at(0.5, 0.0, 0.0, time=clock.t))
        h.tick()
    assert h.get(keys.POSE_LATTICE).pitch == pytest.approx(1.7 + 0.2 * 0.32)


def test_an_answer_to_a_call_that_named_an_aisle_puts_the_robot_in_it() -> None:
    from rowpilot.core.values import PutIn

    def answered(put_in: PutIn | None) -> int:
        clock = Clock()
        h = LeafHarness(Localise(), {keys.ROW_LINES: lines_at(5.0, 0.0, 0.0), keys.MOTORS: MotorCommand(95, 95),
                                     keys.HELP_ANSWERS: 1, keys.POSE_PUT_IN: put_in}, bindings={"clock": clock})
        for k in range(10):  # in aisle 0 (the first answer's settling over)
            clock.t = 0.1 * k
            h.set_key(keys.ROW_LINES, lines_at(5.0, 0.0, 0.0, time=clock.t))
            h.tick()
        assert h.get(keys.POSE_AISLE) == 0
        h.set_key(keys.HELP_ANSWERS, 2)  # the call answered: carried into aisle 2
        for k in range(10, 30):
            clock.t = 0.1 * k
            h.set_key(keys.ROW_LINES, lines_at(5.0, -3.4, 0.0, time=clock.t))
            h.tick()
        return h.get(keys.POSE_AISLE)

    assert answered(PutIn(2, 1)) == 2  # named while that call stood
    assert answered(PutIn(2, 0)) == 0  # named for an earlier call: the aisle nearest where it was
    assert answered(None) == 0
