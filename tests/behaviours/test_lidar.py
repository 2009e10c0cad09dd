"""LidarIn: packets into the table, the table into feeler readings, staleness."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from rowpilot.core import keys
from rowpilot.core.io import BufferSource
from rowpilot.behaviours.lidar import LidarIn
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core.values import FEELER_ANGLES
from rowpilot.core.wire.lidar_ascii import encode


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
    assert h.get(keys.LIDAR_STALE) is True  # 359 degrees: the turn is not proven until it comes round
    src.push(encode(0, 1500))
    now[0] = 0.12
    h.tick()
    assert h.get(keys.LIDAR_STALE) is False  # proven: the whole turn is believed, with the times it came
    assert h.get(keys.LIDAR_STAMPS)[359] == 0.1
    now[0] = 0.7  # 0.6 s of silence
    h.tick()
    assert h.get(keys.LIDAR_STALE) is True
    src.push(b"".join(encode(a, 1500) for a in range(1, 181)))
    now[0] = 0.75
    h.tick()
    assert h.get(keys.LIDAR_STALE) is True  # half a turn is not enough
    src.push(b"".join(encode(a, 1500) for a in range(181, 360)) + encode(0, 1500) + encode(1, 1500))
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


# -- Freshness per angle (core/freshness.py) ---------------------------------

PERIOD = 0.02  # 50 Hz ticks, as `rowpilot run`
RATE = 960  # packets/s at 115200 baud: 19.2 a tick


class Scan:
    """A LidarIn under test fed ``angle(k)`` for packet k at RATE; the clock steps PERIOD a tick."""

    def __init__(self, **params) -> None:
        self.now = 0.0
        self.h, self.src = harness(clock=lambda: self.now, **params)
        self.k = 0

    def run(self, seconds: float, angle=lambda k: k % 360, tick_late: bool = False) -> list[tuple[float, bool]]:
        """Tick for ``seconds``; (time, stale) after each tick."""
        out = []
        for _ in range(int(round(seconds / PERIOD))):
            self.now = round(self.now + PERIOD, 9)
            due = int(self.now * RATE)
            packets = [angle(k) for k in range(self.k, due)]
            self.k = due
            self.src.push(b"".join(encode(a % 360, 1500) for a in packets if a is not None))
            self.h.set_key(keys.TICK_LATE, tick_late)
            tick_late = False  # a stall is one late tick
            self.h.tick()
            out.append((self.now, self.h.get(keys.LIDAR_STALE)))
        return out


def first_stale(log: list[tuple[float, bool]]) -> float:
    return next(t for t, stale in log if stale)


def test_a_clean_scan_is_fresh_after_one_turn_and_stays_fresh() -> None:
    s = Scan()
    log = s.run(5.0)
    fresh_at = next(t for t, stale in log if not stale)
    assert fresh_at <= 0.4  # one turn (0.375 s), proven when it comes round
    assert all(not stale for t, stale in log if t >= fresh_at)


def test_one_missed_angle_in_every_window_does_not_stop_the_robot() -> None:
    s = Scan()
    missed = {130, 90, 35, 12, 0, 348, 325, 270, 230}  # the centre of every feeler window, every turn
    log = s.run(5.0, lambda k: None if k % 360 in missed else k % 360)
    assert not log[-1][1] and sum(stale for t, stale in log if t > 0.5) == 0


@pytest.mark.parametrize("bad", [
    lambda k: 90,  # a stuck encoder: valid packets, all one angle
    lambda k: k % 180,  # half the turn, 0..179
    lambda k: 325,  # one repeated packet (a feeler angle)
    lambda k: k % 360 if k % 360 < 300 else None,  # a sector missing (the right side)
])
def test_stuck_half_and_repeated_scans_stop_within_half_a_second_and_never_resume(bad) -> None:
    s = Scan()
    assert not s.run(1.0)[-1][1]
    bad_from = s.now
    offset = s.k
    log = s.run(3.0, lambda k: bad(k - offset))
    assert first_stale(log) - bad_from <= 0.5 + PERIOD
    assert all(stale for t, stale in log if t >= first_stale(log))  # no fresh full turn ever comes


def test_a_stall_voids_every_stamp_and_driving_waits_for_a_fresh_turn_after_it() -> None:
    s = Scan()
    assert not s.run(1.0)[-1][1]
    log = s.run(0.02, tick_late=True)  # the tick after SIGCONT reads bytes that piled up
    assert log[-1][1] is True
    assert np.isneginf(s.h.get(keys.LIDAR_STAMPS)).all()
    stalled_at = s.now
    log = s.run(1.0)
    resumed = next(t for t, stale in log if not stale)
    assert resumed - stalled_at >= 0.9 * 0.375 - PERIOD  # a fresh turn read after the stall, not before
    assert resumed - stalled_at <= 0.4 + 2 * PERIOD


def test_a_stale_window_another_leaf_registered_stops_the_robot_too() -> None:
    from rowpilot.core.freshness import window

    gap = lambda k: None if k % 360 in (159, 160, 161) else k % 360  # the feelers never look at 160
    s = Scan()
    assert not s.run(2.0, gap)[-1][1]  # three missed angles: still a scan, every feeler fresh
    s = Scan()
    s.h.set_key(keys.LIDAR_WINDOWS, (window(160, 2),))
    log = s.run(2.0, gap)
    assert all(stale for _, stale in log)
    # A window registered later (a hot-reloaded tree) is judged from the next tick on.
    s = Scan()
    assert not s.run(1.0, gap)[-1][1]
    s.h.set_key(keys.LIDAR_WINDOWS, (window(160, 2),))
    assert s.run(0.02, gap)[-1][1]
    assert "160" in s.h.leaf.feedback_message or "158" in s.h.leaf.feedback_message


def test_random_packets_never_clear_a_stale_lidar() -> None:
    import random

    rng = random.Random(7)
    s = Scan()
    log = s.run(10.0, lambda k: rng.randrange(360))
    assert all(stale for _, stale in log)
    assert np.isneginf(s.h.get(keys.LIDAR_STAMPS)).all()  # nothing was believed


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.lists(st.tuples(st.sampled_from([0, 1, 2, 3, 43, 45, 47, 88, 90, 180, 270, 314, 357, 358, 359]),
                                st.sampled_from([0, 700, 1200, 1201, 2999, 3000, 3001, 9999])), max_size=8), max_size=30),
    st.booleans(), st.sampled_from([1, 2, 4]),
)
# Angle 1's packet repeats the value the quirk copied there, and the quirk copies a new angle 0.
@example([[(0, 700), (1, 1200)], [(0, 1200)], [(1, 700)]], True, 2)
def test_readings_kept_per_window_equal_the_whole_table_averaged_every_tick(ticks, quirk: bool, spread: int) -> None:
    # LidarIn computes a reading again only when a packet changed an angle of its window.
    h, src = harness(angle1_quirk=quirk, spread=spread)
    windows = [[(a + d) % 360 for d in range(-spread, spread + 1)] for a in FEELER_ANGLES]
    for packets in ticks:
        src.push(b"".join(encode(a, d) for a, d in packets))
        h.tick()
        table = h.get(keys.LIDAR_TABLE)
        assert h.get(keys.READINGS) == tuple(int(sum(int(table[i]) for i in w)) // len(w) for w in windows)
