"""Counters (rows picked, GoHome's counter): one leaf, its port remapped to the counter's key."""

from __future__ import annotations

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status


class Increment(Leaf):
    """Add ``by`` to a counter.

    Reads and writes: ``counter`` (remap it to the counter's key; the default
    is ``/rows_picked``). Returns: SUCCESS.

    Args:
        by: the step.
    """

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS = {"counter": PortInformation(int, description="the count, one more each tick it runs")}
    WIRING = {"counter": keys.ROWS_PICKED}

    def __init__(self, name: str | None = None, by: int = 1) -> None:
        super().__init__(name or "Increment")
        self.by = by

    def update(self) -> Status:
        self.bb.counter += self.by
        return Status.SUCCESS
