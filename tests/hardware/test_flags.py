"""Flag sources: a flag controller on a pseudo-terminal, and keys."""

from __future__ import annotations

import time

import pytest

from rowpilot.hardware.emulators import FlagDevice
from rowpilot.hardware.flags import KeyboardFlags, SerialFlags, UnionFlags

from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock


def test_serial_flags_follow_the_controller_and_drop_garbage(devices):
    current = {"armBusy"}
    device = FlagDevice(lambda: current, period=0.02)
    devices(device)
    flags = SerialFlags(device.path, timeout=0.5)
    flags.open()
    assert wait_until(lambda: flags.read() == {"armBusy"})
    device.inject(b"F basketFull*00\n\xff\xfe\n")
    current = {"basketFull", "batteryLow"}
    assert wait_until(lambda: flags.read() == {"basketFull", "batteryLow"})
    assert flags.decoder.dropped >= 2
    assert flags.healthy
    flags.close()


def test_a_silent_controller_is_unhealthy_until_it_speaks_again(devices):
    device = FlagDevice(lambda: set(), period=0.02)
    devices(device)
    flags = SerialFlags(device.path, timeout=0.3)
    health: list[bool] = []
    flags.on_health.append(health.append)
    flags.open()
    assert wait_until(lambda: (flags.read(), flags.decoder.accepted > 0)[1])
    device.silent = True
    t0 = time.monotonic()
    assert wait_until(lambda: (flags.read(), not flags.healthy)[1], timeout=2)
    assert 0.25 < time.monotonic() - t0 < 0.8
    device.silent = False
    assert wait_until(lambda: (flags.read(), flags.healthy)[1], timeout=2)
    assert health == [True, False, True]
    flags.close()


def test_keys_toggle_flags_and_union_merges_sources():
    keys = KeyboardFlags()
    assert keys.key("b") and keys.key("A")
    assert not keys.key("z")
    assert keys.read() == {"basketFull", "armBusy"}
    keys.key("b")
    other = KeyboardFlags()
    other.key("l")
    assert UnionFlags([keys, other]).read() == {"armBusy", "batteryLow"}
