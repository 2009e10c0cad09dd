"""What every leaf shares (behaviours/base.py): the bound clock and reading a port that may be unwritten."""

from __future__ import annotations

import pytest

from rowpilot.behaviours.base import Leaf
from rowpilot.behaviours.headland import PhaseTimer
from rowpilot.behaviours.homing import FollowRoute
from rowpilot.behaviours.pose import Localise
from rowpilot.behaviours.recovery import Stuck, TickedFor
from rowpilot.behaviours.scan import ScanPoints
from rowpilot.behaviours.testing import LeafHarness
from rowpilot.behaviours.turning import LastAisle, TrackHeadland
from rowpilot.behaviours.watch import NoProgress, RowsUnseen
from rowpilot.core import keys
from rowpilot.engine.bound import bound_view

TIMED = [PhaseTimer, FollowRoute, Localise, Stuck, TickedFor, ScanPoints, LastAisle, TrackHeadland, NoProgress, RowsUnseen]


@pytest.mark.parametrize("kind", TIMED, ids=lambda kind: kind.__name__)
def test_a_leaf_that_measures_time_refuses_to_set_up_without_a_bound_clock(kind: type[Leaf]) -> None:
    leaf = kind(name="Mine")
    leaf.wire()
    with pytest.raises(RuntimeError, match=rf"^Mine: {kind.__name__} needs a clock bound as 'clock' "):
        leaf.setup()


@pytest.mark.parametrize("kind", TIMED, ids=lambda kind: kind.__name__)
def test_a_leaf_that_measures_time_reads_the_clock_it_was_given(kind: type[Leaf]) -> None:
    leaf = kind()
    leaf.wire()
    clock = lambda: 12.5  # noqa: E731 - a fixed simulated time
    leaf.setup(clock=clock)
    assert leaf.clock is clock  # type: ignore[attr-defined]


@pytest.mark.parametrize("view", ["py_trees client", "engine's bound view"])
def test_read_gives_the_default_for_a_port_never_written_or_holding_none_and_the_value_otherwise(view: str) -> None:
    h = LeafHarness(RowsUnseen(), bindings={"clock": lambda: 0.0})
    leaf = h.leaf
    if view != "py_trees client":
        leaf.bb = bound_view(leaf.bb)  # as the engine binds it (its read_or: no KeyError raised)
    assert leaf.read("help", "none yet") == "none yet"  # never written: py_trees raises KeyError inside
    h.set_key(keys.HELP, None)
    assert leaf.read("help", "none yet") == "none yet"
    h.set_key(keys.HELP, "a call")
    assert leaf.read("help", "none yet") == "a call"
    assert leaf.read("help") == "a call"
