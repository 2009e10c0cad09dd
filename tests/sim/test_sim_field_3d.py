"""The field keys only the MuJoCo world models: read, checked as ``file:line:col``, and built into 3D solids."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from rowpilot.core.yamlfile import FileError, loads
from rowpilot.sim.field import (DEFAULT_FIELD, FIELDS_DIR, Field, LidarSpec, RobotSpec, Terrain, field_from_dict,
                                load_field)

GOOD = """
beds: {count: 3, width: 0.8, length: 10.0}
aisle_width: 0.9
headland: 2.0
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
"""


def test_the_defaults_of_a_field_without_the_new_keys(write_field) -> None:
    f = load_field(write_field(GOOD))
    assert f.bed_height == 0.15 and f.plant_height == (0.30, 0.40) and f.terrain == Terrain() and f.terrain.flat
    assert (f.robot.mass, f.robot.friction) == (RobotSpec.mass, RobotSpec.friction) == (30.0, 0.8)
    assert (f.lidar.height, f.lidar.tilt_deg) == (LidarSpec.height, LidarSpec.tilt_deg) == (0.25, 0.0)


def test_the_new_keys_are_read(write_field) -> None:
    f = load_field(write_field(GOOD.replace("length: 10.0}", "length: 10.0, height: 0.2}") + """
plants: {height: [0.5, 0.6]}
obstacles: [{name: post, circle: [5, 0], radius: 0.05, height: 1.5}, {box: [3, -0.1, 3.2, 0.1]}]
terrain: {slope_along_deg: 4, slope_across_deg: -3, bumps: {height: 0.03, wavelength: 0.8}}
robot: {mass: 45, friction: 0.6}
lidar: {height: 0.4, tilt_deg: 2.5}
"""))
    assert f.bed_height == 0.2 and f.plant_height == (0.5, 0.6)
    assert f.terrain == Terrain(4.0, -3.0, 0.03, 0.8) and not f.terrain.flat
    assert (f.robot.mass, f.robot.friction, f.lidar.height, f.lidar.tilt_deg) == (45.0, 0.6, 0.4, 2.5)
    post, box = [s for s in f.solids if s.kind == "obstacle"]
    assert (post.shape, post.what, post.top, post.half) == ("cylinder", "post", 1.5, (0.05, 0.05))
    assert (box.shape, box.top, (box.x, box.y), box.half) == ("box", 1.0, (3.1, 0.0), pytest.approx((0.1, 0.1)))
    one = load_field(write_field(GOOD + "plants: {height: 0.45}\n", "one.yaml"))
    assert one.plant_height == (0.45, 0.45)
    assert {s.top for s in one.solids if s.kind == "canopy"} == {0.45}


def test_solids_stand_where_the_2d_geometry_is(write_field) -> None:
    """Each bed between its plant lines; each canopy's aisle face on its plant line, inside its bed."""
    f = load_field(DEFAULT_FIELD)
    lines = f.plant_lines()
    beds = [s for s in f.solids if s.kind == "bed"]
    assert len(beds) == f.bed_count
    for k, bed in enumerate(beds):
        upper = next(y for b, side, y in lines if b == k and side == "upper")
        lower = next(y for b, side, y in lines if b == k and side == "lower")
        assert (bed.y - bed.half[1], bed.y + bed.half[1]) == pytest.approx((lower, upper))
        assert (bed.x - bed.half[0], bed.x + bed.half[0], bed.top) == pytest.approx((0.0, f.bed_length, 0.15))
    canopies = [s for s in f.solids if s.kind == "canopy"]
    assert len(canopies) == 2 * f.bed_count * 20  # 10 m lines in pieces of 0.5 m
    line_y = {y for _, _, y in lines}
    for c in canopies:
        faces = {round(c.y - c.half[1], 9), round(c.y + c.half[1], 9)}
        face = [y for y in line_y if round(y, 9) in faces]
        assert len(face) == 1  # one face on a plant line, the other a quarter bed inside it
        inside = c.y  # its centre lies in a bed
        assert any(b.y - b.half[1] < inside < b.y + b.half[1] for b in beds)
        assert 0.30 <= c.top <= 0.40
    assert len({c.top for c in canopies}) > 100  # each piece drawn on its own
    plants = load_field(FIELDS_DIR / "plants.yaml")
    discs = [s for s in plants.solids if s.kind == "plant"]
    assert [(s.x, s.y, s.half[0]) for s in discs] == [tuple(c) for c in plants.circles.tolist()][:len(discs)]


def test_heights_do_not_change_the_2d_layout(write_field) -> None:
    text = GOOD + "seed: 3\nplants: {layout: plants, spacing: 0.5, radius: 0.1, missing: 0.2}\n"
    a = load_field(write_field(text, "a.yaml"))
    b = load_field(write_field(text.replace("missing: 0.2}", "missing: 0.2, height: [0.2, 0.9]}"), "b.yaml"))
    assert a.circles.tolist() == b.circles.tolist()
    assert [s.top for s in a.solids if s.kind == "plant"] != [s.top for s in b.solids if s.kind == "plant"]


