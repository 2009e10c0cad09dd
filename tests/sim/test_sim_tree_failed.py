"""The simulator with a tree state no branch handles: the tank stops, the live view and the capture say so."""

from __future__ import annotations

import io
import json
from pathlib import Path

from rowpilot.core import keys
from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.app.live.sim import LiveView
from rowpilot.app.sessions.sim import Simulation

# tests/data/trees: the shipped mission's arrangement with a Picking that has no TURNING branch.
TREE = Path(__file__).parents[1] / "data" / "trees" / "mission_straight_only.yaml"


def test_at_the_row_end_no_module_runs_the_tank_stops_and_the_view_says_so() -> None:
    capture = io.StringIO()
    sim = Simulation(load_field(DEFAULT_FIELD), TREE, rate=50, record=capture, render=True)
    view = LiveView(sim, out=io.StringIO(), keys_in=io.StringIO())
    for _ in range(50 * 70):  # the original reaches the end of aisle 0 at about 55 s
        sim.step()
        if sim.runner.get(keys.TREE_FAILED):
            break
    assert sim.runner.get(keys.TREE_FAILED), "never reached a state no branch handles"
    assert "tree_failed  -> motors stopped" in view.frame(160, 60)  # app/live/view.py: the faults line
    assert (sim.motors.left, sim.motors.right) == (90, 90)
    x = sim.world.pose[0]
    for _ in range(100):  # 2 s more: it stays stopped where it is
        sim.step()
    assert abs(sim.world.pose[0] - x) < 1e-9 and (sim.motors.left, sim.motors.right) == (90, 90)
    lines = [json.loads(x) for x in capture.getvalue().splitlines()]
    assert "/faults/tree_failed" in lines[-1]["faults"]
