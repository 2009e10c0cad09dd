"""Localise and its parts: the inverted motor formula, the row fit, corrections from a ray-cast scan."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.core import keys
from rowpilot.behaviours.pose import Lattice, Localise, Pose, fit_rows, tread_speeds
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core.values import MotorCommand
from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.sim.geometry import RayCaster

V70 = 0.5 * 25 / 70  # m/s of a tread at command 70


def table_at(x: float, y: float, heading: float) -> np.ndarray:
    """The LIDAR table (mm, 360 angles) a robot at rest at this pose of default.yaml sees, noise-free."""
    field = load_field(DEFAULT_FIELD)
    caster = RayCaster(field.segments, field.circles, field.lidar.range)
    angles = np.radians(np.arange(360))
    d = caster.cast(np.full(360, x), np.full(360, y), heading + angles)
    return np.where(np.isfinite(d), np.rint(d * 1000.0), 0).astype(np.int32)


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def harness(table: np.ndarray, clock: Clock, command=MotorCommand(95, 95)) -> LeafHarness:
    return LeafHarness(Localise(), {keys.LIDAR_TABLE: table, keys.LIDAR_STAMPS: np.zeros(360),
                                    keys.MOTORS: command}, bindings={"clock": clock})


def settle(h: LeafHarness, clock: Clock, seconds: float) -> None:
    """Tick every 0.1 s for ``seconds`` with the table refreshed each time (the robot at rest)."""
    for _ in range(int(round(seconds / 0.1))):
        clock.t += 0.1
        h.set_key(keys.LIDAR_STAMPS, np.full(360, clock.t))
        h.tick()


def test_tread_speeds_invert_the_motor_formula() -> None:
    def f(cmd):
        return tread_speeds(cmd, 95, 70, (90, 95), 0.5)

    assert f((70, 70)) == pytest.approx((V70, V70))
    assert f((92, 95)) == (0.0, 0.0)  # the controller's deadband: both at rest
    assert f((119, 89)) == pytest.approx((-0.5 * 24 / 70, 0.5 * 6 / 70))
    assert f((0, 200)) == pytest.approx((0.5, -0.5))  # clipped at full speed
    assert tread_speeds((92, 92), 95, 70, None, 0.5) == pytest.approx((0.5 * 3 / 70,) * 2)


def test_fit_rows_finds_the_heading_and_the_two_lines() -> None:
    table = table_at(3.0, 0.08, math.radians(6.0))  # 8 cm left of the centre line, turned 6 deg left
    r = table / 1000.0
    ok = r > 0
    a = np.radians(np.nonzero(ok)[0])
    zeros = np.zeros(int(ok.sum()))
    fit = fit_rows(r[ok], a, zeros, zeros, zeros, 0.0, 0.0, math.radians(25), math.radians(2))
    assert fit is not None
    assert math.degrees(fit.heading) == pytest.approx(6.0, abs=0.3)
    assert [round(v, 2) for v, *_ in fit.lines] == [pytest.approx(-0.53, abs=0.02), pytest.approx(0.37, abs=0.02)]


def test_the_first_scan_sets_the_frame_and_the_start_side_bed_end() -> None:
    clock = Clock()
    h = harness(table_at(0.5, 0.10, math.radians(-8.0)), clock)
    assert h.tick() == Status.SUCCESS
    pose, lat = h.get(keys.POSE), h.get(keys.POSE_LATTICE)
    assert pose.x == 0.0 and pose.y == pytest.approx(0.10, abs=0.01)  # y = 0 on the aisle's centre line
    assert math.degrees(pose.heading) == pytest.approx(-8.0, abs=0.5)
    assert lat.aisle_width == pytest.approx(0.90, abs=0.02) and lat.pitch == 1.7
    assert lat.x_lo is None  # a bed end is a landmark once three sightings agree
    assert h.get(keys.POSE_AISLE) == 0
    settle(h, clock, 1.0)
    lat = h.get(keys.POSE_LATTICE)
    assert lat.x_lo == pytest.approx(-0.5, abs=0.05) and lat.x_hi is None  # the bed end 0.5 m behind


def test_dead_reckoning_from_the_commands_written() -> None:
    clock = Clock()
    h = harness(table_at(0.5, 0.0, 0.0), clock)
    h.tick()  # the frame
    h.set_key(keys.LIDAR_STAMPS, np.full(360, -math.inf))  # no fresh scan from now: dead reckoning alone
    h.set_key(keys.MOTORS, MotorCommand(70, 70))
    for _ in range(100):
        clock.t += 0.01
        h.tick()
    x, y, th = h.get(keys.POSE)
    assert x == pytest.approx(V70 * 1.0, rel=1e-6) and y == pytest.approx(0.0, abs=1e-3) and th == pytest.approx(0.0, abs=0.01)
    h.set_key(keys.MOTORS, MotorCommand(82, 108))  # a pivot to the right: treads +-13/70
    for _ in range(100):
        clock.t += 0.01
        h.tick()
    assert h.get(keys.POSE).heading == pytest.approx(-(2 * 0.5 * 13 / 70) / 0.40, rel=1e-3)
    assert h.get(keys.POSE).x == pytest.approx(V70, rel=1e-6)  # turning in place does not move it


def test_a_scan_corrects_a_drifted_estimate() -> None:
    clock = Clock()
    h = harness(table_at(0.5, 0.0, 0.0), clock)
    h.tick()
    settle(h, clock, 1.0)
    loc = h.leaf
    assert isinstance(loc, Localise)
    # The estimate has drifted: 6 cm left, 4 deg off, 0.2 m along. The scan says otherwise.
    loc.y, loc.heading, loc.x = 0.06, math.radians(4.0), 0.2
    settle(h, clock, 4.0)
    x, y, th = h.get(keys.POSE)
    assert abs(y) < 0.01 and abs(math.degrees(th)) < 0.5
    assert x == pytest.approx(0.0, abs=0.05)  # pulled back by the bed end it sees 0.5 m behind


def test_needs_a_clock() -> None:
    with pytest.raises(RuntimeError, match="clock"):
        LeafHarness(Localise(), {})


def test_pose_and_lattice_are_plain_values() -> None:
    assert Pose(1.0, 2.0, 0.5).heading == 0.5
    assert Lattice(0.9, 1.7, None, 9.5).x_hi == 9.5


def test_pitch_from_two_whole_aisles_not_from_a_bed_edge_seen_across_its_end() -> None:
    from rowpilot.behaviours.pose import aisle_pair_pitch

    # Aisles 0.9 m wide, beds 0.8 m: lines of aisle 0 at +-0.45, aisle 1 at -1.25 and -2.15.
    assert aisle_pair_pitch([-2.15, -1.25, -0.45, 0.45], 0.9) == pytest.approx(1.7)
    # plants.yaml seen from aisle 0's mouth: aisle 1's near edge is a plant's near side, 0.22 m
    # short. Bed + aisle would give 1.48 m; an aisle-pair measure refuses to guess.
    assert aisle_pair_pitch([-1.974, -0.831, -0.27, 0.677], 0.941) is None
    # Only bed, aisle, bed (a solid field seen from an aisle's mouth): no pair of aisles, no pitch.
    assert aisle_pair_pitch([-1.35, -0.55, 0.55, 1.35], 1.10) is None
    assert aisle_pair_pitch([-2.45, -1.35, -0.55, 0.55, 1.35], 1.10) == pytest.approx(1.9)  # and one more bed
    assert aisle_pair_pitch([-2.15, -1.25, -0.45, 0.45], None) is None
