"""The field's end (issues 19 and 20): the field mission never stands short of it without a word.

- Seed 4 of the real-fields sweep (``sim/fields/generators/realistic.yaml``, drawn here from the
  shipped spec): a crate over a bed end, in line with a plant line, made the row seem to end a metre
  late; the turn measured the bed ends from the crate, did not see the next aisle and declared the
  field's end after 2 of 8 aisles, motors at rest, nothing said. Now the turn's frame takes the bed
  end the localiser knows; the crate stands in the headland lane with no room to pass, so the robot
  calls for help (the recovery's reason), and once the operator has taken the crate away it picks
  every aisle and says it is done.
- ``nav_single_plants`` seed 1 (issue 19): standing while it pivoted towards its lane, the turn
  counted 20 scans without seeing the sparse next line 2 m away and declared the field's end after
  4 of 6 aisles. Now only a robot that moves along the headland votes: every aisle.
"""

from __future__ import annotations

import pytest

from rowpilot.app.sessions.sim import Simulation
from rowpilot.app.sessions.until_done import UntilDone
from rowpilot.sim.field import FIELDS_DIR, load_field
from rowpilot.sim.generate import generated_field, load_generator
from rowpilot.trees import FIELD_MISSION

pytestmark = pytest.mark.slow

SPEC = FIELDS_DIR / "generators" / "realistic.yaml"


@pytest.mark.timeout(900)
def test_real_fields_seed_4_calls_for_help_at_the_crate_then_picks_every_aisle() -> None:
    field = generated_field(load_generator(SPEC), 4)
    assert field.bed_count - 1 == 8 and len(field.obstacles) == 1  # the field of the issue: 8 aisles, the crate
    sim = Simulation(field, FIELD_MISSION, seed=4, operator=60.0)
    result = sim.run(field.duration, on_tick=UntilDone())
    sim.close()
    calls = result["interventions"]
    # Which of the two: a call for help, with its reason, before the field's end was claimed.
    assert [c["reason"] for c in calls] == ["stopped by an obstacle: no way past"]
    assert calls[0]["resolved_s"] == pytest.approx(60.0, abs=0.5)
    assert [a["action"] for a in result["operator"]] == ["removed"]
    assert result["aisles_covered"] == 8 and result["collisions"] == 0
    assert result["mission_end"]["state"] == "END" and result["mission_end"]["said"].startswith("done")


@pytest.mark.timeout(600)
def test_nav_single_plants_seed_1_finds_every_aisle() -> None:
    field = load_field(FIELDS_DIR / "variants" / "nav_single_plants.yaml")
    sim = Simulation(field, FIELD_MISSION, seed=1)
    result = sim.run(field.duration, on_tick=UntilDone())
    sim.close()
    assert result["aisles_covered"] == 6 and result["collisions"] == 0
    # Started in the outer aisle 0: shown so by open ground beyond its outer bed, no trip back.
    assert result["interventions"] == [] and result["mission_end"]["said"] == (
        "done: at the field's end after 6 aisles (the field's end on the side turned to after 6 aisles; the start "
        "aisle an outer one (open ground seen beyond its outer bed))")
