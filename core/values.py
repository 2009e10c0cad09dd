"""Value types that leaves write to the blackboard."""

from __future__ import annotations

from typing import NamedTuple, NewType

LEFT, STRAIGHT, RIGHT = -1, 0, 1

#: Flag names the original robot's FlagProtocol knew (flagsActive is implied).
#: A parameter that names a flag from ``FLAG_NAMES``.
FlagName = NewType("FlagName", str)

FLAG_NAMES = ("basketFull", "batteryLow", "armBusy", "goHomeRequest", "batteryDead", "obstacleWhileTurning")

#: Feeler names in readings order, with the original's angles.
FEELERS = (
    "leftSideBack",
    "leftSide",
    "leftSideFront",
    "frontLeft",
    "front",
    "frontRight",
    "rightSideFront",
    "rightSide",
    "rightSideBack",
)
FEELER_ANGLES = (130, 90, 35, 12, 0, 348, 325, 270, 230)
FEELER_INDEX = {name: i for i, name in enumerate(FEELERS)}


class Goals(NamedTuple):
    turning: float  # -1..1, positive turns left
    forward: float  # 0..1


class MotorCommand(NamedTuple):
    left: int  # servo angle; 90 is the controller's stop, lower is forward
    right: int

#: The keys that toggle each flag in the live views (a letter, and its place 1-6 in FLAG_NAMES).
FLAG_KEYS: dict[str, str] = {
    "b": "basketFull",
    "l": "batteryLow",
    "a": "armBusy",
    "h": "goHomeRequest",
    "d": "batteryDead",
    "o": "obstacleWhileTurning",
}
FLAG_KEYS.update({str(i + 1): name for i, name in enumerate(FLAG_NAMES)})
