"""Setting the direction and flipping the next turn: the verbs of Picking and GoHome."""

from __future__ import annotations

from typing import Literal

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.core.values import LEFT, RIGHT, STRAIGHT

_FIXED = {"left": LEFT, "straight": STRAIGHT, "right": RIGHT}


class SetDirection(Leaf):
    """Set the direction the goal handler steers for, from next tick on.

    Reads: ``next_turn`` or ``initial_turn`` when ``to`` names them.
    Writes: ``direction``. Returns: SUCCESS.

    Args:
        to: ``left``, ``straight``, ``right``, or ``next_turn`` / ``initial_turn``
            to copy that key.
    """

    INPUT_PORTS = {"next_turn": PortInformation(int, description="the turn at the next row end: +1 right, -1 left"),
                   "initial_turn": PortInformation(int, description="the mission's first turn: +1 right, -1 left")}
    OUTPUT_PORTS = {"direction": PortInformation(int, description="the direction set: -1 left, 0 straight, +1 right")}
    WIRING = {"next_turn": keys.NEXT_TURN, "initial_turn": keys.INITIAL_TURN, "direction": keys.DIRECTION}

    def __init__(
        self,
        name: str | None = None,
        to: Literal["left", "straight", "right", "next_turn", "initial_turn"] = "straight",
    ) -> None:
        super().__init__(name or f"Direction {to}")
        self.to = to
        self.fixed = _FIXED.get(to)

    def update(self) -> Status:
        bb = self.bb
        bb.direction = self.fixed if self.fixed is not None else getattr(bb, self.to)
        return Status.SUCCESS


class FlipNextTurn(Leaf):
    """Toggle the next turn between left and right (straight stays straight).

    Reads and writes: ``next_turn``. Returns: SUCCESS.
    """

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS = {"next_turn": PortInformation(int, description="the turn at the next row end, flipped: +1 right, -1 left")}
    WIRING = {"next_turn": keys.NEXT_TURN}

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name or "Flip next turn")

    def update(self) -> Status:
        self.bb.next_turn = -self.bb.next_turn
        return Status.SUCCESS
