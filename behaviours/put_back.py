"""After the operator put the robot back in an aisle during a headland turn: the turn's side kept, the aisle counted once.

``trees/field_picking.yaml`` re-judges where the robot is once a call for help
was answered (``Answered``): between two plant lines (``InAisle``) the turn is
over and the robot follows that aisle. These leaves carry over what the turn
knew that still holds in the field rather than in the robot's frame: the side
of the field the sweep goes to (``KeepSweep``), the aisles done between
this aisle and the one the turn was going to (``KeepSkip``: a turn back
interrupted goes on past them, not into them), and the aisle the turn left,
counted at the turn's start and to be counted again at its end
(``InAisleLeft``).
"""

from __future__ import annotations

import math

from rowpilot.core import keys
from rowpilot.behaviours.base import FAILURE, SUCCESS, Leaf, PortInformation, Status
from rowpilot.estimation.headland import HeadlandMap

__all__ = ["KeepSweep", "KeepSkip", "InAisleLeft"]

_MAP = PortInformation(HeadlandMap, description="the turn's map: its side, the localiser's heading and aisle as it began")
_ESTIMATE = PortInformation(tuple, description="the localiser's pose, rows frame (x along the rows, heading rad)")


def _along(heading: float) -> float:
    """+1 facing +x along the rows, -1 facing -x (the rows frame's two ways along)."""
    return 1.0 if math.cos(heading) >= 0 else -1.0


class KeepSweep(Leaf):
    """Set the next turn for the heading the robot has now, to the side of the field the interrupted turn went.

    ``next_turn`` (+1 right, -1 left) is relative to the robot: the turn
    began facing one way along the rows (``map.out``) with the next aisle on
    the frame's ``side``; the field's side it went to is that side seen
    from that heading. Put back in an aisle facing either way, the turn at
    this aisle's end goes to the same side of the field: right or left as
    the robot faces now (the localiser's heading, ``estimate``).

    Reads: ``map``, ``estimate``. Writes: ``next_turn``. Returns: SUCCESS
    (``next_turn`` left as it is when the turn began without a heading).
    """

    INPUT_PORTS = {"map": _MAP, "estimate": _ESTIMATE}
    OUTPUT_PORTS = {"next_turn": PortInformation(int, description="the turn at the next row end: +1 right, -1 left")}
    WIRING = {"map": keys.TURN_MAP, "estimate": keys.POSE, "next_turn": keys.NEXT_TURN}

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name or "Keep the sweep's side")

    def update(self) -> Status:
        turn, estimate = self.read("map"), self.read("estimate")
        if turn is None or turn.out is None or estimate is None:
            self.feedback_message = "no turn's heading known: the next turn as it was"
            return SUCCESS
        # The field's side (+1: +y, left of +x) the turn went to; the frame's side is left (+1) of the
        # heading it began with.
        field_side = turn.side * _along(turn.out)
        left = field_side * _along(float(estimate[2]))
        self.bb.next_turn = -int(left)
        self.feedback_message = f"next turn {'left' if left > 0 else 'right'}: the side the turn went"
        return SUCCESS


class KeepSkip(Leaf):
    """Have the next turn pass over the aisles between this aisle and the one the interrupted turn was going to.

    The turn left aisle ``map.aisle`` (the localiser's index: 0 the start
    aisle, counting to the right, i.e. towards -y of the rows frame) for the
    aisle ``map.skip + 1`` beyond it on the field's side it went to (a turn
    back passes over the aisles done; a sweep's turn goes to the next). Put
    back in aisle ``aisle``, the aisles strictly between it and that target
    are done or being passed over: the next turn, to the same side
    (KeepSweep's), passes over them (``skip``, TrackHeadland's at the
    turn's start). Put back in the target or beyond it, nothing is passed
    over. Without the turn's heading or aisle, or the localiser's aisle now,
    nothing is known: ``skip`` is left unset (the next turn goes to the next
    aisle, as before a put-back).

    Reads: ``map``, ``aisle``. Writes: ``skip``. Returns: SUCCESS.
    """

    INPUT_PORTS = {"map": _MAP, "aisle": PortInformation(int, description="the localiser's aisle now")}
    OUTPUT_PORTS = {"skip": PortInformation(int, description="aisles the next turn passes over on its side")}
    WIRING = {"map": keys.TURN_MAP, "aisle": keys.POSE_AISLE, "skip": keys.TURN_SKIP}

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name or "Keep the turn's skip")

    def update(self) -> Status:
        turn, aisle = self.read("map"), self.read("aisle")
        if turn is None or turn.out is None or turn.aisle is None or aisle is None:
            self.bb.skip = None
            self.feedback_message = "the turn's aisle or heading unknown: no aisle passed over"
            return SUCCESS
        towards = -int(turn.side * _along(turn.out))  # +1: the target's index is above the aisle left
        target = int(turn.aisle) + towards * (int(turn.skip) + 1)
        skip = max(0, (target - int(aisle)) * towards - 1)
        self.bb.skip = skip
        self.feedback_message = f"in aisle {aisle}, the turn went to {target}: the next turn passes over {skip}"
        return SUCCESS


class InAisleLeft(Leaf):
    """Test whether the robot is in the aisle the turn left (the localiser's aisle then and now).

    The turn's start counted that aisle done; put back in it, the robot
    follows it again and counts it at its end, so the tree takes the
    turn's count back (a second count would make the turn back skip an
    aisle not done).

    Reads: ``map`` (``aisle``: the localiser's as the turn began), ``aisle``.
    Returns: SUCCESS in that aisle, FAILURE in another or when either is unknown.
    """

    INPUT_PORTS = {"map": _MAP, "aisle": PortInformation(int, description="the localiser's aisle now")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"map": keys.TURN_MAP, "aisle": keys.POSE_AISLE}

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name or "In the aisle the turn left?")

    def update(self) -> Status:
        turn, aisle = self.read("map"), self.read("aisle")
        if turn is None or turn.aisle is None or aisle is None:
            self.feedback_message = "the aisle unknown"
            return FAILURE
        same = int(aisle) == int(turn.aisle)
        self.feedback_message = f"aisle {aisle}, the turn left {turn.aisle}"
        return SUCCESS if same else FAILURE
