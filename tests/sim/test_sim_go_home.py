"""End to end (slow): the field mission goes home on a flag, stops within 0.3 m of home, and resumes
in the aisle it left, at the place it left, with no contact."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from rowpilot.sim.field import DEFAULT_FIELD, FIELDS_DIR, FlagWindow, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import load_tree

MISSION = Path(__file__).resolve().parents[2] / "trees" / "field_mission.yaml"
VARIANTS = FIELDS_DIR / "variants"


def run(field_path: Path, seed: int = 0, flags: tuple[FlagWindow, ...] | None = None,
        duration: float | None = None) -> dict:
    field = load_field(field_path)
    if flags is not None:
        field = dataclasses.replace(field, flags=flags)
    sim = Simulation(field, load_tree(MISSION), seed=seed)
    try:
        return sim.run(duration or field.duration or 300.0)
    finally:
        sim.close()


def check_episodes(r: dict, at_least: int = 1) -> None:
    eps = r["go_home_episodes"]
    assert len(eps) >= at_least, eps
    for e in eps:
        assert e["arrived_s"] is not None, e
        assert e["stop_error_m"] <= 0.3, e
        assert e["resumed_s"] is not None and e["resumed_aisle"] == e["from_aisle"], e
        assert e["resume_offset_m"] <= 0.3, e
    assert r["collisions"] == 0, r["collision_list"]
    assert r["left_field"] is None


@pytest.mark.slow
@pytest.mark.timeout(1500)
def test_default_field_basket_full_in_aisle_1() -> None:
    # aisle 1 is driven towards home's headland: out forward, home beside it, back in reversing.
    r = run(DEFAULT_FIELD, flags=(FlagWindow("basketFull", 90.0, 190.0),), duration=300.0)
    check_episodes(r)
    assert r["rows_picked"] >= 1


@pytest.mark.slow
@pytest.mark.timeout(1500)
@pytest.mark.parametrize("name", [
    "home_beds_3.yaml", "home_aisle_110.yaml",
    "home_start_off.yaml",  # put down 10 cm / 10 degrees off: once never moved (its first arc taken for a contact)
])
def test_variants(name: str) -> None:
    check_episodes(run(VARIANTS / name))


# `rowpilot sim` as the README's first command runs it (default.yaml's own schedule: home from aisle 2 and back,
# then every aisle) is scenarios/field/whole_field.scenario.yaml: the same run, with batteryLow after the field's end.
