"""Overrides: a leaf parameter or an initial value set for one run, checked as if written in the tree file."""

from __future__ import annotations

from pathlib import Path

import pytest

from rowpilot.app.sweep.overrides import build_tree, initial_override, leaf_names, leaf_override
from rowpilot.trees import MISSION, TREES_DIR, load_tree
from rowpilot.core.yamlfile import FileError, Where

AT = Where("spec.yaml", 7, 3)
HEADLAND = TREES_DIR / "mission_headland.yaml"


def leaves(loaded, name):
    return [n for n in loaded.root.iterate() if n.name == name]


def test_a_leaf_parameter_by_node_name():
    loaded = build_tree(MISSION, {leaf_override("GoalHandler.side_goal", AT): 400})
    [goals] = leaves(loaded, "GoalHandler")
    assert goals.side_goal == 400
    [plain] = leaves(load_tree(MISSION), "GoalHandler")
    assert plain.side_goal == 450  # the original's constant, untouched by the override of another build


def test_a_path_picks_one_leaf_and_a_type_picks_all():
    names = leaf_names(MISSION)
    in_rows = [p for p in names if p.endswith("/In row?")]
    assert len(in_rows) == 3  # Picking's two and GoHome's
    loaded = build_tree(MISSION, {leaf_override("STRAIGHT/unless In row?/In row?.threshold", AT): 1500})
    thresholds = [n.threshold for n in leaves(loaded, "In row?")]
    assert sorted(thresholds) == [1500, 2000, 2000]
    loaded = build_tree(MISSION, {leaf_override("InRow.threshold", AT): 1500})
    assert [n.threshold for n in leaves(loaded, "In row?")] == [1500] * 3


def test_a_float_parameter_takes_an_integer_and_an_initial_value_is_set():
    loaded = build_tree(HEADLAND, {leaf_override("GoalHandler.lateral_sensitivity", AT): 3,
                                   initial_override("next_turn", AT): -1})
    [goals] = leaves(loaded, "GoalHandler")
    [plain] = leaves(load_tree(HEADLAND), "GoalHandler")
    assert goals.k_turn == pytest.approx(plain.k_turn * 3 / 4)  # lateral_sensitivity 4.0 -> 3
    assert loaded.initial["/next_turn"] == -1 and loaded.initial["/initial_turn"] == 1


def test_the_same_override_changes_the_run(tmp_path: Path):
    """A parameter that matters changes what the simulated robot does (so it reached the leaf that ran)."""
    from rowpilot.sim.field import load_field
    from rowpilot.app.sessions.sim import Simulation

    def distance(settings):
        sim = Simulation(load_field(), build_tree(MISSION, settings), seed=0)
        result = sim.run(4.0)
        sim.close()
        return result["distance_m"]

    slow = distance({leaf_override("robot.goals.speed_multiplier", AT): 0.175})
    assert 0.4 < slow / distance({}) < 0.6


def test_a_robot_field_is_set_for_every_leaf_that_reads_the_model():
    loaded = build_tree(TREES_DIR / "field_mission.yaml", {leaf_override("robot.length", AT): 0.8})
    assert loaded.robot.length == 0.8
    [stop] = leaves(loaded, "Obstacle stop")
    assert stop.front == 0.4  # the footprint's front edge moved with the model
    with pytest.raises(FileError, match=r"^spec\.yaml:7:3: robot\.goals\.speed_multiplier must be in \(0, 1\], not 1\.5"):
        build_tree(MISSION, {leaf_override("robot.goals.speed_multiplier", AT): 1.5})
    with pytest.raises(FileError, match=r"^spec\.yaml:7:3: robot\.goal\.speed_multiplier: no field 'goal'.*did you mean 'goals'"):
        build_tree(MISSION, {leaf_override("robot.goal.speed_multiplier", AT): 0.3})


def test_a_leaf_parameter_that_became_the_robot_model_s_sets_the_model():
    loaded = build_tree(TREES_DIR / "field_mission.yaml", {leaf_override("Act/MotorsOut.speed_multiplier", AT): 0.3})
    assert loaded.robot.goals.speed_multiplier == 0.3
    [stop] = leaves(loaded, "Obstacle stop")
    assert stop.speed_per_forward == pytest.approx(0.15)  # every leaf's motion model, not MotorsOut's alone
    with pytest.raises(FileError, match=r"has no parameter 'speed_multiplyer'; its parameters: sink, stop_on"):
        build_tree(MISSION, {leaf_override("MotorsOut.speed_multiplyer", AT): 0.3})
