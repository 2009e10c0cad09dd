"""End to end: a robot pinned in an aisle by something its LIDAR does not see calls for help, never dead-reckons on.

In continuous plant lines with no bed end in the LIDAR's reach the scan is the same wherever the robot
stands in the aisle; the field watch's AisleTooLong (trees/field_watch.yaml) bounds how far an aisle may
be followed by the longest finished before it. The world pins the robot by taking its treads' grip away
(they turn, the robot does not move), as a stone under the scan's plane would.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from rowpilot.app.sessions.sim import Simulation
from rowpilot.core import keys
from rowpilot.sim.field import load_field
from rowpilot.trees import FIELD_MISSION

FIELD = """
beds: {count: 3, width: 0.8, length: 30.0}
aisle_width: 0.9
headland: 2.0
plants: {layout: edges}
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
"""


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_pinned_mid_aisle_it_stops_and_calls_within_the_bound_of_the_aisle_before(tmp_path: Path) -> None:
    path = tmp_path / "long.yaml"
    path.write_text(textwrap.dedent(FIELD).lstrip(), encoding="utf-8")
    sim = Simulation(load_field(path), FIELD_MISSION, rate=100.0, seed=0)
    get = sim.runner.get
    # Aisle 0 (30 m) finished, then 8 m into aisle 1: no bed end within the LIDAR's reach either way.
    while not (get(keys.AISLES_DONE) == 1 and get(keys.FIELD_STATE) == "FOLLOW" and sim.world.pose[0] < 22.0):
        sim.step()
        assert sim.world.time < 400.0, "never 8 m into the second aisle"
    assert get(keys.HELP) is None
    pinned_at, x = sim.world.time, sim.world.pose[0]
    # The treads turn, the robot does not move (the tank's speed per command, and its cache of them).
    sim.world.tank._scale = 0.0
    sim.world.tank._speeds.clear()
    while get(keys.HELP) is None:
        sim.step()
        assert sim.world.time < pinned_at + 400.0, "pinned, it dead-reckoned on without a word"
    call = get(keys.HELP)
    assert "farther along this aisle than any before it" in call.reason
    # Within the bound: the 30 m aisle's 1.25 x 30 + 2 m, at the mission's 0.175 m/s, from 8 m in.
    assert sim.world.time - pinned_at < (1.25 * 29.5 + 2.0 - 8.0) / 0.175 * 1.1
    for _ in range(100):  # standing, the motors stopped, while the call stands
        sim.step()
    assert get(keys.HELP) is not None and get(keys.GOALS) == (0.0, 0.0)
    assert sim.world.pose[0] == pytest.approx(x, abs=0.01)
    sim.close()
