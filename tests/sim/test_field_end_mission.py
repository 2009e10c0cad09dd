"""The field's end (issues 19 and 20): the field mission never stands short of it without a word.

- Seed 4 of the real-fields sweep (``sim/fields/generators/realistic.yaml``, drawn here from the
  shipped spec): a crate over a bed end, in line with a plant line, made the row seem to end a metre
  late; the turn measured the bed ends from the crate, did not see the next aisle and declared the
  field's end after 2 of 8 aisles, motors at rest, nothing said. Now the turn's frame takes the bed
  end the localiser knows. The crate stands in the headland lane (about 0.44 m from the bed ends, 0.73 m
  from the headland's edge at 1.76 m): it used to end in a call for help, the detour's room being a
  1.5 m constant and then the pivot beside it sliding off line. With the field's headland declared,
  a narrow gap passed in its middle and the pivot closed on the scans, the robot passes outside it
  (0.11 m either side of its 0.5 m) with no contact, and picks every aisle. The row follower still
  runs on beside the crate to the headland's edge: the field watch stops it there and calls.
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
def test_real_fields_seed_4_passes_the_crate_in_the_headland_and_picks_every_aisle() -> None:
    field = generated_field(load_generator(SPEC), 4)
    assert field.bed_count - 1 == 8 and len(field.obstacles) == 1  # the field of the issue: 8 aisles, the crate
    assert field.headland == pytest.approx(1.762)  # room outside the crate: 0.73 m for the 0.5 m robot
    sim = Simulation(field, FIELD_MISSION, seed=4, operator=60.0)
    result = sim.run(field.duration, on_tick=UntilDone())
    sim.close()
    # The crate in line with a plant line past the bed end is no bed (estimation/plantlines.aisle): the row
    # ends at the bed end, the turn passes the crate in the narrow way outside it, and no call is needed
    # (the row once seemed to end past the crate: the robot drove out beside it until the field watch
    # called "beyond the field's known edge"; before that, it passed outside the crate unsaid).
    assert result["interventions"] == []
    assert result["left_field"] is None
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
