"""The spinning LIDAR: timing at 115200 baud, scan distortion of a moving sensor, noise, the byte stream."""

from __future__ import annotations

import dataclasses
import math

import pytest

from rowpilot.sim.field import LidarSpec
from rowpilot.sim.lidar import LidarByteSource
from rowpilot.sim.world import World
from rowpilot.core.wire.lidar_ascii import AsciiDecoder

V_CRUISE = 0.5 * 25 / 70  # m/s under commands 70/70


def test_packet_rate_is_what_the_line_allows() -> None:
    spec = LidarSpec()
    assert spec.packet_rate == 960.0  # 115200 baud / 10 bits / 12 bytes
    assert spec.packet_rate / 360 == pytest.approx(2.667, abs=1e-3)


def test_one_packet_per_angle_in_order(wall_field) -> None:
    world = World(wall_field)
    out = []
    for _ in range(100):
        meas = world.advance(0.01, 90, 90)
        out += meas
    assert len(out) == 960  # one second
    assert [a for a, _ in out] == [k % 360 for k in range(960)]
    assert world.sample_times[-1] == pytest.approx(959 / 960)
    cw = World(dataclasses.replace(wall_field, lidar=dataclasses.replace(wall_field.lidar, rotation="cw", start_angle=10)))
    assert [a for a, _ in cw.advance(0.02, 90, 90)][:13] == [10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0, 359, 358]


def test_a_static_scan_of_the_wall(wall_field) -> None:
    world = World(wall_field)
    meas = dict(world.advance(0.375, 90, 90))  # one whole turn at rest
    assert meas[0] == 1000
    assert meas[30] == 1155  # 1 / cos 30
    assert meas[60] == 2000
    assert meas[71] == 0  # 3071.6 mm: beyond the 3 m range, no return
    assert meas[180] == 0  # nothing behind within 3 m (the plant lines end 0.5 m behind, to the sides)


def test_scan_distortion_driving_at_the_wall(wall_field) -> None:
    # Sample k is taken at k / 960 s at angle k deg, from where the robot is then:
    # the wall is 1 - v t_k ahead, so angle a reads (1 - v a/960) / cos a.
    world = World(wall_field)
    meas = world.advance(0.05, 70, 70)
    for a in (0, 10, 20, 40):
        t = a / 960
        want = round((1.0 - V_CRUISE * t) / math.cos(math.radians(a)) * 1000)
        assert meas[a] == (a, want)
    assert meas[20][1] == 1060  # a robot at rest reads 1064 here
    assert world.pose[0] == pytest.approx(1.5 + V_CRUISE * 0.05)


def test_scan_distortion_while_spinning(wall_field) -> None:
    # Spinning CCW at 1.25 rad/s in place, angle a is sampled when the robot has
    # turned 1.25 * a/960 rad further: it reads 1 / cos(a + 1.25 a/960).
    world = World(wall_field)
    meas = world.advance(0.05, 130, 60)
    for a in (0, 10, 30, 45):
        seen = math.radians(a) + 1.25 * a / 960
        assert meas[a][1] == round(1.0 / math.cos(seen) * 1000)
    assert meas[30][1] == 1182  # 1155 from a robot at rest


def test_sensor_offset(wall_field) -> None:
    f = dataclasses.replace(wall_field, lidar=dataclasses.replace(wall_field.lidar, offset=(0.2, 0.0)))
    meas = dict(World(f).advance(0.1, 90, 90))
    assert meas[0] == 800
    assert meas[45] == round(0.8 / math.cos(math.radians(45)) * 1000)


def test_noise_dropouts_and_missed_angles(wall_field) -> None:
    spec = dataclasses.replace(wall_field.lidar, noise=0.01, dropout=0.1, missed=0.05)
    world = World(dataclasses.replace(wall_field, lidar=spec), seed=3)
    meas = world.advance(37.5, 90, 90)  # 100 turns
    n = 36000
    assert 0.04 * n < n - len(meas) < 0.06 * n  # missed angles send nothing
    ahead = [d for a, d in meas if a == 0]
    zeros = sum(1 for d in ahead if d == 0)
    assert 2 <= zeros <= 25  # about 10% dropouts
    live = [d for d in ahead if d]
    mean = sum(live) / len(live)
    sd = math.sqrt(sum((d - mean) ** 2 for d in live) / len(live))
    assert abs(mean - 1000) < 4 and 6 < sd < 14  # 10 mm noise
    assert len(world.sample_times) == len(meas)


def test_the_byte_stream_splits_packets_like_the_line(wall_field) -> None:
    world = World(wall_field)
    src = LidarByteSource(wall_field.lidar, lambda: world.time)
    decoder = AsciiDecoder()
    got = []
    sizes = []
    for _ in range(50):
        src.push(world.advance(0.01, 90, 90), world.sample_times)
        data = src.read()
        sizes.append(len(data))
        got += decoder.feed(data)
    # 11 520 bytes/s: 115 or 116 bytes each 10 ms, packets split across reads
    assert set(sizes[1:]) <= {115, 116}
    assert any(n % 12 for n in sizes)
    assert [a for a, _ in got] == [k % 360 for k in range(len(got))]
    assert decoder.dropped == 0 and decoder.bytes_dropped == 0
    # after 0.5 s the line has carried exactly 0.5 * 11 520 bytes: 480 whole packets
    assert sum(sizes) == 5760 and len(got) == 480
    src.push(world.advance(0.005, 90, 90), world.sample_times)
    assert len(src.read()) == 57  # 57.6 bytes in 5 ms: the packet in flight is cut
