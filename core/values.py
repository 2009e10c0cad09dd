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


class Help(NamedTuple):
    """A call for help (``/mission/help``): the robot stands still and says why and where."""

    reason: str  # what it cannot get past, for people ("blocked in aisle 3: no room either side")
    x: float  # where: the pose estimate, m along the rows from the start (nan: it does not know)
    y: float  # m left of the start aisle's centre line (nan: it does not know)
    aisle: int | None  # the aisle it is in or nearest (None: it does not know)
    since: float  # clock time the call was raised


class PutIn(NamedTuple):
    """Where a call for help asks the operator to put the robot (``/pose/put_in``): the localiser takes it at the answer."""

    aisle: int  # the localiser's aisle index: 0 the start aisle, counting to the right
    answers: int  # the answers count while the call stood (``/mission/answers``): the answer after it is this one's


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
