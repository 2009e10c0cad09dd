"""LidarIn: packets into the table, the table into feeler readings, staleness."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rowpilot.behaviours import keys
from rowpilot.behaviours.io import BufferSource
from rowpilot.behaviours.lidar import LidarIn
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.wire.lidar_ascii import encode


def harness(clock=None, **params) -> tuple[LeafHarness, BufferSource]:
    src = BufferSource()
    bindings = {"lidar": src} if clock is None else {"lidar": src, "clock": clock}
    return LeafHarness(LidarIn(**params), bindings=bindings), src


def test_packets_fill_the_table_and_readings_average_five_angles() -> None:
    h, src = harness()
    src.push(b"".join(encode(a, 1000 + a) for a in (358, 359, 0, 1, 2)))
    assert h.tick() == Status.SUCCESS
    table = h.get(keys.LIDAR_TABLE)
    assert table[359] == 1359 and table[2] == 1002
    # front = mean of 358, 359, 0, 1 (angle-1 quirk: copy of angle 0), 2, truncated
    assert h.get(keys.READINGS)[4] == (1358 + 1359 + 1000 + 1000 + 1002) // 5
    assert h.written[keys.READINGS] == h.get(keys.READINGS)
    assert h.get(keys.LIDAR_ACCEPTED) == 5


def test_no_return_and_beyond_range_store_max_range() -> None:
    h, src = harness()
    src.push(encode(90, 0) + encode(91, 4500) + encode(92, 2999))
    h.tick()
    assert list(h.get(keys.LIDAR_TABLE)[90:93]) == [3000, 3000, 2999]


def test_angle_one_quirk_is_a_parameter() -> None:
    h, src = harness()
    src.push(encode(0, 500) + encode(1, 700))
    h.tick()
    assert h.get(keys.LIDAR_TABLE)[1] == 500
    h, src = harness(angle1_quirk=False)
    src.push(encode(0, 500) + encode(1, 700))
    h.tick()
    assert h.get(keys.LIDAR_TABLE)[1] == 700


def test_the_table_is_never_wiped() -> None:
    h, src = harness()
    src.push(encode(270, 800))
    h.tick()
    h.tick()  # no bytes this tick
    assert h.get(keys.LIDAR_TABLE)[270] == 800


def test_garbage_is_counted_not_raised() -> None:
    h, src = harness()
    src.push(b"\x00\xffA,1x,garbageZ" + encode(10, 100))
    assert h.tick() == Status.SUCCESS
    assert h.get(keys.LIDAR_DROPPED) == 1
    assert h.get(keys.LIDAR_BYTES_DROPPED) > 0
    assert h.get(keys.LIDAR_TABLE)[10] == 100


def test_stale_without_packets_until_a_fresh_turn() -> None:
    now = [0.0]
    h, src = harness(clock=lambda: now[0], stale_after=0.5, turn_coverage=1.0)
    h.tick()
    assert h.get(keys.LIDAR_STALE) is True  # no data yet at start-up
    src.push(b"".join(encode(a, 1500) for a in range(360)))
    now[0] = 0.1
    h.tick()
    assert h.get(keys.LIDAR_STALE) is False
    now[0] = 0.7  # 0.6 s of silence
    h.tick()
    assert h.get(keys.LIDAR_STALE) is True
    src.push(b"".join(encode(a, 1500) for a in range(180)))
    now[0] = 0.75
    h.tick()
    assert h.get(keys.LIDAR_STALE) is True  # half a turn is not enough
    src.push(b"".join(encode(a, 1500) for a in range(180, 360)))
    now[0] = 0.8
    h.tick()
    assert h.get(keys.LIDAR_STALE) is False


def test_never_stale_without_a_clock() -> None:
    h, _ = harness()
    for _ in range(3):
        h.tick()
    assert h.get(keys.LIDAR_STALE) is False


def test_missing_source_binding_is_a_clear_error() -> None:
    with pytest.raises(RuntimeError, match="no LIDAR byte source bound as 'lidar'"):
        LeafHarness(LidarIn(), bindings={})


def test_bad_feeler_angles_are_rejected() -> None:
    with pytest.raises(ValueError, match="nine angles"):
        LidarIn(feeler_angles=[0, 1])


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 359), st.integers(0, 9999)), min_size=1, max_size=60),
    st.lists(st.integers(0, 800), max_size=10),
)
def test_any_chunking_gives_the_same_table(packets: list[tuple[int, int]], cuts: list[int]) -> None:
    stream = b"".join(encode(a, d) for a, d in packets)
    tables = []
    for chunking in ([], cuts):
        h, src = harness()
        edges = sorted({c % (len(stream) + 1) for c in chunking} | {0, len(stream)})
        for a, b in zip(edges, edges[1:]):
            src.push(stream[a:b])
            h.tick()
        tables.append(np.array(h.get(keys.LIDAR_TABLE)))
    assert np.array_equal(tables[0], tables[1])
    assert tables[0].shape == (360,)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.binary(max_size=80), max_size=8))
def test_arbitrary_bytes_keep_the_table_in_range(chunks: list[bytes]) -> None:
    h, src = harness()
    for chunk in chunks:
        src.push(chunk)
        assert h.tick() == Status.SUCCESS
    table = h.get(keys.LIDAR_TABLE)
    assert table.shape == (360,) and table.min() >= 0 and table.max() <= 3000
