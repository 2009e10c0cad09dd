"""Scan points: the fresh angles of the LIDAR table as points in the robot frame.

The field mission's leaves (rows.py, turning.py, obstacles.py) work on
points, not on feeler windows: ``ScanPoints`` turns every table angle whose
stamp is fresh (``freshness.fresh_mask``) and that holds a return into a
point ``x`` ahead / ``y`` left, in metres. A table angle was sampled up to one
LIDAR turn ago (0.375 s at 115200 baud); the robot has moved since, so each
point is carried into the current robot frame with the motion the goals
asked for (de-skewing): at a pivot of 0.4 rad/s a point one turn old would
otherwise sit 8.6 deg off.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.core.freshness import STALE_AFTER, fresh_mask
from rowpilot.core.io import Clock
from rowpilot.core.values import Goals

_ANGLES = np.radians(np.arange(360, dtype=float))
_COS, _SIN = np.cos(_ANGLES), np.sin(_ANGLES)


def table_points(
    table: np.ndarray,
    stamps: np.ndarray,
    now: float | None,
    stale_after: float = STALE_AFTER,
    max_range: int = 3000,
    min_range: int = 100,
    speed: float = 0.0,
    rate: float = 0.0,
) -> np.ndarray:
    """The fresh returns of ``table`` as a (2, n) array of robot-frame points, m.

    ``speed`` (m/s ahead) and ``rate`` (rad/s, left positive) are the robot's
    motion since the samples were taken; a point ``age`` s old is moved back
    by ``speed * age`` and turned by ``-rate * age``. With ``now`` None
    (no clock) every angle counts and nothing is de-skewed.
    """
    r = np.asarray(table)
    ok = (r > min_range) & (r < max_range)
    if now is not None:
        ok &= fresh_mask(stamps, now, stale_after)
    idx = np.flatnonzero(ok)
    d = r[idx] * 0.001
    x, y = d * _COS[idx], d * _SIN[idx]
    if now is not None and (speed or rate):
        age = now - stamps[idx]
        x = x - speed * age
        turn = -rate * age
        c, s = np.cos(turn), np.sin(turn)
        x, y = c * x - s * y, s * x + c * y
    return np.vstack((x, y))


class ScanPoints(Leaf):
    """Write the fresh LIDAR returns as robot-frame points, every ``period`` s of the bound clock.

    Between two updates the points are left as they are (the scan changes by
    a few angles a tick; fitting lines every tick would cost more than the
    rest of the tree). The motion used for de-skewing comes from the goals
    of the previous tick: ``forward * speed_per_forward`` m/s and
    ``turning * rate_per_turning`` rad/s (the MotorsOut defaults give 0.175
    m/s at forward 1 and 1.25 rad/s at turning 1 with 0.40 m treads).

    Reads: ``table``, ``stamps``, ``goals``, the clock bound as ``clock``.
    Writes: ``points`` ((2, n) float array, m), ``time`` (clock time of the points).
    Returns: SUCCESS.

    Args:
        period: s between two updates of the points.
        stale_after: s; older table angles are not used (freshness.fresh_mask).
        max_range: mm; the table's no-return value and anything beyond is no point.
        min_range: mm; nearer readings are no point (the LIDAR's blind zone).
        speed_per_forward: m/s a forward goal of 1 drives at.
        rate_per_turning: rad/s a turning goal of 1 turns at.
    """

    INPUT_PORTS = {
        "table": PortInformation(np.ndarray),
        "stamps": PortInformation(np.ndarray),
        "goals": PortInformation(Goals),
    }
    OUTPUT_PORTS = {"points": PortInformation(np.ndarray), "time": PortInformation(float)}
    WIRING = {"table": keys.LIDAR_TABLE, "stamps": keys.LIDAR_STAMPS, "goals": keys.GOALS,
              "points": keys.SCAN_POINTS, "time": keys.SCAN_TIME}

    def __init__(
        self,
        name: str | None = None,
        period: float = 0.1,
        stale_after: float = STALE_AFTER,
        max_range: int = 3000,
        min_range: int = 100,
        speed_per_forward: float = 0.175,
        rate_per_turning: float = 1.25,
    ) -> None:
        super().__init__(name or "Scan points")
        if period < 0 or stale_after <= 0 or not 0 <= min_range < max_range:
            raise ValueError("need period >= 0, stale_after > 0 and 0 <= min_range < max_range")
        self.period, self.stale_after = period, stale_after
        self.max_range, self.min_range = max_range, min_range
        self.speed_per_forward, self.rate_per_turning = speed_per_forward, rate_per_turning
        self.clock: Clock | None = None
        self._next = float("-inf")

    def setup(self, **kwargs: Any) -> None:
        clock = kwargs.get("clock")
        if clock is None:
            raise RuntimeError(f"{self.name}: ScanPoints needs a clock bound as 'clock' (simulator and 'rowpilot run' bind one)")
        self.clock = clock
        self.bb.points = np.zeros((2, 0))
        self.bb.time = float("-inf")
        self._next = float("-inf")

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        now = self.clock()
        if now < self._next:
            return Status.SUCCESS
        self._next = now + self.period
        bb = self.bb
        try:
            goals = bb.goals
        except KeyError:  # first tick: nothing has asked for motion yet
            goals = Goals(0.0, 0.0)
        pts = table_points(bb.table, bb.stamps, now, self.stale_after, self.max_range, self.min_range,
                           goals.forward * self.speed_per_forward, goals.turning * self.rate_per_turning)
        bb.points = pts
        bb.time = now
        self.feedback_message = f"{pts.shape[1]} points"
        return Status.SUCCESS
