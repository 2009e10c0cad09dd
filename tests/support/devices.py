"""Emulated devices on pseudo-terminals for the hardware and command tests."""

from __future__ import annotations

from typing import Callable, Iterator

import pytest

from rowpilot.hardware.emulators import DeviceThread, Emulator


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
