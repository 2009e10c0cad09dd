"""A LIDAR stream is believed only once it is proven to be a scan (rowpilot.core.wire.scan_proof)."""

from __future__ import annotations

import random

from hypothesis import example, given, settings
from hypothesis import strategies as hs

from rowpilot.core.wire import lidar_ascii
from rowpilot.core.wire import rplidar as rp
from rowpilot.core.wire.lidar_ascii import AsciiDecoder
from rowpilot.core.wire.scan_proof import ASCII_LIMITS, RPLIDAR_LIMITS, ScanProof
from tests.support.state import state


def ascii_stream(angles) -> bytes:
    return b"".join(lidar_ascii.encode(a % 360, 1000) for a in angles)


def rplidar_stream(angles_cw, starts=None) -> bytes:
    """Samples at these clockwise angles; by default a start flag wherever the angle wraps."""
    out, prev = [], None
    for i, a in enumerate(angles_cw):
        a %= 360
        start = (prev is not None and a < prev) if starts is None else i in starts
        out.append(rp.encode_sample(a, 1000, start=start))
        prev = a
    return b"".join(out)


def feed_ticks(decoder, stream: bytes, per_tick: int, period: float = 0.02, t0: float = 0.0):
    """Feed ``stream`` in ``per_tick``-byte chunks at ``period`` s; all believed (angle, time) pairs."""
    believed = []
    for k, i in enumerate(range(0, len(stream), per_tick)):
        believed += decoder.feed_proven(stream[i:i + per_tick], t0 + k * period)[1]
    return believed


# -- ASCII --------------------------------------------------------------------------

def test_an_ascii_turn_is_believed_once_it_comes_round_with_the_times_its_packets_came() -> None:
    d = AsciiDecoder()
    _, believed = d.feed_proven(ascii_stream(range(0, 200)), 1.0)
    assert believed == []
    _, believed = d.feed_proven(ascii_stream(range(200, 361)), 1.1)
    assert len(believed) == 361 and believed[0] == (0, 1.0) and believed[-1] == (0, 1.1)
    _, believed = d.feed_proven(ascii_stream(range(361, 365)), 1.2)
    assert believed == [(1, 1.2), (2, 1.2), (3, 1.2), (4, 1.2)]  # then each packet as it comes
    assert d.proof.turns == 1 and d.proof.locked


def test_clockwise_turns_and_a_few_missed_angles_are_a_scan() -> None:
    d = AsciiDecoder()
    angles = [a for a in range(720, -1, -1) if a % 97 not in (0, 1, 2, 3)]  # clockwise, runs of 4 missed angles
    believed = feed_ticks(d, ascii_stream(angles), 12 * 20)
    assert d.proof.turns == 1 and d.proof.breaks == 0 and len(believed) > 600


def test_a_gap_of_six_degrees_breaks_the_belief() -> None:
    d = AsciiDecoder()
    d.feed_proven(ascii_stream(range(0, 400)), 1.0)
    assert d.proof.locked
    _, believed = d.feed_proven(ascii_stream([406, 407]), 1.02)
    assert believed == [] and not d.proof.locked and d.proof.breaks == 1


def test_a_stuck_angle_a_repeated_packet_and_a_half_turn_are_never_a_scan() -> None:
    for angles in ([90] * 2000, [a % 180 for a in range(2000)], [0, 1, 2, 1, 0] * 400):
        d = AsciiDecoder()
        assert feed_ticks(d, ascii_stream(angles), 240) == []
        assert d.proof.turns == 0


def test_a_believed_stream_whose_angle_sticks_is_no_longer_believed_after_two_repeats() -> None:
    d = AsciiDecoder()
    d.feed_proven(ascii_stream(range(0, 400)), 1.0)
    _, believed = d.feed_proven(ascii_stream([40] * 10), 1.02)
    assert believed == [(40, 1.02), (40, 1.02), (40, 1.02)] and not d.proof.locked


def test_a_turn_slower_than_one_second_is_not_a_scan() -> None:
    d = AsciiDecoder()
    assert feed_ticks(d, ascii_stream(range(0, 1000)), 12 * 4) == []  # 4 packets per 20 ms tick: 1.8 s a turn
    d = AsciiDecoder()
    assert len(feed_ticks(d, ascii_stream(range(0, 1000)), 12 * 8)) > 600  # 0.9 s a turn


@settings(max_examples=60, deadline=None)
@given(hs.lists(hs.tuples(hs.integers(0, 359), hs.integers(0, 9999)), min_size=1, max_size=1500), hs.binary(max_size=200))
def test_packets_at_random_angles_are_never_believed(packets, noise) -> None:
    stream = b"".join(lidar_ascii.encode(a, dist) for a, dist in packets)
    d = AsciiDecoder()
    # A random walk could pass for a scan only by walking round in steps of 0..5 degrees.
    walks = any(0 <= (b[0] - a[0]) % 360 <= 5 for a, b in zip(packets, packets[1:]))
    believed = feed_ticks(d, noise + stream, 240)
    assert believed == [] or walks


