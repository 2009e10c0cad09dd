"""trees/field_go_home.yaml after a call for help answered on the way: the route is planned afresh from where
the robot stands (the operator may have moved it), home still the goal out, the aisle left the goal back."""

from __future__ import annotations

import textwrap
from pathlib import Path

import py_trees
import pytest

from rowpilot.core import keys
from rowpilot.core.values import Goals
from rowpilot.estimation.localiser import Lattice, Pose
from rowpilot.estimation.route import plan_route
from rowpilot.trees import TREES_DIR, load_tree

from tests.support.blackboard import write_initial

STORAGE = py_trees.blackboard.Blackboard.storage
LAT = Lattice(aisle_width=0.9, pitch=1.7, x_lo=-0.5, x_hi=9.5)
LEFT = Pose(6.0, -1.7, 3.1416)  # where the robot left aisle 1, facing home's headland
HOME = Pose(-1.0, -3 * 1.7, 0.0)  # home_x -1.0, home_aisle 3


def go_home(tmp_path: Path, phase: str, route_from: Pose, goal: Pose) -> tuple[py_trees.trees.BehaviourTree, list[float]]:
    p = tmp_path / "go_home.yaml"
    p.write_text(textwrap.dedent(f"""
        initial: {{mission/help: null, mission/answers: 0}}
        tree: {{subtree: {TREES_DIR / 'field_go_home.yaml'}}}
        """))
    loaded = load_tree(p)
    write_initial(loaded)
    old = tuple(plan_route(route_from, goal, LAT, 0.7, goal_is_home=phase == "OUT"))
    STORAGE.update({keys.GO_HOME_PHASE: phase, keys.GO_HOME_ROUTE: old, keys.GO_HOME_LEG: 1,
                    keys.GO_HOME_LEFT: LEFT, keys.POSE_LATTICE: LAT, keys.HOME_X: -1.0, keys.HOME_AISLE: 3, keys.GOALS: Goals(0.0, 0.0),
                    keys.SCAN_TIME: 0.0, keys.OBSTACLE_BLOCKED: True, keys.FLAGS: frozenset({"basketFull"})})
    now = [0.0]
    tree = loaded.behaviour_tree()
    tree.setup(clock=lambda: now[0])
    return tree, now


def tick_for(tree: py_trees.trees.BehaviourTree, now: list[float], seconds: float) -> None:
    """``seconds`` of ticks with a new scan every 0.1 s."""
    for _ in range(int(seconds / 0.1 + 0.5)):
        tree.tick()
        now[0] = round(now[0] + 0.1, 6)
        STORAGE[keys.SCAN_TIME] = now[0]


@pytest.mark.parametrize("phase, goal", [("OUT", HOME), ("BACK", LEFT)])
def test_an_answer_on_the_way_plans_the_route_afresh_from_where_the_robot_stands(tmp_path: Path, phase: str,
                                                                                goal: Pose) -> None:
    tree, now = go_home(tmp_path, phase, Pose(-1.0, -1.7, -1.5708), goal)  # the route as planned at aisle 1's end
    moved = Pose(-1.0, -2.9, -1.5708)  # the operator took the robot past the obstacle in the lane
    STORAGE[keys.POSE] = moved
    tick_for(tree, now, 0.3)
    assert STORAGE[keys.GO_HOME_PHASE] == phase and STORAGE[keys.GO_HOME_LEG] == 1  # no answer: nothing re-planned
    STORAGE[keys.HELP_ANSWERS] += 1
    tick_for(tree, now, 0.6)
    afresh = tuple(plan_route(moved, goal, LAT, 0.7, goal_is_home=phase == "OUT"))
    assert STORAGE[keys.GO_HOME_ROUTE] == afresh and STORAGE[keys.GO_HOME_LEG] == 0
    assert STORAGE[keys.GO_HOME_LEFT] == LEFT  # the place to come back to is still the aisle it left
    assert STORAGE[keys.GO_HOME_PHASE] == phase and STORAGE[keys.HELP_JUDGED] == 1
