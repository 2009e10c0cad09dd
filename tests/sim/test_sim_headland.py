"""End to end: the opt-in mission_headland.yaml turns at the row ends of the default field."""

from __future__ import annotations

import pytest

from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import TREES_DIR

TREE = TREES_DIR / "mission_headland.yaml"


def run(seed: int, rate: float, seconds: float) -> dict:
    return Simulation(load_field(DEFAULT_FIELD), TREE, rate=rate, seed=seed).run(seconds)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_two_aisles_and_a_headland_turn_without_collision(seed: int) -> None:
    # Aisle 1 ends at about 131 s; the basket fills at 150 s.
    r = run(seed, 100.0, 145.0)
    assert r["aisles_completed"] >= 2
    assert r["headland_turns_completed"] >= 1
    assert r["collisions"] == 0
    assert r["cross_track_interior_cm"]["rms"] < 2.0  # the original's row following, kept


@pytest.mark.slow
def test_at_50_hz_go_home_finishes_the_row_and_parks_in_the_headland() -> None:
    r = run(3, 50.0, 220.0)
    assert r["aisles_completed"] >= 3
    assert r["headland_turns_completed"] >= 2
    assert r["collisions"] == 0
    assert r["final_pose"]["region"] == "headland far"  # parked past the end of aisle 2
    assert r["module_seconds"]["GoHome"] > 60
