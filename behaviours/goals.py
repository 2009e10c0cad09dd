"""GoalHandler, the one shared action leaf, and the fixed goals Idle and Demo set."""

from __future__ import annotations

import math

from rowpilot.core import keys
from rowpilot.behaviours.base import SUCCESS, Leaf, PortInformation, Status
from rowpilot.core.values import FEELER_INDEX, Goals

_L, _R = FEELER_INDEX["leftSide"], FEELER_INDEX["rightSide"]
_LF, _RF = FEELER_INDEX["leftSideFront"], FEELER_INDEX["rightSideFront"]
_F = FEELER_INDEX["front"]


def balanced_logistic(x: float, k: float) -> float:
    """2 / (1 + e^(-kx)) - 1: odd, in (-1, 1), steeper for larger k."""
    z = -k * x
    if z > 700.0:  # exp would overflow; the limit is exact here
        return -1.0
    return 2.0 / (1.0 + math.exp(z)) - 1.0


class GoalHandler(Leaf):
    """Turn the feeler readings and the current direction into movement goals.

    With d the direction, L/R the side readings, LF/RF the side-front
    readings and F the front reading (``[c]`` is 1 if c holds)::

        lateral    = L*[d != +1] - R*[d != -1] + side_goal*d
        rotational = LF*[d != +1] - RF*[d != -1] + side_front_goal*d
        turning    = logistic(lateral + rotational, lateral_sensitivity*scale)
        forward    = max(0, logistic(F - front_goal, speed_sensitivity*scale))

    The original computes ``rotational_sensitivity`` but its turning goal uses
    the lateral one; so does this leaf. Side-back and front-side goals exist in
    the original but enter no formula.

    Reads: ``readings``, ``direction``. Writes: ``goals``. Returns: SUCCESS.

    Args:
        side_goal: fuzzy goal for the side feelers, mm (aisle half-width).
        side_front_goal: fuzzy goal for the side-front feelers, mm.
        front_goal: front distance at which forward speed is zero, mm.
        side_back_goal: the original's side-back goal (unused by its formulas).
        front_side_goal: the original's front-side goal (unused by its formulas).
        lateral_sensitivity: logistic sensitivity of the turning goal.
        rotational_sensitivity: the original's rotational sensitivity (unused).
        speed_sensitivity: logistic sensitivity of the forward goal.
        sensitivity_scale: the factor every sensitivity is scaled by.
    """

    INPUT_PORTS = {"readings": PortInformation(tuple, description="the nine feeler readings, mm"),
                   "direction": PortInformation(int, description="the direction: -1 left, 0 straight, +1 right")}
    OUTPUT_PORTS = {"goals": PortInformation(Goals, description="the goals it asks: turning -1..1 (positive left), forward 0..1")}
    WIRING = {"readings": keys.READINGS, "direction": keys.DIRECTION, "goals": keys.GOALS}

    def __init__(
        self,
        name: str | None = None,
        side_goal: int = 450,
        side_front_goal: int = 784,
        front_goal: int = 800,
        side_back_goal: int = 587,
        front_side_goal: int = 0,
        lateral_sensitivity: float = 4.0,
        rotational_sensitivity: float = 4.0,
        speed_sensitivity: float = 6.0,
        sensitivity_scale: float = 0.001,
    ) -> None:
        super().__init__(name)
        self.side_goal = side_goal
        self.side_front_goal = side_front_goal
        self.front_goal = front_goal
        self.k_turn = lateral_sensitivity * sensitivity_scale
        self.k_speed = speed_sensitivity * sensitivity_scale

    def update(self) -> Status:
        bb = self.bb
        r = bb.readings
        d = bb.direction
        lateral = d * self.side_goal
        rotational = d * self.side_front_goal
        if d != 1:
            lateral += r[_L]
            rotational += r[_LF]
        if d != -1:
            lateral -= r[_R]
            rotational -= r[_RF]
        turning = balanced_logistic(lateral + rotational, self.k_turn)
        forward = max(0.0, balanced_logistic(r[_F] - self.front_goal, self.k_speed))
        bb.goals = Goals(turning, forward)
        return Status.SUCCESS


class SetGoals(Leaf):
    """Overwrite the goals with fixed values (Idle: 0, 0; Demo: 0, 0 or 0, 1).

    Writes: ``goals``. Returns: SUCCESS.

    Args:
        turning: turning goal, -1..1 (positive = left).
        forward: forward goal, -1..1 (negative reverses: the field mission's back off; the original asks 0..1).
    """

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS = {"goals": PortInformation(Goals, description="the goals it asks: turning -1..1 (positive left), forward -1..1")}
    WIRING = {"goals": keys.GOALS}

    def __init__(self, name: str | None = None, turning: float = 0.0, forward: float = 0.0) -> None:
        super().__init__(name)
        if not -1.0 <= turning <= 1.0 or not -1.0 <= forward <= 1.0:
            raise ValueError("turning and forward must be in -1..1")
        self.goals = Goals(float(turning), float(forward))

    def update(self) -> Status:
        self.bb.goals = self.goals
        return SUCCESS
