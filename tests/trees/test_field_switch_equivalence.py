"""The field mission's switch form (trees/) decides tick for tick as its older form (tests/data/trees/field_v1/).

The older form builds every state machine as a selector of guarded
sequences (25 ``memory: false`` composites); it stays loadable, and over a
run with a trip home it must give the same goals, motor commands and states
on every tick.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from rowpilot.core import keys
from rowpilot.sim.field import FIELDS_DIR, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import FIELD_MISSION, load_tree

OLD = Path(__file__).resolve().parents[1] / "data" / "trees" / "field_v1" / "field_mission.yaml"
SHORT_MISSION = Path(__file__).resolve().parents[1] / "data" / "fields" / "short_mission.yaml"
WATCHED = (keys.GOALS, keys.MOTORS, keys.MODULE, keys.FIELD_STATE, keys.TURN_PHASE, keys.GO_HOME_PHASE, keys.POSE)


def decisions(tree: Path, field: str, seconds: float) -> list[tuple]:
    sim = Simulation(load_field(FIELDS_DIR / field), tree, rate=100.0, seed=0)
    out = []
    for _ in range(int(seconds * sim.rate)):
        sim.step()
        out.append(tuple(sim.runner.get(k) for k in WATCHED))
    sim.close()
    return out


def test_the_older_form_still_loads_and_is_the_longer() -> None:
    old, new = load_tree(OLD), load_tree(FIELD_MISSION)
    assert {p.name for p in old.files} >= {"field_picking.yaml", "field_go_home.yaml"}
    assert len(list(old.root.iterate())) > len(list(new.root.iterate()))


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_the_switch_form_decides_as_the_older_form() -> None:
    # short_mission.yaml (the default field): a turn round a crate, the basket full from 60 s, a trip home
    # stopped by a person in the lane, and back at 185 s.
    old, new = decisions(OLD, str(SHORT_MISSION), 190.0), decisions(FIELD_MISSION, str(SHORT_MISSION), 190.0)
    assert {d[2] for d in new} >= {"Picking", "GoHome"} and {d[4] for d in new} >= {"CROSS", "ENTER"}
    assert "BACK" in {d[5] for d in new}
    first = next((i for i, (a, b) in enumerate(zip(old, new)) if a != b), None)
    assert first is None, f"tick {first}: {old[first]} != {new[first]}"
