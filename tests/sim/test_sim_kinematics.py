"""The tank: the inverse of the original's motor formula, then skid-steer kinematics."""

from __future__ import annotations

import math

import pytest

from rowpilot.sim.field import RobotSpec
from rowpilot.sim.robot import Tank, tread_percent

SPEC = RobotSpec()  # 0.5 m/s at tread percent 1, treads 0.40 m apart, deadband 90..95


def drive(tank: Tank, left: int, right: int, seconds: float, step: float = 0.01) -> None:
    tank.command(left, right)
    for _ in range(int(round(seconds / step))):
        tank.step(step)


def test_tread_percent_inverts_the_motor_formula() -> None:
    # The original: command = int(95 - 70 * percent).
    for percent in (-1.0, -0.5, -0.1, 0.2, 0.35, 0.85, 1.0):
        command = 95 - 70 * percent
        if 90 <= command <= 95:
            continue
        assert tread_percent(command, SPEC) == pytest.approx(percent)
    assert tread_percent(70, SPEC) == pytest.approx(25 / 70)  # forward 1, turning 0: the cruise command


def test_the_deadband_holds_both_stops() -> None:
    # 90 is the controller's stop (what stop() sends), 95 the formula's zero (Idle).
    for command in (90, 92, 95):
        assert tread_percent(command, SPEC) == 0.0
    assert tread_percent(89, SPEC) == pytest.approx(6 / 70)
    assert tread_percent(96, SPEC) == pytest.approx(-1 / 70)
    assert tread_percent(0, SPEC) == 1.0 and tread_percent(180, SPEC) == -1.0  # saturates


def test_straight_line() -> None:
    tank = Tank(SPEC, 0.0, 0.0, 0.0)
    drive(tank, 70, 70, 10.0)
    v = 0.5 * 25 / 70  # m/s: the seed's 0.5 m/s times the cruise tread percent
    s = tank.state
    assert s.x == pytest.approx(10 * v, abs=1e-9)
    assert s.y == pytest.approx(0.0, abs=1e-12) and s.heading == pytest.approx(0.0, abs=1e-12)


def test_straight_line_at_a_heading() -> None:
    tank = Tank(SPEC, 1.0, 2.0, math.radians(30))
    drive(tank, 60, 60, 2.0)  # percent 0.5: 0.25 m/s
    assert (tank.state.x, tank.state.y) == pytest.approx((1 + 0.5 * math.cos(math.radians(30)), 2 + 0.5 * 0.5))


def test_spin_in_place() -> None:
    # Left tread back at half speed, right forward at half speed: a CCW spin of
    # (0.25 + 0.25) / 0.40 = 1.25 rad/s about the reference point.
    tank = Tank(SPEC, 3.0, -1.0, 0.0)
    drive(tank, 130, 60, 2.0)
    s = tank.state
    assert (s.x, s.y) == pytest.approx((3.0, -1.0), abs=1e-12)
    assert s.heading == pytest.approx(2.5)
    assert tank.speeds() == pytest.approx((0.0, 1.25))


def test_turning_left_is_positive_like_the_turning_goal() -> None:
    tank = Tank(SPEC, 0.0, 0.0, 0.0)
    drive(tank, 80, 60, 1.0)  # right tread faster
    assert tank.state.heading > 0 and tank.state.y > 0


def test_arc_radius() -> None:
    # Percents 0.5 (left) and 0.7 (right): R = (W/2) (pr + pl) / (pr - pl) = 0.2 * 6 = 1.2 m,
    # the centre 1.2 m to the left of the start.
    tank = Tank(SPEC, 0.0, 0.0, 0.0)
    tank.command(60, 46)
    for _ in range(500):
        tank.step(0.013)
        s = tank.state
        assert math.hypot(s.x - 0.0, s.y - 1.2) == pytest.approx(1.2, abs=1e-9)
    v, w = tank.speeds()
    assert v / w == pytest.approx(1.2)


def test_skid_and_slip() -> None:
    skid = Tank(RobotSpec(skid=1.5), 0.0, 0.0, 0.0)
    drive(skid, 130, 60, 1.0)
    assert skid.state.heading == pytest.approx(1.25 / 1.5)
    slip = Tank(RobotSpec(slip=0.2), 0.0, 0.0, 0.0)
    drive(slip, 60, 60, 1.0)
    assert slip.state.x == pytest.approx(0.25 * 0.8)


def test_acceleration_limit() -> None:
    tank = Tank(RobotSpec(accel=0.5), 0.0, 0.0, 0.0)
    drive(tank, 60, 60, 0.2)  # target 0.25 m/s, reached after 0.5 s
    assert tank.state.v_left == pytest.approx(0.1)
    assert tank.state.x == pytest.approx(0.5 * 0.5 * 0.2**2)
    drive(tank, 60, 60, 1.0)
    assert tank.state.v_left == pytest.approx(0.25)
    # 0.5 s of ramp (0.0625 m) then 0.7 s at 0.25 m/s
    assert tank.state.x == pytest.approx(0.0625 + 0.7 * 0.25)
