"""Increment, on its default key and remapped."""

from __future__ import annotations

from rowpilot.core import keys
from rowpilot.behaviours.counters import Increment
from rowpilot.behaviours.testing import LeafHarness


def test_counts_rows_by_default() -> None:
    h = LeafHarness(Increment(), {keys.ROWS_PICKED: 4})
    h.tick()
    h.tick()
    assert h.get(keys.ROWS_PICKED) == 6


def test_remapped_counter() -> None:
    h = LeafHarness(Increment(by=3), {keys.GO_HOME_COUNTER: 10, keys.ROWS_PICKED: 0}, remap={"counter": keys.GO_HOME_COUNTER})
    h.tick()
    assert (h.get(keys.GO_HOME_COUNTER), h.get(keys.ROWS_PICKED)) == (13, 0)
