"""The README's walk-through leaf: slow down near something ahead (reads and writes one key)."""

from __future__ import annotations

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.core.values import Goals


class Creep(Leaf):
    """Scale the forward goal down to ``factor`` while the front reading is under ``near`` mm.

    Reads: ``readings``. Reads and writes: ``goals`` (an in-out port, declared once in
    OUTPUT_PORTS: py_trees' write access includes reading). Returns: SUCCESS.

    Args:
        near: mm; nearer than this ahead, creep.
        factor: the forward goal is multiplied by this, 0..1.
    """

    INPUT_PORTS = {"readings": PortInformation(tuple)}
    OUTPUT_PORTS = {"goals": PortInformation(Goals)}
    WIRING = {"readings": keys.READINGS, "goals": keys.GOALS}
    MAY_RUN = False  # finishes in the tick: validate warns about a timeout around it

    def __init__(self, name: str | None = None, near: int = 800, factor: float = 0.5) -> None:
        super().__init__(name or "Creep")
        if not 0.0 <= factor <= 1.0:
            raise ValueError("factor must be in 0..1")
        self.near = near
        self.factor = factor

    def update(self) -> Status:
        if self.bb.readings[4] < self.near:
            goals = self.bb.goals
            self.bb.goals = Goals(goals.turning, goals.forward * self.factor)
        return Status.SUCCESS
