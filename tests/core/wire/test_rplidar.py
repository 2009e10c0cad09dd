"""The RPLIDAR wire format: requests, descriptors, samples, and the resynchronising decoder."""

from __future__ import annotations

import random

import pytest
from hypothesis import given
from hypothesis import strategies as hs

from rowpilot.core.wire import lidar_decoder
from rowpilot.core.wire import rplidar as rp


def test_requests_without_and_with_payload():
    assert rp.request(rp.STOP) == b"\xa5\x25"
    assert rp.request(rp.SCAN) == b"\xa5\x20"
    # Motor PWM 660 (A2): A5 F0 02 94 02, checksum = XOR of all five.
    assert rp.request(0xF0, b"\x94\x02") == b"\xa5\xf0\x02\x94\x02" + bytes((0xA5 ^ 0xF0 ^ 0x02 ^ 0x94 ^ 0x02,))


def test_descriptors_match_the_protocol_document():
    assert rp.SCAN_DESCRIPTOR.encode() == bytes.fromhex("a55a0500004081")
    assert rp.INFO_DESCRIPTOR.encode() == bytes.fromhex("a55a1400000004")
    assert rp.HEALTH_DESCRIPTOR.encode() == bytes.fromhex("a55a0300000006")
    assert rp.parse_descriptor(bytes.fromhex("a55a0500004081")) == rp.SCAN_DESCRIPTOR
    with pytest.raises(rp.ProtocolError):
        rp.parse_descriptor(bytes.fromhex("a55b0500004081"))
    with pytest.raises(rp.ProtocolError):
        rp.parse_descriptor(b"\xa5\x5a")


def test_info_and_health_round_trip():
    info = rp.Info(0x18, (1, 29), 7, b"0123456789abcdef")
    assert rp.Info.parse(info.encode()) == info
    assert "firmware 1.29" in str(info)
    health = rp.Health(1, 0x8003)
    assert rp.Health.parse(health.encode()) == health
    assert str(health).startswith("warning")


def test_sample_layout_bit_by_bit():
    # 90.0 deg clockwise = angle_q6 5760 = 0x1680; distance 1000 mm = q2 4000 = 0x0FA0; quality 15, start.
    s = rp.encode_sample(90.0, 1000, quality=15, start=True)
    assert s == bytes((15 << 2 | 0b01, (0x1680 & 0x7F) << 1 | 1, 0x1680 >> 7, 0xA0, 0x0F))
    d = rp.ScanDecoder()
    assert d.feed(s + rp.encode_sample(91.0, 1000)) == [(270, 1000), (269, 1000)]  # clockwise -> counter-clockwise
    assert d.starts == 1


def test_no_return_is_distance_zero_whether_quality_or_distance_is_zero():
    d = rp.ScanDecoder()
    out = d.feed(rp.encode_sample(10, 1234, quality=0) + rp.encode_sample(11, 0) + rp.encode_sample(12, 800))
    assert out == [(350, 0), (349, 0), (348, 800)]


def test_angles_round_to_the_nearest_degree_and_wrap():
    d = rp.ScanDecoder()
    out = d.feed(rp.encode_sample(359.6, 500) + rp.encode_sample(0.4, 500) + rp.encode_sample(180.5, 500))
    assert [a for a, _ in out] == [0, 0, 179]


def _scan(n: int, seed: int = 1) -> tuple[bytes, list[tuple[int, int]]]:
    rng = random.Random(seed)
    samples, expect = [], []
    for i in range(n):
        cw, mm = i % 360, rng.randrange(150, 6000)
        samples.append(rp.encode_sample(cw, mm))
        expect.append(((360 - cw) % 360, mm))
    return b"".join(samples), expect


@given(hs.lists(hs.integers(1, 17), min_size=1, max_size=80))
def test_any_chunking_gives_the_same_samples(cuts):
    data, expect = _scan(60)
    d = rp.ScanDecoder()
    out, i = [], 0
    for c in cuts:
        out += d.feed(data[i : i + c])
        i += c
    out += d.feed(data[i:])
    assert out == expect
    assert d.accepted == 60 and d.bytes_dropped == 0


def test_garbage_is_dropped_and_counted_and_sync_recovers():
    data, expect = _scan(40)
    # A stray byte after sample 10 shifts every later sample; the decoder must slide back into step.
    noisy = data[:50] + b"\x00" + data[50:]
    d = rp.ScanDecoder()
    out = d.feed(noisy)
    assert out[:10] == expect[:10]
    assert out[-25:] == expect[-25:]  # back in sync well before the end
    assert d.dropped >= 1 and d.bytes_dropped >= 1
    assert len(out) >= 35


def test_random_noise_yields_few_false_samples():
    rng = random.Random(7)
    d = rp.ScanDecoder()
    out = d.feed(bytes(rng.randrange(256) for _ in range(5000)))
    # Locking needs two valid samples in a row with nearby angles, so false locks are rare.
    assert len(out) < 100
    assert d.bytes_dropped > 3000


def test_lidar_decoder_picks_this_decoder():
    assert isinstance(lidar_decoder("rplidar"), rp.ScanDecoder)
