"""``rowpilot sim --until-done``: end a run once the robot has done the field and stands still.

Done is judged from the true trail, whatever the tree: every aisle of the field completed at least
once (:class:`~rowpilot.sim.metrics.Metrics`), no call for help standing, and the robot at rest
for :data:`REST_S` simulated seconds. A sweep over long fields then spends no time on a robot
that stands in the headland after its last aisle.
"""

from __future__ import annotations

import math
from typing import Any

from rowpilot.core import keys

__all__ = ["UntilDone", "REST_S"]

#: s the robot must stand still after the last aisle for the run to end.
REST_S = 10.0
_STILL_M = 1e-3
_STILL_RAD = 1e-3


class UntilDone:
    """``Simulation.run``'s ``on_tick``: True (stop) once the field is done and the robot rests."""

    def __init__(self, rest: float = REST_S) -> None:
        self.rest = rest
        self._pose: tuple[float, float, float] | None = None
        self._since = 0.0

    def __call__(self, sim: Any) -> bool:
        x, y, h = sim.world.pose
        t = sim.world.time
        p = self._pose
        if p is None or abs(x - p[0]) + abs(y - p[1]) > _STILL_M or abs(math.remainder(h - p[2], math.tau)) > _STILL_RAD:
            self._pose, self._since = (x, y, h), t
            return False
        if t - self._since < self.rest - 1e-9 or sim.runner.get(keys.HELP) is not None:
            return False
        done = {a["aisle"] for a in sim.metrics.aisles_completed}
        return len(done) >= sim.field.bed_count - 1
