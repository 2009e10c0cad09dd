"""Tests on the feeler readings: the in-row test and reading-range tests."""

from __future__ import annotations

from typing import Literal

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.core.values import FEELER_INDEX, FEELERS

FeelerName = Literal[FEELERS + ("sideFrontOfDirection",)]  # type: ignore[valid-type]


class InRow(Leaf):
    """The original ``robotInRow()``: both side-front readings within ``threshold``.

    Reads: ``readings``. Returns: SUCCESS in a row, else FAILURE.

    Args:
        threshold: mm; a side-front reading at or under it sees the plant row.
    """

    INPUT_PORTS = {"readings": PortInformation(tuple, description="the nine feeler readings, mm")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"readings": keys.READINGS}
    _LF, _RF = FEELER_INDEX["leftSideFront"], FEELER_INDEX["rightSideFront"]

    def __init__(self, name: str | None = None, threshold: int = 2000) -> None:
        super().__init__(name or "In row?")
        self.threshold = threshold

    def update(self) -> Status:
        r = self.bb.readings
        ok = r[self._RF] <= self.threshold and r[self._LF] <= self.threshold
        return Status.SUCCESS if ok else Status.FAILURE


class ReadingInRange(Leaf):
    """Test one feeler reading against strict bounds.

    ``feeler: sideFrontOfDirection`` reads the right side-front feeler when the
    direction is right, the left one when it is left, and 0 when straight (the
    original GoHome's TURNTOHOME test).

    Reads: ``readings`` (and ``direction`` for sideFrontOfDirection).
    Returns: SUCCESS if ``above < reading < below`` (a missing bound is open), else FAILURE.

    Args:
        feeler: a feeler name from the readings order, or sideFrontOfDirection.
        above: the reading must be greater than this, mm.
        below: the reading must be less than this, mm.
    """

    INPUT_PORTS = {"readings": PortInformation(tuple, description="the nine feeler readings, mm"),
                   "direction": PortInformation(int, description="the direction: -1 left, 0 straight, +1 right")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"readings": keys.READINGS, "direction": keys.DIRECTION}

    def __init__(
        self,
        name: str | None = None,
        feeler: FeelerName = "front",
        above: int | None = None,
        below: int | None = None,
    ) -> None:
        super().__init__(name or f"{feeler} in range?")
        if above is None and below is None:
            raise ValueError("give above, below or both")
        self.index = FEELER_INDEX.get(feeler)
        self.lo = float("-inf") if above is None else above
        self.hi = float("inf") if below is None else below

    def update(self) -> Status:
        bb = self.bb
        r = bb.readings
        if self.index is not None:
            value = r[self.index]
        else:
            d = bb.direction
            value = r[FEELER_INDEX["rightSideFront"]] if d == 1 else r[FEELER_INDEX["leftSideFront"]] if d == -1 else 0
        self.feedback_message = f"reading {value}"
        return Status.SUCCESS if self.lo < value < self.hi else Status.FAILURE
