"""A tree's ``robot:``: one model of the robot, declared once, read with file:line:col errors, given to every leaf."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel
from rowpilot.trees import TREES_DIR, load_tree
from rowpilot.trees.registry import builtin_leaf_types
from rowpilot.core.yamlfile import FileError

TREE = """
robot:
  length: 0.8
  command: {neutral: 94, deadband: null}
  goals: {speed_multiplier: 0.3}
tree:
  sequence: Drive
  children:
    - leaf: ObstacleStop
    - leaf: MotorsOut
"""


def write(tmp_path: Path, text: str, name: str = "t.yaml") -> Path:
    p = tmp_path / name
    p.write_text(textwrap.dedent(text).lstrip("\n"))
    return p


def test_the_defaults_are_the_original_tank() -> None:
    r = DEFAULT_ROBOT
    assert (r.length, r.width, r.track_width, r.tread_speed) == (0.60, 0.50, 0.40, 0.5)
    assert (r.command.neutral, r.command.span, r.command.deadband, r.command.stop) == (95, 70, (90, 95), 90)
    assert (r.speed_per_forward, r.rate_per_turning) == (0.175, 1.25)  # bit for bit the constants of old
    assert load_tree(TREES_DIR / "mission.yaml").robot == DEFAULT_ROBOT


def test_a_section_overrides_the_fields_it_names_and_every_leaf_reads_it(tmp_path: Path) -> None:
    loaded = load_tree(write(tmp_path, TREE))
    robot = loaded.robot
    assert robot.length == 0.8 and robot.width == 0.5 and robot.command.neutral == 94 and robot.command.deadband is None
    stop, motors = [n for n in loaded.root.iterate() if not n.children]
    assert stop.front == 0.4 and motors.center == 94 and motors.speed_multiplier == 0.3
    assert stop.speed_per_forward == pytest.approx(0.15)  # 0.3 x 0.5 m/s: the motion model follows the mapping


def test_a_robot_file_the_tree_names(tmp_path: Path) -> None:
    write(tmp_path, "width: 0.7\ntrack_width: 0.5\n", "tank.yaml")
    loaded = load_tree(write(tmp_path, TREE.replace("robot:\n  length: 0.8\n  command: {neutral: 94, deadband: null}\n"
                                                     "  goals: {speed_multiplier: 0.3}\n", "robot: tank.yaml\n")))
    assert loaded.robot == RobotModel(width=0.7, track_width=0.5)


@pytest.mark.parametrize("section, line, col, message", [
    ("robot:\n  lenght: 0.7\n", 2, 3, "unknown field 'lenght'.*did you mean 'length'"),
    ("robot:\n  command: {stop: 90.5}\n", 2, 19, "'command.stop' must be a whole number"),
    ("robot:\n  goals: {turn_gain: fast}\n", 2, 22, "'goals.turn_gain' must be a number, not 'fast'"),
    ("robot:\n  command: {deadband: [95]}\n", 2, 23, r"'command.deadband' is \[low, high\]"),
    ("robot:\n  width: 0.3\n", 2, 3, "robot.track_width 0.4 is wider than the footprint's width 0.3"),
    ("robot:\n  track_width: 0.6\n", 2, 16, "robot.track_width 0.6 is wider"),
    ("robot:\n  lidar: {offset: 0.2}\n", 2, 19, r"'lidar.offset' is \[ahead, left\], two numbers"),
    ("robot:\n  lidar: {yaw: 270}\n", 2, 16, r"robot.lidar.yaw must be in -180 .. 180 degrees, not 270"),
    ("robot:\n  lidar: {offset: [2.0, 0]}\n", 2, 19, r"robot.lidar.offset \[2.0, 0.0\] puts the sensor off the robot"),
    ("robot: [0.6]\n", 1, 8, "'robot' must be a mapping"),
    ("robot: nowhere.yaml\n", 1, 8, "no such robot file: nowhere.yaml"),
])
def test_a_mistake_is_a_file_line_col_error(tmp_path: Path, section: str, line: int, col: int, message: str) -> None:
    p = write(tmp_path, section + "tree: {leaf: MotorsOut}\n")
    with pytest.raises(FileError, match=rf"^{p}:{line}:{col}: {message}"):
        load_tree(p)


def test_an_included_tree_uses_the_mission_s_robot_and_declares_none(tmp_path: Path) -> None:
    write(tmp_path, "robot: {length: 0.7}\ntree: {leaf: ObstacleStop}\n", "inner.yaml")
    p = write(tmp_path, "tree: {sequence: S, children: [{subtree: inner.yaml}]}\n")
    with pytest.raises(FileError, match=r"inner\.yaml:1:1: 'robot:' is the mission's: declare it in the top tree file"):
        load_tree(p)
    write(tmp_path, "tree: {leaf: ObstacleStop}\n", "inner.yaml")
    p = write(tmp_path, "robot: {length: 0.7}\ntree: {sequence: S, children: [{subtree: inner.yaml}]}\n")
    [stop] = [n for n in load_tree(p).root.iterate() if not n.children]
    assert stop.front == 0.35


def test_robot_is_no_leaf_parameter() -> None:
    for lt in builtin_leaf_types().values():
        assert "robot" not in lt.params
    assert builtin_leaf_types()["ObstacleStop"].takes_robot and not builtin_leaf_types()["Set"].takes_robot


def test_the_schema_describes_every_robot_field(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    robot = schema["properties"]["robot"]["anyOf"][1]["properties"]
    assert robot["length"]["default"] == 0.6 and "(m)" in robot["length"]["description"]
    assert robot["command"]["properties"]["stop"]["type"] == "integer"


def test_the_lidar_mount_reaches_the_leaves_that_place_returns(tmp_path: Path) -> None:
    p = write(tmp_path, """
        robot: {lidar: {offset: [0.2, -0.05], yaw: 180}}
        tree:
          sequence: Sense
          children:
            - leaf: ScanPoints
            - leaf: FollowRoute
        """)
    loaded = load_tree(p)
    assert loaded.robot.lidar.offset == (0.2, -0.05) and loaded.robot.lidar.yaw == 180.0
    scan, route = list(loaded.root.children)
    for at in (scan.at, route.way.at):
        assert (at.ahead, at.left) == (0.2, -0.05)
        assert at.cos[0] == pytest.approx(-1.0) and at.sin[90] == pytest.approx(-1.0)


def test_a_robot_base_is_what_the_tree_s_robot_changes(tmp_path: Path) -> None:
    # the simulator builds the tree on its robot's geometry; the tree's own robot: wins where it names a field
    from rowpilot.core.yamlfile import Where

    p = write(tmp_path, TREE)
    base = ({"length": 0.7, "lidar.yaw": 90.0}, Where("field.yaml", 1, 1))
    loaded = load_tree(p, robot_base=base)
    assert loaded.robot.length == 0.8  # the tree's
    assert loaded.robot.lidar.yaw == 90.0 and loaded.robot.goals.speed_multiplier == 0.3
    assert loaded.robot_base == {"length": 0.7, "lidar.yaw": 90.0}
    assert load_tree(p).robot.lidar.yaw == 0.0
