"""Field files: the packaged ones load, and every mistake is one ``file:line:col: message``."""

from __future__ import annotations

import subprocess
import sys

import pytest

from rowpilot.sim.field import DEFAULT_FIELD, FIELDS_DIR, load_field
from rowpilot.core.yamlfile import FileError

GOOD = """
beds: {count: 3, width: 0.8, length: 10.0}
aisle_width: 0.9
headland: 2.0
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
"""


def test_the_packaged_fields_load() -> None:
    names = sorted(p.name for p in FIELDS_DIR.glob("*.yaml"))
    assert "default.yaml" in names
    for name in names:
        load_field(FIELDS_DIR / name)
    assert load_field().name == load_field(DEFAULT_FIELD).name


def test_the_default_field() -> None:
    f = load_field(DEFAULT_FIELD)
    assert (f.bed_length, f.headland, f.aisle_width) == (10.0, 2.0, 0.9)
    assert len(f.aisles) >= 6
    ys = sorted({y for _, _, y in f.plant_lines()})
    for a in f.aisles:  # each aisle centre line 450 mm from the plant line on either side
        assert min(abs(a.y - y) for y in ys if y > a.y) == pytest.approx(0.45)
        assert min(abs(a.y - y) for y in ys if y < a.y) == pytest.approx(0.45)
    assert f.aisle_at(*f.start[:2]) == 0


def test_plants_layout_gaps_and_missing(write_field) -> None:
    f = load_field(write_field(GOOD + """
plants:
  layout: plants
  spacing: 0.5
  radius: 0.1
  gaps: [{bed: 0, edge: lower, from: 2.0, to: 4.0}]
"""))
    lower0 = [(x, y) for x, y, r in f.circles.tolist() if y == pytest.approx(0.55)]
    assert len(lower0) == 20 - 4  # 20 plants, the 4 between 2 and 4 m gone
    assert all(not 2.0 <= x <= 4.0 for x, _ in lower0)
    edges = load_field(write_field(GOOD + "plants: {gaps: [{bed: 1, edge: upper, from: 3, to: 5}]}\n", "e.yaml"))
    assert len(edges.segments) == 3 * 2 + 1  # one line split in two


@pytest.mark.parametrize(
    "text, line, token, message",
    [
        (GOOD + "headlands: 2\n", 6, "headlands", "unknown key 'headlands' in a field file (did you mean 'headland'?)"),
        (GOOD.replace("count: 3", "count: three"), 1, "three", "'count' must be a whole number, not 'three'"),
        (GOOD.replace("count: 3", "count: 1"), 1, "1,", "'count' must be >= 2, not 1"),
        (GOOD.replace("length: 10.0", "length: -1"), 1, "-1", "'length' must be > 0, not -1"),
        (GOOD.replace("beds: {count: 3, width: 0.8, length: 10.0}\n", ""), 1, None, "missing 'beds': {count, width, length}"),
        (GOOD.replace("aisle: 0, x: 0.5", "aisle: 7, x: 0.5"), 4, "7", "no aisle 7: 3 beds make aisles 0..1"),
        (GOOD + "flags: [{flag: basketful, from: 3}]\n", 6, "basketful",
         "unknown flag 'basketful' (did you mean 'basketFull'?); flags are basketFull, batteryLow, armBusy, "
         "goHomeRequest, batteryDead, obstacleWhileTurning"),
        (GOOD + "flags: [{flag: armBusy, from: 3, to: 2}]\n", 6, "2}", "'to' (2.0) must be after 'from' (3.0)"),
        (GOOD + "plants: {layout: hedges}\n", 6, "hedges", "'layout' is 'edges' (continuous bed edges) or 'plants', not 'hedges'"),
        (GOOD + "plants: {layout: plants, radius: 0.1}\n", 6, "{", "missing 'spacing'"),
        (GOOD + "plants: {gaps: [{bed: 9, edge: upper, from: 1, to: 2}]}\n", 6, "9", "no bed 9: beds are 0..2"),
        (GOOD + "robot: {track_width: 0.6}\n", 6, "0.6", "'track_width' 0.6 is wider than the footprint 0.5"),
        (GOOD + "robot: {command: {deadband: [95, 90]}}\n", 6, "[95", "'deadband' is [low, high] with low <= high"),
        (GOOD + "lidar: {rotation: left}\n", 6, "left", "'rotation' is 'ccw' or 'cw', not 'left'"),
        (GOOD + "obstacles: [{circle: [1, 2]}]\n", 6, "{circle", "missing 'radius' for a circle obstacle"),
        (GOOD + "obstacles: [{box: [1, 2, 0, 3]}]\n", 6, "[1", "'box' is [x0, y0, x1, y1] with x0 < x1 and y0 < y1"),
        (GOOD.replace("x: 0.5, heading", "x: 0.5, offset: 0.3, heading"), 4, "{",
         "the robot's footprint at the start pose (0.50, 0.30) touches a plant or an obstacle"),
        (GOOD + "beds: {}\n", 6, "beds", "duplicate key 'beds' (first at line 1)"),
    ],
)
def test_errors_name_file_line_col(write_field, text: str, line: int, token: str | None, message: str) -> None:
    path = write_field(text, "bad.yaml")
    col = 1 if token is None else path.read_text().splitlines()[line - 1].index(token) + 1
    with pytest.raises(FileError) as exc:
        load_field(path)
    assert str(exc.value) == f"{path}:{line}:{col}: {message}"


def test_yaml_syntax_errors_are_located(write_field) -> None:
    path = write_field(GOOD + "robot: {length: [\n")
    with pytest.raises(FileError) as exc:
        load_field(path)
    assert str(exc.value).startswith(f"{path}:7:1: YAML syntax:")


def test_a_bad_field_on_the_command_line_is_one_line_and_exit_2(write_field) -> None:
    path = write_field(GOOD.replace("count: 3", "count: three"), "bad.yaml")
    r = subprocess.run([sys.executable, "-m", "rowpilot", "sim", str(path)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert r.stderr == f"{path}:1:15: 'count' must be a whole number, not 'three'\n"
    missing = subprocess.run([sys.executable, "-m", "rowpilot", "sim", "no/such.yaml"], capture_output=True, text=True,
                             timeout=60)
    assert missing.returncode == 2 and missing.stderr == "no/such.yaml:1:1: no such file\n"
