"""The shipped mission against an independent transcription of the spec, on random inputs.

The conformance captures never leave GoHome's INROW state; these runs drive
every module and state (TURNTOHOME, OUTOFROW, the counter's wrap at 1000)
and switch modules mid-state.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rowpilot.core import keys
from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.app.runner import Runner
from rowpilot.trees import MISSION
from rowpilot.core.wire.lidar_ascii import encode

from tests.support.reference_robot import ReferenceRobot

SIDE_FRONT = (*range(33, 38), *range(323, 328))


def scan_chunk(rng_values: list[int], angles: range | tuple[int, ...]) -> bytes:
    return b"".join(encode(a, v) for a, v in zip(angles, rng_values))


def run_both(ticks: list[tuple[bytes, frozenset[str]]]) -> None:
    src, flags = BufferSource(), StaticFlags()
    runner = Runner(MISSION, {"lidar": src, "flags": flags, "motors": RecordingSink()})
    ref = ReferenceRobot()
    for n, (lidar, f) in enumerate(ticks):
        src.push(lidar)
        flags.current = f
        runner.tick()
        want = ref.tick(lidar, set(f))
        got = runner.trace()
        for k in ("module", "direction", "next_turn", "rows_picked", "readings", "state"):
            assert got[k] == want[k], f"tick {n}: {k}"
        assert (got["goals"]["turning"], got["goals"]["forward"]) == pytest.approx(want["goals"], abs=1e-9)
        assert (got["motors"]["left"], got["motors"]["right"]) == want["motors"], f"tick {n}: motors"
        assert runner.get(keys.GO_HOME_COUNTER) == want["counter"], f"tick {n}: counter"


flag_sets = st.sampled_from([frozenset(), frozenset(), frozenset({"goHomeRequest"}), frozenset({"basketFull"}),
                             frozenset({"armBusy"}), frozenset({"batteryLow", "armBusy"})])
# Side-front distances chosen around the thresholds that matter: 1000, 2000, 2500.
side_values = st.sampled_from([0, 500, 1200, 1999, 2000, 2001, 2400, 2600, 3000])


@st.composite
def ticks(draw) -> list[tuple[bytes, frozenset[str]]]:
    out = []
    for _ in range(draw(st.integers(5, 60))):
        left = draw(side_values)
        right = draw(side_values)
        other = draw(st.lists(st.tuples(st.integers(0, 359), st.integers(0, 4000)), max_size=4))
        data = scan_chunk([left] * 5, range(33, 38)) + scan_chunk([right] * 5, range(323, 328))
        data += b"".join(encode(a, d) for a, d in other)
        repeat = draw(st.integers(1, 8))
        f = draw(flag_sets)
        out += [(data, f)] * repeat
    return out


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(ticks())
def test_mission_agrees_with_the_spec_on_random_runs(t: list[tuple[bytes, frozenset[str]]]) -> None:
    run_both(t)


def test_go_home_reaches_out_of_row_and_wraps_its_counter() -> None:
    in_row = scan_chunk([1500] * 5, range(33, 38)) + scan_chunk([1500] * 5, range(323, 328))
    out_of_row = scan_chunk([3000] * 5, range(33, 38)) + scan_chunk([3000] * 5, range(323, 328))
    ticks_: list[tuple[bytes, frozenset[str]]] = [(in_row, frozenset())] * 3
    ticks_ += [(out_of_row, frozenset())] * 3  # Picking: row end, TURNING right
    ticks_ += [(in_row, frozenset())] * 2  # back in a row: next turn flips to left, one row
    ticks_ += [(out_of_row, frozenset({"goHomeRequest"}))] * 2  # next (-1) != initial (+1): TURNTOHOME
    ticks_ += [(in_row, frozenset({"goHomeRequest"}))] * 2  # side-front 1500 in (1000, 2500): OUTOFROW
    ticks_ += [(b"", frozenset({"goHomeRequest"}))] * 1001  # the counter passes 900 and wraps at 1000
    run_both(ticks_)
    # Independently of the model: the mission really went through those states.
    src, flags = BufferSource(), StaticFlags()
    runner = Runner(MISSION, {"lidar": src, "flags": flags, "motors": RecordingSink()})
    states = []
    for lidar, f in ticks_:
        src.push(lidar)
        flags.current = f
        runner.tick()
        states.append((runner.get(keys.GO_HOME_STATE), runner.get(keys.GO_HOME_COUNTER), runner.get(keys.DIRECTION)))
    assert ("TURNTOHOME", 0, 1) in states
    assert ("OUTOFROW", 901, -1) in states and ("OUTOFROW", 900, 0) in states
    assert states[-1][0] == "OUTOFROW" and states[-1][1] < 5
