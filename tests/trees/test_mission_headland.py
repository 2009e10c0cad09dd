"""The opt-in headland mission's tree files: they validate, load, and leave the shipped files alone."""

from __future__ import annotations

import subprocess
import sys

import pytest

from rowpilot.core import keys
from rowpilot.trees import TREES_DIR, load_tree

FILES = ("mission_headland.yaml", "picking_headland.yaml", "go_home_headland.yaml", "headland_rows.yaml")


def test_rowpilot_validate_accepts_the_headland_files() -> None:
    r = subprocess.run([sys.executable, "-m", "rowpilot", "validate", *(str(TREES_DIR / f) for f in FILES)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    for f in FILES:
        assert f"{f}: ok" in r.stdout


def test_the_headland_mission_keeps_the_original_row_following_and_idle() -> None:
    loaded = load_tree(TREES_DIR / "mission_headland.yaml")
    assert [c.name for c in loaded.root.children] == ["Decide or stop", "MotorsOut"]
    decide = loaded.root.children[0].children[0]
    assert [c.name for c in decide.children] == ["LidarIn", "FlagsIn", "GoalHandler", "Module"]
    assert [c.name for c in decide.children[3].children] == ["Idle", "GoHome", "Picking"]
    assert TREES_DIR / "idle.yaml" in loaded.files  # the original Idle, unchanged
    assert TREES_DIR / "picking.yaml" not in loaded.files and TREES_DIR / "go_home.yaml" not in loaded.files
    assert loaded.initial[keys.HEADLAND_STATE] == "FOLLOW"
    assert loaded.initial[keys.NEXT_TURN] == 1


@pytest.mark.parametrize("name", ["mission.yaml", "picking.yaml", "go_home.yaml"])
def test_the_shipped_mission_does_not_use_the_headland_leaves(name: str) -> None:
    text = (TREES_DIR / name).read_text()
    for leaf in ("TableBeyond", "FollowLines", "ArcGoals", "PhaseTimer", "headland_rows", "headland/state"):
        assert leaf not in text
