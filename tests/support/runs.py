"""Helpers for the ``rowpilot run`` tests: the Demo mission with an extra leaf, timers, what the wire saw."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Callable

from rowpilot.hardware.emulators import ServoBridgeDevice
from rowpilot.trees import TREES_DIR

STOP_BOUND_S = 0.100  # the stop is on the motor wire within 100 ms of a fault becoming detectable
DRIVE = (70, 70)  # the Demo mission with a clear front: forward goal 1


def demo_tree(tmp_path: Path, extra: str = "") -> Path:
    """The shipped Demo mission, plus an extra leaf after MotorsOut's inputs."""
    path = tmp_path / "demo_plus.yaml"
    path.write_text(
        f"""initial: {{direction: 0, next_turn: 1, initial_turn: 1, rows_picked: 0}}
tree:
  sequence: Demo mission
  children:
    - leaf: LidarIn
    - leaf: FlagsIn
    - leaf: GoalHandler
    - subtree: {TREES_DIR / 'demo_module.yaml'}
{extra}    - leaf: MotorsOut
"""
    )
    return path


def at(delay: float, action: Callable[[], None]) -> threading.Timer:
    """Run ``action`` on a timer thread after ``delay`` seconds."""
    timer = threading.Timer(delay, action)
    timer.start()
    return timer


def stops_after(device: ServoBridgeDevice, t: float) -> list[float]:
    """When the servo bridge received a stop line, from ``t`` on."""
    return [e.t for e in device.events if e.why == "stop" and e.t >= t]


def drives_after(device: ServoBridgeDevice, t: float) -> list[float]:
    """When the servo bridge received the Demo's full forward, from ``t`` on."""
    return [e.t for e in device.events if (e.left, e.right) == DRIVE and e.t >= t]
