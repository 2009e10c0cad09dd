"""Helpers for the hardware tests: emulated devices on pseudo-terminals, and waiting for things."""

from __future__ import annotations

import time
from typing import Callable, Iterator

import pytest

from rowpilot.hardware.emulators import DeviceThread, Emulator


def wait_until(condition: Callable[[], object], timeout: float = 5.0, interval: float = 0.005) -> bool:
    """Poll ``condition`` until it is true or ``timeout`` passes; returns whether it became true."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(interval)
    return bool(condition())


def wall(angle: int) -> int:
    """An aisle 900 mm wide seen from its middle: 450 mm at the sides, far ahead and behind."""
    return 450 if 60 <= angle <= 120 or 240 <= angle <= 300 else 2500


@pytest.fixture
def devices() -> Iterator[Callable[..., DeviceThread]]:
    """Start emulators polled in real time: ``devices(a, b)``; closed after the test."""
    started: list[DeviceThread] = []

    def start(*emulators: Emulator) -> DeviceThread:
        thread = DeviceThread(*emulators).__enter__()
        started.append(thread)
        return thread

    yield start
    for thread in started:
        thread.close()