@pytest.mark.parametrize(
    "text, line, token, message",
    [
        (GOOD.replace("length: 10.0}", "length: 10.0, height: -0.1}"), 1, "-0.1", "'height' must be >= 0, not -0.1"),
        (GOOD + "plants: {height: [0.4, 0.3]}\n", 6, "[0.4",
         "'height' is [min, max] m above the ground with 0 < min <= max <= 5, or one number, not [0.4, 0.3]"),
        (GOOD + "plants: {height: tall}\n", 6, "tall", "'height' must be a list of 2 numbers, not 'tall'"),
        (GOOD + "plants: {height: [0.1, 0.3]}\n", 6, "[0.1",
         "plants must stand above the beds: plants.height [0.1, 0.3] is m above the ground, beds.height is 0.15"),
        (GOOD + "obstacles: [{circle: [5, 0], radius: 0.1, height: 0}]\n", 6, "0}]", "'height' must be > 0, not 0"),
        (GOOD + "terrain: {slope_along: 3}\n", 6, "slope_along",
         "unknown key 'slope_along' in 'terrain' (did you mean 'slope_along_deg'?)"),
        (GOOD + "terrain: {slope_across_deg: 40}\n", 6, "40", "'slope_across_deg' must be <= 25.0, not 40"),
        (GOOD + "terrain: {bumps: {height: 0.03}}\n", 6, "{height", "missing 'wavelength'"),
        (GOOD + "terrain: {bumps: {height: 0.03, wavelength: 0.1}}\n", 6, "0.1}", "'wavelength' must be >= 0.2, not 0.1"),
        (GOOD + "terrain: [3]\n", 6, "[3]", "'terrain' must be a mapping"),
        (GOOD + "robot: {mass: 0}\n", 6, "0}", "'mass' must be > 0, not 0"),
        (GOOD + "robot: {friction: heavy}\n", 6, "heavy", "'friction' must be a number, not 'heavy'"),
        (GOOD + "lidar: {height: 0}\n", 6, "0}", "'height' must be > 0, not 0"),
        (GOOD + "lidar: {tilt_deg: 45}\n", 6, "45", "'tilt_deg' must be <= 30.0, not 45"),
        (GOOD + "lidar: {tilt: 5}\n", 6, "tilt", "unknown key 'tilt' in 'lidar' (did you mean 'tilt_deg'?)"),
    ],
)
def test_mistakes_in_the_new_keys_name_file_line_col(write_field, text: str, line: int, token: str, message: str) -> None:
    path = write_field(text, "bad.yaml")
    col = path.read_text().splitlines()[line - 1].index(token) + 1
    with pytest.raises(FileError) as exc:
        load_field(path)
    assert str(exc.value) == f"{path}:{line}:{col}: {message}"


def test_a_mistake_in_a_new_key_on_the_command_line_is_one_line(write_field) -> None:
    path = write_field(GOOD + "terrain: {slope_along_deg: 90}\n", "bad.yaml")
    r = subprocess.run([sys.executable, "-m", "rowpilot", "sim", str(path), "--world", "mujoco"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert r.stderr == f"{path}:6:28: 'slope_along_deg' must be <= 25.0, not 90\n"


def shipped_and_generated_fields() -> list[tuple[str, Field]]:
    """Every shipped field file (not the generator specs beside them) and four fields the shipped generator draws."""
    from rowpilot.sim.generate import field_text, load_generator

    out = [(p.name, load_field(p)) for p in sorted(FIELDS_DIR.glob("**/*.yaml")) if "generators" not in p.parts]
    spec = load_generator(FIELDS_DIR / "generators" / "realistic.yaml")
    out += [(f"realistic-{n}", field_from_dict(loads(field_text(spec, n), f"realistic-{n}.yaml"))) for n in range(4)]
    return out


def test_every_shipped_field_has_solids_for_its_plants_and_obstacles() -> None:
    for name, f in shipped_and_generated_fields():
        path = Path(name)
        kinds = [s.kind for s in f.solids]
        assert len({s.what for s in f.solids if s.kind == "bed"}) == f.bed_count, path.name
        round_obstacles = sum(1 for s in f.solids if s.kind == "obstacle" and s.shape == "cylinder")
        assert kinds.count("plant") == len(f.circles) - round_obstacles, path.name
        assert (kinds.count("canopy") > 0) == (f.layout == "edges"), path.name
        assert all(s.top > 0 and math.isfinite(s.top) for s in f.solids)


def test_a_curved_ragged_beds_soil_follows_its_arc_between_its_own_ends(write_field) -> None:
    f = load_field(write_field(GOOD.replace("length: 10.0}", "length: 10.0, radius: 25, ragged: 0.4}")))
    assert f.radius == 25 and f.bed_ends
    for k in range(f.bed_count):
        pieces = [s for s in f.solids if s.kind == "bed" and s.what == f"bed {k}"]
        assert len(pieces) > 1  # boxes along the arc, not one straight box
        lower = f.aisle_width / 2 - k * f.pitch
        s0, s1 = f.bed_ends[k]
        for p in pieces:
            s_, n = f.to_field(p.x, p.y)
            assert lower < n < lower + f.bed_width and s0 < s_ < s1
            assert p.yaw == pytest.approx(f.direction(s_), abs=0.05)  # along the beds there
        # Their lengths add up to the bed's outer edge (no gap on the outside of the bend).
        outer = max(abs(25 - lower), abs(25 - lower - f.bed_width)) / 25
        assert sum(2 * p.half[0] for p in pieces) == pytest.approx((s1 - s0) * outer)
