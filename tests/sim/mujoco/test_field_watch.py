"""The field watch in the MuJoCo world: on a cross slope, every aisle or a call for help, never off the field;
rows the scan cannot see (canopies below it) are a call for help, never a silent stop."""

from __future__ import annotations

from pathlib import Path

import mujoco  # noqa: F401  (the extra: missing, this module fails, as it should)
import pytest

from rowpilot.app.sessions.sim import Simulation
from rowpilot.core import keys
from rowpilot.sim.field import load_field
from rowpilot.trees import FIELD_MISSION

# Three short beds (two aisles) on a 6 deg cross slope: the tank slides downhill in every pivot.
SLOPE = """\
name: small_cross_slope
beds: {count: 3, width: 0.80, length: 4.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
terrain: {slope_across_deg: 6}
duration: 150
"""

# The default robot's scan is 0.25 m up: canopies of 0.15-0.2 m on 0.1 m beds are under it. The arm
# busy from 18 s to 22 s: Idle's flag while the call stands.
LOW = """\
name: small_low_canopy
beds: {count: 3, width: 0.80, length: 4.0, height: 0.1}
aisle_width: 0.90
headland: 2.0
plants: {height: [0.15, 0.2]}
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
flags: [{flag: armBusy, from: 18, to: 22}]
duration: 30
"""


def _run(tmp_path: Path, text: str, name: str) -> tuple[Simulation, list]:
    path = tmp_path / name
    path.write_text(text)
    field = load_field(path)
    sim = Simulation(field, FIELD_MISSION, seed=0, world="mujoco")
    calls = []
    for _ in range(int(field.duration * sim.rate)):
        sim.step()
        call = sim.runner.get(keys.HELP)
        if call is not None and (not calls or calls[-1] != call):
            calls.append(call)
    return sim, calls


@pytest.mark.slow
def test_on_a_cross_slope_every_aisle_or_a_call_for_help_never_off_the_field(tmp_path: Path) -> None:
    sim, calls = _run(tmp_path, SLOPE, "slope.yaml")
    result = sim.result()
    assert result["left_field"] is None
    assert result["collisions"] == 0
    assert result["aisles_completed"] == result["aisles"] or calls, result["aisles_completed"]


@pytest.mark.slow
def test_rows_below_the_scan_are_a_call_for_help_within_seconds_standing_through_idle(tmp_path: Path) -> None:
    sim, calls = _run(tmp_path, LOW, "low.yaml")
    assert [c.reason for c in calls] == ["cannot see the plant rows"]  # one call: armBusy's Idle did not end it
    assert calls[0].since < 15.0  # the watch's 10 s, after the tank settles and the first scans
    assert sim.runner.get(keys.HELP) == calls[0]  # still standing at the end, unanswered
    assert [c["resolved_s"] for c in sim.result()["interventions"]] == [None]
    assert sim.result()["distance_m"] < 0.3 and sim.result()["left_field"] is None
