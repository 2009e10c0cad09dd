"""FlagsIn and AnyFlag."""

from __future__ import annotations

from rowpilot.core import keys
from rowpilot.behaviours.flags import AnyFlag, FlagsIn
from rowpilot.core.io import StaticFlags
from rowpilot.behaviours.testing import LeafHarness, Status


def test_flags_are_set_afresh_each_tick() -> None:
    src = StaticFlags({"armBusy"})
    leaf = FlagsIn()
    h = LeafHarness(leaf, bindings={"flags": src})
    h.tick()
    assert h.written[keys.FLAGS] == frozenset({"armBusy"})
    src.current = frozenset()
    h.tick()
    assert h.get(keys.FLAGS) == frozenset()


def test_unknown_flags_are_dropped_and_counted() -> None:
    leaf = FlagsIn()
    h = LeafHarness(leaf, bindings={"flags": StaticFlags({"basketFull", "laserCannon"})})
    h.tick()
    assert h.get(keys.FLAGS) == frozenset({"basketFull"})
    assert leaf.unknown == 1


def test_any_flag() -> None:
    h = LeafHarness(AnyFlag(flags=["armBusy", "batteryDead"]), {keys.FLAGS: frozenset({"basketFull"})})
    assert h.tick() == Status.FAILURE
    h.set_key(keys.FLAGS, frozenset({"batteryDead", "basketFull"}))
    assert h.tick() == Status.SUCCESS


def test_any_flag_tests_fault_keys_and_treats_unwritten_as_clear() -> None:
    h = LeafHarness(AnyFlag(flags=[], faults=[keys.LIDAR_STALE, keys.TICK_LATE]), {keys.FLAGS: frozenset()})
    assert h.tick() == Status.FAILURE
    h.set_key(keys.TICK_LATE, True)
    assert h.tick() == Status.SUCCESS


def test_any_flag_tests_the_flags_a_key_lists_as_well_as_its_own() -> None:
    h = LeafHarness(AnyFlag(flags=["armBusy"], flags_key=keys.GO_HOME_FLAGS),
                    {keys.FLAGS: frozenset({"basketFull"}), keys.GO_HOME_FLAGS: ["batteryLow"]})
    assert h.tick() == Status.FAILURE
    h.set_key(keys.GO_HOME_FLAGS, ["batteryLow", "basketFull"])  # a new list: read again
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.FLAGS, frozenset({"armBusy"}))
    assert h.tick() == Status.SUCCESS