def test_the_proof_does_not_change_what_is_decoded() -> None:
    rng = random.Random(3)
    stream = bytes(rng.randrange(256) for _ in range(500)) + ascii_stream(range(0, 800))
    a, b = AsciiDecoder(), AsciiDecoder()
    plain = [m for i in range(0, len(stream), 64) for m in a.feed(stream[i:i + 64])]
    proven = [m for i in range(0, len(stream), 64) for m in b.feed_proven(stream[i:i + 64], i / 1000)[0]]
    assert plain == proven and (a.accepted, a.dropped, a.bytes_dropped) == (b.accepted, b.dropped, b.bytes_dropped)


# -- RPLIDAR ------------------------------------------------------------------------

def test_an_rplidar_turn_is_proven_between_two_start_flags() -> None:
    d = rp.ScanDecoder()
    angles = [i * 0.9 for i in range(50, 1300)]  # 400 samples a turn; the first start flag at 360
    believed = feed_ticks(d, rplidar_stream(angles), 5 * 80)
    assert d.proof.turns >= 2 and d.proof.breaks == 0
    # Nothing before the first start flag, everything from it on (angles mirrored to counter-clockwise).
    assert len(believed) == len(angles) - (400 - 50)
    assert believed[0][0] == 0


def test_a_start_flag_mid_turn_or_none_at_the_wrap_is_no_scan() -> None:
    angles = [i * 0.9 for i in range(0, 2000)]
    wraps = {i for i in range(1, 2000) if angles[i] % 360 < angles[i - 1] % 360}
    for starts in (wraps | {i + 200 for i in wraps}, {min(wraps)}, set(range(0, 2000, 300))):
        d = rp.ScanDecoder()
        believed = feed_ticks(d, rplidar_stream(angles, starts), 5 * 80)
        assert believed == [], starts
    d = rp.ScanDecoder()
    assert feed_ticks(d, rplidar_stream(angles, wraps), 5 * 80)  # the right flags: believed


def test_an_rplidar_stuck_or_half_turn_is_no_scan() -> None:
    for angles in ([123.4] * 3000, [(i * 0.9) % 180 for i in range(3000)]):
        d = rp.ScanDecoder()
        assert feed_ticks(d, rplidar_stream(angles), 5 * 80) == []


def test_limits_are_plausible_for_the_sensors_they_describe() -> None:
    # ASCII at 115200 baud: 960 packets/s, 360 a turn, 0.375 s; RPLIDAR A1 2 k/s at 5.5 turns/s, A2 8 k/s at 15.
    assert ASCII_LIMITS.min_samples <= 360 <= ASCII_LIMITS.max_samples and ASCII_LIMITS.max_turn_s > 0.375
    for per_s, hz in ((2000, 5.5), (8000, 15), (8000, 5)):
        assert RPLIDAR_LIMITS.min_samples <= per_s / hz <= RPLIDAR_LIMITS.max_samples
        assert 360 * hz / per_s <= RPLIDAR_LIMITS.max_step
    assert ScanProof(ASCII_LIMITS).locked is False


def test_the_inline_steady_state_decides_exactly_as_sample_by_sample() -> None:
    locked_runs: list[bool] = []  # whether a generated stream was ever believed: else the test tests little

    # The explicit clean streams (four turns, no trouble) make sure a believed stream is compared on every run:
    # generated examples start small and can all miss it (a guard like this one failed so in CI elsewhere).
    @settings(max_examples=80, deadline=None)
    @given(hs.integers(0, 1500), hs.sampled_from([1.0, 0.9, 2.0]),
           hs.lists(hs.tuples(hs.integers(0, 1499), hs.sampled_from([0.0, 0.5, 3.0, 9.0, -0.5, 30.0, 181.0]),
                              hs.booleans()), max_size=12),
           hs.sampled_from([ASCII_LIMITS, RPLIDAR_LIMITS]), hs.integers(1, 60))
    @example(1500, 1.0, [], ASCII_LIMITS, 10)
    @example(1500, 2.0, [(700, 30.0, True)], RPLIDAR_LIMITS, 25)
    def same(n, base, perturb, limits, per_tick) -> None:
        steps = [(base, False)] * n
        for at, step, stray in perturb:
            if at < n:
                steps[at] = (step, stray)
        angle, samples = 0.0, []
        for step, stray in steps:
            new = (angle + step) % 360.0
            wrapped = 0 < step < 100 and new < angle  # where a sensor sets its start flag
            samples.append((new, limits.start_flags and (wrapped or (stray and step > 100)), int(new)))
            angle = new
        one, batch = ScanProof(limits), ScanProof(limits)
        a: list = []
        b: list = []
        for k in range(0, len(samples), per_tick):
            now = k * 0.001
            for s in samples[k:k + per_tick]:
                one.sample(s[0], s[1], s[2], now, a)
            batch.feed(samples[k:k + per_tick], now, b)
            assert state(one) == state(batch)  # the whole proof state, not only what it believed so far
        assert a == b and (one.turns, one.breaks, one.locked) == (batch.turns, batch.breaks, batch.locked)
        locked_runs.append(one.turns > 0)

    same()
    assert any(locked_runs), "no generated stream was ever believed"
