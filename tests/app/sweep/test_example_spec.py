"""The shipped example spec is a valid spec (the docs' specs: tests/docs/ runs their blocks)."""

from __future__ import annotations

from pathlib import Path

from rowpilot.app.sweep.spec import load_spec

REPO = Path(__file__).resolve().parents[3]


def test_the_shipped_example_spec():
    spec = load_spec(REPO / "sweeps" / "example.yaml")
    assert len(spec.runs) == 2 * 2 * 5
    assert {r.field for r in spec.runs} == {"../sim/fields/default.yaml", "../sim/fields/plants.yaml"}
    assert {r.tree for r in spec.runs} == {"../trees/mission.yaml", "../trees/mission_headland.yaml"}
