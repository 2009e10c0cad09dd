"""End to end: the field mission (trees/field_mission.yaml) drives every aisle of fields it was not tuned on.

The targets of issue 8: every aisle, no contact, never off the field, interior
cross-track RMS at most 3 cm, stopped in a headland after the last aisle.
Each run stops once the mission has reached the field's end.
"""

from __future__ import annotations

import dataclasses

import pytest

from rowpilot.core import keys
from rowpilot.sim.field import FIELDS_DIR, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import FIELD_MISSION

VARIANTS = FIELDS_DIR / "variants"


def run_to_the_end(field: str, seed: int = 0, limit: float = 900.0) -> dict:
    # Navigation only: the field's flag schedule (default.yaml's basketFull from 150 to 250 s) would send
    # the robot home and back; GoHome has its own end-to-end tests (test_sim_go_home.py).
    sim = Simulation(dataclasses.replace(load_field(FIELDS_DIR / field), flags=()), FIELD_MISSION, rate=100.0, seed=seed)
    result = sim.run(limit, on_tick=lambda s: s.runner.get(keys.FIELD_STATE) == "END")
    sim.close()
    return result


def assert_the_job_is_done(r: dict) -> None:
    assert r["aisles_completed"] == r["aisles"], r["aisle_runs"]
    assert r["headland_turns_completed"] == r["aisles"] - 1
    assert r["rows_picked"] == r["aisles"]  # the tree's own count: a row picked is an aisle driven to its end
    assert r["collisions"] == 0, r["collision_list"]
    assert r["left_field"] is None
    assert r["cross_track_interior_cm"]["rms"] <= 3.0
    assert r["final_pose"]["region"].startswith("headland")


@pytest.mark.slow
@pytest.mark.timeout(1200)
@pytest.mark.parametrize("field", [
    # default.yaml and variants/nav_crate_headland.yaml: the scenarios field/whole_field and
    # field/crate_in_headland run them, with these checks among their expectations (one run each, not two);
    # variants/nav_post_aisle.yaml (a post in an aisle, a person crossing one): the post test below runs it
    # to the end with these checks.
    # 529 single plants, gaps, a post in the far headland: it once stopped for good at an aisle's mouth
    # (ObstacleStop took the bed end in a straight strip for an obstacle, and the tight arc back for a contact).
    "plants.yaml",
    "variants/nav_single_plants.yaml",  # single plants, 10 % missing, gaps of 1-2.5 m
    "variants/nav_tank_worst.yaml",  # 0.75 m aisles, 1.5 m headlands, accel 0.5, slip 0.1, skid 1.5
    "variants/nav_aisle_110.yaml",
])
def test_every_aisle_no_contact_never_off_the_field(field: str) -> None:
    assert_the_job_is_done(run_to_the_end(field))


def test_put_down_off_centre_and_askew_it_steers_into_the_aisle_without_contact() -> None:
    # 10 cm left of the middle, turned 10 degrees towards the left line: the straight strip ahead holds that
    # line 5 cm from the front, but the arc the row follower asks steers away from it.
    field = dataclasses.replace(load_field(VARIANTS / "home_start_off.yaml"), flags=())
    sim = Simulation(field, FIELD_MISSION, rate=100.0, seed=0)
    r = sim.run(15.0)
    st = sim.world.tank.state
    sim.close()
    assert r["collisions"] == 0, r["collision_list"]
    assert st.x > 2.0  # it drove on (1.5 m and more)
    assert abs(st.y) < 0.03 and abs(st.heading) < 0.03  # on the aisle's middle, along it


@pytest.mark.slow
@pytest.mark.timeout(1200)
def test_it_stops_short_of_the_post_waits_and_goes_on() -> None:
    # The post stands at (5.0, -1.7), r 0.05, on aisle 1's centre line until 150 s; aisle 1 is driven towards -x.
    sim = Simulation(load_field(VARIANTS / "nav_post_aisle.yaml"), FIELD_MISSION, rate=100.0, seed=1)
    gaps = []

    def watch(s: Simulation) -> bool:
        st = s.world.tank.state
        if s.world.time < 150.0 and abs(st.y + 1.7) < 0.3 and st.x > 5.0:
            gaps.append((st.x - 0.3) - 5.05)  # the footprint's front (0.30 m ahead) to the post
        return s.runner.get(keys.FIELD_STATE) == "END"

    r = sim.run(900.0, on_tick=watch)
    sim.close()
    assert_the_job_is_done(r)
    assert gaps and 0.2 <= min(gaps) < 0.4  # it stopped, at least 0.2 m short
