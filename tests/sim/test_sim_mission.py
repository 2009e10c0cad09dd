"""End to end: the shipped mission.yaml, the original algorithm and constants, in the default field."""

from __future__ import annotations

import pytest

from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import MISSION


@pytest.fixture(scope="module")
def mission_run() -> dict:
    sim = Simulation(load_field(DEFAULT_FIELD), MISSION, rate=100.0, seed=0)
    return sim.run(90.0)  # past the first row end (54.7 s) and the collision that ends the mission's field work (56.5 s)


@pytest.mark.slow
def test_the_mission_follows_the_first_aisle(mission_run: dict) -> None:
    # What the original does well, measured: it holds the aisle centre line.
    r = mission_run
    assert r["cross_track_interior_cm"]["rms"] < 2.0
    assert r["collision_list"] and r["collision_list"][0]["x"] > 9.0  # not before the row end


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason=(
        "measured: the original algorithm follows aisle 0 (interior cross-track RMS 0.9 cm) but cannot make a "
        "headland turn. At the row end the side-front windows run off one LIDAR part-turn apart, the robot "
        "swerves, a brief 'in a row' while pivoting flips the serpentine (rows picked 1 at 54.7 s) and it "
        "collides with the plant line of bed 0 at (9.74, 0.08) at 56.5 s, before the bed end; seed 0, "
        "default field, 100 Hz. Every seed, rotation sense, acceleration limit and skid tried fails alike."
    ),
)
def test_the_mission_drives_two_aisles_and_a_headland_turn_without_collision(mission_run: dict) -> None:
    r = mission_run
    assert r["aisles_completed"] >= 2
    assert r["headland_turns_completed"] >= 1
    assert r["collisions"] == 0
