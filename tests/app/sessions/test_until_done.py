"""``--until-done``: a run ends once every aisle is completed and the robot has stood still for 10 s."""

from __future__ import annotations

import textwrap
from types import SimpleNamespace

import pytest

from rowpilot.app.sessions.sim import Simulation
from rowpilot.app.sessions.until_done import REST_S, UntilDone
from rowpilot.core import keys
from rowpilot.core.values import Help
from rowpilot.sim.field import load_field
from rowpilot.trees import FIELD_MISSION

SMALL = """
beds: {count: 3, width: 0.8, length: 4.0}
aisle_width: 0.9
headland: 2.0
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
"""


@pytest.mark.slow  # a whole field mission
def test_the_field_mission_on_a_small_field_ends_soon_after_its_last_aisle(tmp_path) -> None:
    path = tmp_path / "small.yaml"
    path.write_text(textwrap.dedent(SMALL).lstrip())
    sim = Simulation(load_field(path), FIELD_MISSION)
    r = sim.run(600.0, on_tick=UntilDone())
    assert {a["aisle"] for a in r["aisle_runs"]} == {0, 1}
    last = max(a["t_out"] for a in r["aisle_runs"])
    assert last + REST_S < r["sim_time"] < 300.0  # it stood still 10 s after the last aisle, then the run ended


def fake(time: float, pose, done: set[int], call=None):
    return SimpleNamespace(world=SimpleNamespace(time=time, pose=pose), field=SimpleNamespace(bed_count=3),
                           metrics=SimpleNamespace(aisles_completed=[{"aisle": a} for a in done]),
                           runner=SimpleNamespace(get=lambda k: call if k == keys.HELP else None))


def test_it_waits_for_rest_every_aisle_and_no_call_standing() -> None:
    u = UntilDone()
    assert u(fake(0.0, (1.0, 0.0, 0.0), {0, 1})) is False  # first sight: the rest begins
    assert u(fake(9.9, (1.0, 0.0, 0.0), {0, 1})) is False
    assert u(fake(10.0, (1.0, 0.0, 0.0), {0}, None)) is False  # an aisle not done
    assert u(fake(10.0, (1.0, 0.0, 0.0), {0, 1}, Help("x", 0, 0, None, 0))) is False  # a call for help stands
    assert u(fake(10.0, (1.0, 0.0, 0.0), {0, 1})) is True
    assert u(fake(10.1, (1.01, 0.0, 0.0), {0, 1})) is False  # it moved: the rest begins again
