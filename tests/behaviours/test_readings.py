"""InRow and ReadingInRange."""

from __future__ import annotations

import pytest

from rowpilot.core import keys
from rowpilot.behaviours.readings import InRow, ReadingInRange
from rowpilot.behaviours.testing import LeafHarness, Status


def readings(lsf: int = 0, rsf: int = 0, front: int = 0) -> tuple[int, ...]:
    return (0, 0, lsf, 0, front, 0, rsf, 0, 0)


@pytest.mark.parametrize(
    "lsf,rsf,status",
    [(2000, 2000, Status.SUCCESS), (2001, 100, Status.FAILURE), (100, 2001, Status.FAILURE), (0, 0, Status.SUCCESS)],
)
def test_in_row(lsf: int, rsf: int, status: Status) -> None:
    assert LeafHarness(InRow(), {keys.READINGS: readings(lsf, rsf)}).tick() == status


def test_in_row_threshold() -> None:
    assert LeafHarness(InRow(threshold=1000), {keys.READINGS: readings(1500, 500)}).tick() == Status.FAILURE


@pytest.mark.parametrize(
    "direction,lsf,rsf,status",
    [
        (1, 3000, 1500, Status.SUCCESS),  # right: looks at the right side-front
        (1, 1500, 3000, Status.FAILURE),
        (-1, 1500, 3000, Status.SUCCESS),
        (0, 1500, 1500, Status.FAILURE),  # straight reads 0
        (1, 0, 1000, Status.FAILURE),  # bounds are strict
        (1, 0, 2500, Status.FAILURE),
    ],
)
def test_side_front_of_direction(direction: int, lsf: int, rsf: int, status: Status) -> None:
    leaf = ReadingInRange(feeler="sideFrontOfDirection", above=1000, below=2500)
    h = LeafHarness(leaf, {keys.READINGS: readings(lsf, rsf), keys.DIRECTION: direction})
    assert h.tick() == status


def test_named_feeler_with_one_bound() -> None:
    leaf = ReadingInRange(feeler="front", below=500)
    assert LeafHarness(leaf, {keys.READINGS: readings(front=499), keys.DIRECTION: 0}).tick() == Status.SUCCESS
    leaf = ReadingInRange(feeler="front", below=500)
    assert LeafHarness(leaf, {keys.READINGS: readings(front=500), keys.DIRECTION: 0}).tick() == Status.FAILURE
    with pytest.raises(ValueError):
        ReadingInRange(feeler="front")
