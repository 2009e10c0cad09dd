"""The README's sweep spec and the shipped example spec are valid specs."""

from __future__ import annotations

import re
from pathlib import Path

from rowpilot.app.sweep.spec import load_spec

REPO = Path(__file__).resolve().parents[3]


def test_the_shipped_example_spec():
    spec = load_spec(REPO / "sweeps" / "example.yaml")
    assert len(spec.runs) == 2 * 2 * 5
    assert {r.field for r in spec.runs} == {"../sim/fields/default.yaml", "../sim/fields/plants.yaml"}
    assert {r.tree for r in spec.runs} == {"../trees/mission.yaml", "../trees/mission_headland.yaml"}


def test_the_readme_spec(tmp_path: Path):
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    section = readme.split("\n## Sweeps\n", 1)[1]
    block = re.search(r"```yaml\n(.*?)```", section, re.S).group(1)
    for folder in ("sim", "trees"):
        (tmp_path / folder).symlink_to(REPO / folder)
    (tmp_path / "sweeps").mkdir()
    (tmp_path / "sweeps" / "study.yaml").write_text(block)
    spec = load_spec(tmp_path / "sweeps" / "study.yaml")
    assert len(spec.runs) == 720  # as the README counts them
    assert list(spec.overrides) == ["GoalHandler.side_goal", "Mission/MotorsOut.speed_multiplier", "initial.next_turn"]
