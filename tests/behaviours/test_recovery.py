"""Stuck and TickedFor: the recovery's clocks, as leaves."""

from __future__ import annotations

from rowpilot.behaviours.recovery import Stuck, TickedFor
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core import keys


def test_stuck_succeeds_after_its_wait_and_writes_how_long() -> None:
    now = [0.0]
    h = LeafHarness(Stuck(after=5.0), {keys.OBSTACLE_BLOCKED: True, keys.OBSTACLE_AHEAD: 0.1, keys.HELP: None},
                    bindings={"clock": lambda: now[0]})
    assert h.tick() == Status.FAILURE and h.get(keys.STUCK_S) == 0.0
    now[0] = 4.9
    assert h.tick() == Status.FAILURE and h.get(keys.STUCK_S) == 4.9
    now[0] = 5.0
    assert h.tick() == Status.SUCCESS


def test_ticked_for_counts_ticks_in_a_row_and_starts_again_after_a_gap() -> None:
    now = [0.0]
    h = LeafHarness(TickedFor(seconds=1.0, max_gap=0.2), {}, bindings={"clock": lambda: now[0]})
    results = []
    for _ in range(11):
        results.append(h.tick())
        now[0] = round(now[0] + 0.1, 6)
    assert results[:10] == [Status.FAILURE] * 10 and results[10] == Status.SUCCESS
    now[0] += 0.5  # another branch ran meanwhile
    assert h.tick() == Status.FAILURE
