"""Garbage on the LIDAR line never drives the shipped mission and never clears a stale fault (issue 7).

The mission runs through the Runner with a bound clock at 50 Hz (as ``rowpilot
run``), fed per tick the bytes a line at ``baud`` carries in 20 ms: random
bytes for the RPLIDAR decoder (line noise, a sensor at the wrong baud), and
for the ASCII decoder random bytes mixed with well-formed ``A,ddd,dddd,Z``
packets at random angles (random bytes alone almost never form one). Sixty
simulated seconds a seed. What the motor sink saw must be the set-up's stop
and rest only, and ``/faults/lidar_stale`` must hold on every tick, also
after a sound scan went stale first.
"""

from __future__ import annotations

import random

import pytest

from rowpilot.core import keys
from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.app.runner import Runner
from rowpilot.trees import MISSION
from rowpilot.core.wire import lidar_ascii
from rowpilot.core.wire import rplidar as rp

RATE_HZ = 50
SETUP = [(90, 90), (95, 95)]  # MotorsOut's set-up: the stop, then the original's rest


def garbage(protocol: str, rng: random.Random, n: int) -> bytes:
    if protocol == "rplidar":
        return rng.randbytes(n)
    out = bytearray()
    while len(out) < n:  # half random bytes, half packets at random angles
        if rng.random() < 0.5:
            out += rng.randbytes(rng.randrange(1, 24))
        else:
            out += lidar_ascii.encode(rng.randrange(360), rng.randrange(10000))
    return bytes(out[:n])


def sound_scan(protocol: str, start: int, n: int) -> bytes:
    if protocol == "rplidar":
        return b"".join(rp.encode_sample((360 - k % 360) % 360, 1200, start=k % 360 == 0) for k in range(start, start + n))
    return b"".join(lidar_ascii.encode(k % 360, 1200) for k in range(start, start + n))


def run_garbage(protocol: str, baud: int, seed: int, seconds: float = 60.0, sound_first: float = 0.0) -> tuple[list, int, int]:
    """(what the motors saw after the sound part, ticks not stale during the garbage, measurements decoded)."""
    rng = random.Random(seed)
    now = [0.0]
    src, sink = BufferSource(protocol), RecordingSink()
    runner = Runner(MISSION, {"lidar": src, "flags": StaticFlags(), "motors": sink, "clock": lambda: now[0]})
    per_tick = baud // 10 // RATE_HZ
    k = 0
    ticks = int(sound_first * RATE_HZ)
    for i in range(ticks):  # a sound scan first (960 samples/s), then half a second of silence
        now[0] = i / RATE_HZ
        src.push(sound_scan(protocol, k, 19))
        k += 19
        runner.tick()
    if sound_first:
        assert not runner.get(keys.LIDAR_STALE) and sink.writes[-1] != (90, 90)  # it drove
        for i in range(ticks, ticks + RATE_HZ // 2 + 5):
            now[0] = i / RATE_HZ
            runner.tick()
        assert runner.get(keys.LIDAR_STALE)
        ticks += RATE_HZ // 2 + 5
    seen = len(sink.writes) if sound_first else 0  # the set-up commands are part of a run from the start
    fresh = 0
    for i in range(ticks, ticks + int(seconds * RATE_HZ)):
        now[0] = i / RATE_HZ
        src.push(garbage(protocol, rng, per_tick))
        runner.tick()
        fresh += not runner.get(keys.LIDAR_STALE)
    return sink.writes[seen:], fresh, runner.get(keys.LIDAR_ACCEPTED)


@pytest.mark.parametrize("protocol, baud", [("rplidar", 115200), ("ascii", 115200)])
def test_a_minute_of_garbage_never_drives(protocol, baud):
    for seed in range(1):  # 8 seeds at five bauds in the slow test below
        writes, fresh, decoded = run_garbage(protocol, baud, seed)
        assert decoded > 1000  # the decoder did accept garbage: the proof is what stopped it
        assert writes == SETUP and fresh == 0


def test_garbage_after_a_stale_spell_never_clears_the_fault():
    for protocol in ("rplidar", "ascii"):
        writes, fresh, _ = run_garbage(protocol, 256000, seed=5, seconds=30.0, sound_first=2.0)
        assert fresh == 0 and not [w for w in writes if w != (90, 90)]


@pytest.mark.slow
@pytest.mark.parametrize("protocol, baud", [("rplidar", 9600), ("rplidar", 115200), ("rplidar", 256000), ("ascii", 115200), ("ascii", 256000)])
def test_a_minute_of_garbage_at_any_baud_on_8_seeds_never_drives(protocol, baud):
    # 8 seeds (24,000 ticks of garbage a baud), not 20: the 20 took 75 s of the slow set's CPU (the suite's budget).
    for seed in range(8):
        writes, fresh, _ = run_garbage(protocol, baud, 100 + seed)
        assert writes == SETUP and fresh == 0, f"seed {100 + seed}"
