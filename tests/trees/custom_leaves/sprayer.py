"""A user's own leaf, outside rowpilot: registered only by its import path in a tree file."""

from __future__ import annotations

from rowpilot.behaviours.base import Leaf, PortInformation, Status


class Sprayer(Leaf):
    """Turn the sprayer on when the front reading is below ``distance``.

    Reads: ``readings``. Writes: ``on``. Returns: SUCCESS.

    Args:
        distance: mm.
    """

    INPUT_PORTS = {"readings": PortInformation(tuple)}
    OUTPUT_PORTS = {"on": PortInformation(bool)}
    WIRING = {"readings": "/lidar/readings", "on": "/sprayer/on"}

    def __init__(self, name: str | None = None, distance: int = 500) -> None:
        super().__init__(name)
        self.distance = distance

    def update(self) -> Status:
        self.bb.on = self.bb.readings[4] < self.distance
        return Status.SUCCESS
