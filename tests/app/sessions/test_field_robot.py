"""app/sessions/field_robot.py: the mission's robot model built on the simulated robot's geometry (footprint, LIDAR mount)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.app.sessions.field_robot import mismatches, robot_base
from rowpilot.app.sessions.sim import Simulation
from rowpilot.app.testing.scenario import load_scenario
from rowpilot.sim.field import DEFAULT_FIELD, FIELDS_DIR, Field, load_field
from rowpilot.trees import FIELD_MISSION, load_tree

BACKWARDS_AHEAD = """
lidar:
  offset: [0.2, 0.0]   # 0.2 m ahead of the turning centre
  yaw: 180             # its angle 0 facing backwards
  rotation: cw
"""


def mounted(lidar: dict) -> Field:
    field = load_field(DEFAULT_FIELD)
    return dataclasses.replace(field, lidar=dataclasses.replace(field.lidar, **lidar))


def test_no_shipped_field_changes_the_mission_s_model() -> None:
    fields = [DEFAULT_FIELD, *sorted(FIELDS_DIR.glob("*.yaml")), *sorted((FIELDS_DIR / "variants").glob("*.yaml"))]
    assert len(fields) > 30
    assert [f.name for f in fields if robot_base(load_field(f)) is not None] == []


def test_the_field_s_geometry_is_what_differs_from_the_original_tank() -> None:
    field = load_field(DEFAULT_FIELD)
    field = dataclasses.replace(field, robot=dataclasses.replace(field.robot, length=0.8, slip=0.1, tread_speed=0.6),
                                lidar=dataclasses.replace(field.lidar, offset=(0.2, 0.0), yaw=-90.0, noise=0.02))
    base = robot_base(field)
    assert base is not None
    # the slip, the treads' true speed and the noise are the world's: the mission copes with them
    assert base[0] == {"length": 0.8, "lidar.offset": [0.2, 0.0], "lidar.yaw": -90.0}


def test_the_simulation_builds_the_tree_on_the_field_s_lidar_mount() -> None:
    sim = Simulation(mounted({"offset": (0.2, 0.0), "yaw": 180.0}), FIELD_MISSION)
    try:
        assert sim.runner.loaded.robot.lidar.offset == (0.2, 0.0) and sim.runner.loaded.robot.lidar.yaw == 180.0
        scan = next(n for n in sim.runner.root.iterate() if type(n).__name__ == "ScanPoints")
        assert scan.at.ahead == 0.2 and scan.at.cos[0] == pytest.approx(-1.0)
    finally:
        sim.close()


def test_a_tree_built_for_another_robot_is_refused() -> None:
    with pytest.raises(ValueError, match="robot geometry.*lidar.yaw"):
        Simulation(mounted({"yaw": 90.0}), load_tree(FIELD_MISSION))


@pytest.mark.slow
def test_a_lidar_ahead_facing_backwards_drives_the_first_aisle_and_turns(tmp_path: Path) -> None:
    # issue 20: with the LIDAR 0.20 m ahead the turn ended 0.21 m short and stood at a bed end; with it
    # facing backwards as well the mission, reading it as at the centre, drove into the plants at once
    field = tmp_path / "mounted.yaml"
    field.write_text(_with_lidar(DEFAULT_FIELD.read_text(), BACKWARDS_AHEAD))
    metrics = tmp_path / "m.json"
    assert main(["sim", str(field), "--duration", "110", "--metrics", str(metrics), "--quiet"]) == 0
    m = json.loads(metrics.read_text())
    assert m["collisions"] == 0 and m["aisles_completed"] >= 1 and m["headland_turns_completed"] >= 1


def test_a_replay_of_a_mounted_run_builds_the_same_leaves(tmp_path: Path) -> None:
    field = tmp_path / "mounted.yaml"
    field.write_text(_with_lidar(DEFAULT_FIELD.read_text(), BACKWARDS_AHEAD))
    cap, trace, again = tmp_path / "c.jsonl", tmp_path / "t.jsonl", tmp_path / "t2.jsonl"
    assert main(["sim", str(field), "--duration", "8", "--record", str(cap), "--trace", str(trace), "--quiet"]) == 0
    first = json.loads(cap.read_text().splitlines()[0])
    assert first["robot"] == {"lidar.offset": [0.2, 0.0], "lidar.yaw": 180.0}
    assert main(["replay", str(cap), "--trace", str(again)]) == 0
    assert again.read_text() == trace.read_text()


def test_a_replay_with_a_tree_named_or_in_a_scenario_builds_on_the_capture_s_robot(tmp_path: Path) -> None:
    # The capture's first line records the robot the mission was built on; a replay given --tree, and a
    # scenario that replays the capture, built the tree on the original tank (leaves reading the LIDAR as
    # at the centre, facing forwards): another trace.
    field = tmp_path / "mounted.yaml"
    field.write_text(_with_lidar(DEFAULT_FIELD.read_text(), BACKWARDS_AHEAD))
    cap, trace, again = tmp_path / "c.jsonl", tmp_path / "t.jsonl", tmp_path / "t2.jsonl"
    assert main(["sim", str(field), "--duration", "8", "--record", str(cap), "--trace", str(trace), "--quiet"]) == 0
    assert main(["replay", str(cap), "--tree", str(FIELD_MISSION), "--trace", str(again)]) == 0
    assert again.read_text() == trace.read_text()
    scenario = tmp_path / "replayed.yaml"
    scenario.write_text(f"scenario: the mounted run replayed\nworld: {{capture: c.jsonl}}\ntree: {FIELD_MISSION}\n"
                        "expect:\n  - at_end: field/state == FOLLOW\n")
    _, loaded = load_scenario(scenario)
    assert loaded.robot_base == {"lidar.offset": [0.2, 0.0], "lidar.yaw": 180.0}
    assert loaded.robot.lidar.yaw == 180.0


def _with_lidar(text: str, lidar: str) -> str:
    """The field file with its ``lidar:`` section's mount and spin replaced by ``lidar``'s."""
    out, skip = [], False
    for line in text.splitlines():
        if line.startswith("lidar:"):
            skip = True
            out.append(line)
            out += [ln for ln in lidar.strip().splitlines()[1:]]
            continue
        if skip and line.startswith("  ") and line.split(":")[0].strip() in ("offset", "yaw", "rotation"):
            continue
        if skip and not line.startswith("  "):
            skip = False
        out.append(line)
    return "\n".join(out) + "\n"


def test_a_tree_whose_robot_says_otherwise_is_warned_of(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    field = tmp_path / "mounted.yaml"
    field.write_text(_with_lidar(DEFAULT_FIELD.read_text(), BACKWARDS_AHEAD))
    tree = tmp_path / "t.yaml"
    tree.write_text("robot: {lidar: {yaw: 0.0}}\ntree: {subtree: " + str(FIELD_MISSION) + "}\n")
    loaded = load_tree(tree, robot_base=robot_base(load_field(field)))
    assert loaded.robot.lidar.yaw == 0.0 and loaded.robot.lidar.offset == (0.2, 0.0)  # the tree's word wins
    assert mismatches(loaded.robot, load_field(field)) == ["lidar.yaw 0.0 (the field's 180.0)"]
    assert main(["sim", str(field), "--tree", str(tree), "--duration", "1"]) == 0
    assert "warning                the tree's robot: assumes lidar.yaw 0.0 (the field's 180.0)" in capsys.readouterr().out
    assert mismatches(load_tree(FIELD_MISSION).robot, load_field(DEFAULT_FIELD)) == []


def test_the_robots_generator_draws_robots_the_mission_s_model_takes() -> None:
    # sim/fields/generators/robots.yaml: every robot it draws is a sound model (treads within the footprint,
    # the LIDAR on the robot), so no run of sweeps/robots.yaml is refused
    from rowpilot.core.yamlfile import loads
    from rowpilot.sim.field import field_from_dict
    from rowpilot.sim.generate import field_text, load_generator
    from rowpilot.trees.robot_file import apply_overrides
    from rowpilot.estimation.robot import DEFAULT_ROBOT

    spec = load_generator(FIELDS_DIR / "generators" / "robots.yaml")
    yaws = []
    for n in range(1000, 1060):
        base = robot_base(field_from_dict(loads(field_text(spec, n), f"robots-{n}.yaml")))
        assert base is not None
        model = apply_overrides(DEFAULT_ROBOT, *base)
        yaws.append(model.lidar.yaw)
    assert min(yaws) < -90 and max(yaws) > 90  # the LIDAR turned every way
