"""GoalHandler's formulas (arduino-semantics.md, "Goal handler") and SetGoals."""

from __future__ import annotations

import math

import pytest

from rowpilot.core import keys
from rowpilot.behaviours.goals import GoalHandler, SetGoals, balanced_logistic
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core.values import Goals

#          LSB   LS   LSF  FL   F     FR  RSF   RS   RSB
READINGS = (0, 1200, 900, 0, 2000, 0, 1500, 600, 0)


def goals_for(direction: int, readings=READINGS, **params) -> Goals:
    h = LeafHarness(GoalHandler(**params), {keys.READINGS: readings, keys.DIRECTION: direction})
    assert h.tick() == Status.SUCCESS
    return h.written[keys.GOALS]


def logistic(x: float, k: float) -> float:
    return 2 / (1 + math.exp(-k * x)) - 1


@pytest.mark.parametrize(
    "direction,lateral,rotational",
    [
        (0, 1200 - 600, 900 - 1500),
        (1, -600 + 450, -1500 + 784),  # right: the left side does not count
        (-1, 1200 - 450, 900 - 784),  # left: the right side does not count
    ],
)
def test_turning_and_forward(direction: int, lateral: int, rotational: int) -> None:
    g = goals_for(direction)
    assert g.turning == pytest.approx(logistic(lateral + rotational, 0.004), abs=1e-12)
    assert g.forward == pytest.approx(logistic(2000 - 800, 0.006), abs=1e-12)


def test_forward_is_never_negative() -> None:
    assert goals_for(0, (0, 0, 0, 0, 300, 0, 0, 0, 0)).forward == 0.0


def test_parameters_change_the_goals() -> None:
    assert goals_for(1, side_goal=0).turning != goals_for(1).turning
    assert goals_for(0, front_goal=2000).forward == 0.0


def test_logistic_saturates_without_overflow() -> None:
    assert balanced_logistic(-1e9, 0.004) == -1.0
    assert balanced_logistic(1e9, 0.004) == 1.0
    assert balanced_logistic(0, 4) == 0.0


def test_set_goals_overwrites() -> None:
    h = LeafHarness(SetGoals(turning=0.0, forward=1.0), {keys.GOALS: Goals(0.5, 0.5)})
    h.tick()
    assert h.get(keys.GOALS) == Goals(0.0, 1.0)
    with pytest.raises(ValueError):
        SetGoals(forward=2.0)
