"""The field generator (sim/generate.py, ``rowpilot field generate``) and the shipped spec of realistic ranges."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from rowpilot.core.yamlfile import FileError
from rowpilot.sim.field import load_field
from rowpilot.sim.generate import SHIPPED_SPEC, field_text, generated_field, load_generator

SPEC = """
name: test
beds: {count: [3, 6], width: [0.7, 0.9], length: [8, 12], radius: {choose: [null, [30, 60]], weights: [1, 3]},
       ragged: [0.1, 0.3]}
aisle_width: [0.85, 1.0]
headland: [2.0, 2.5]
plants: {layout: {choose: [edges, plants]}, overhang: {probability: 0.2, depth: 0.08}}
obstacles:
  - {where: headland, count: 2, shape: box, size: [0.6, 0.4], name: crate}
  - {where: aisle, count: 1, shape: circle, size: [0.4, 0.4], appears: [5, 10], stays: 20, name: person}
start: {aisle: any, x: 0.6}
home: {aisle: start, depth: 0.5}
robot: {tread_speed: [0.45, 0.55], accel: {choose: [null, 1.0]}}
lidar: {noise: [0.005, 0.01], offset: [0.1, 0.0]}
duration: {per_metre: 8, per_aisle: 60, plus: 100}
"""


@pytest.fixture
def spec(write_field):
    return load_generator(write_field(SPEC, "spec.yaml"))


def test_the_same_spec_and_seed_give_the_same_field_byte_for_byte(spec) -> None:
    assert field_text(spec, 3) == field_text(spec, 3)
    assert field_text(spec, 3) != field_text(spec, 4)


def test_every_draw_stays_in_its_range(spec) -> None:
    for seed in range(30):
        f = generated_field(spec, seed)
        assert 3 <= f.bed_count <= 6 and 0.7 <= f.bed_width <= 0.9 and 8 <= f.bed_length <= 12
        assert 0.85 <= f.aisle_width <= 1.0 and 2.0 <= f.headland <= 2.5
        assert 0.1 - 1e-9 <= f.ragged <= 0.3 + 1e-9
        assert f.profile == f"{'curved' if f.radius is not None else 'straight'} {f.layout}"
        if f.radius is not None:  # the spec draws the tightest aisle's radius
            tightest = min(abs(f.radius - a.y) for a in f.aisles)
            assert 30 - 1e-3 <= tightest <= 60 + 1e-3
        assert 0.45 <= f.robot.tread_speed <= 0.55 and f.robot.accel in (None, 1.0)
        assert 0.005 <= f.lidar.noise <= 0.01 and f.lidar.offset == (0.1, 0.0)
        assert f.duration == round(8 * (f.bed_count - 1) * f.bed_length + 60 * (f.bed_count - 1) + 100)
        assert f.name == f"test {seed}" and f.layout_seed == seed
        s, n = f.to_field(*f.start[:2])
        assert s == pytest.approx(0.6) and f.aisle_at(*f.start[:2]) is not None
        assert f.aisle_at(*f.home) is None and f.region(*f.home)[0] == "headland start"
        assert f.home == pytest.approx(f.from_field(-0.5 * f.headland, n), abs=2e-3)  # (x drawn to the mm)


def test_obstacles_go_where_the_spec_says_clear_of_the_start_and_home(spec) -> None:
    kinds = {"crate": 0, "person": 0}
    for seed in range(30):
        f = generated_field(spec, seed)
        for o in f.obstacles:
            name = o.name.split()[0]
            kinds[name] += 1
            region = f.region(o.x, o.y)[0]
            if name == "crate":
                assert region.startswith("headland") and (o.length, o.width) == pytest.approx((0.6, 0.4))
            else:
                assert region.startswith("aisle") and o.shape == "circle"
                assert 5 <= o.t_from <= 10 and o.t_to == pytest.approx(o.t_from + 20, abs=2e-3)
            half = max(o.length, o.width) / 2 * math.sqrt(2)
            assert math.hypot(o.x - f.start[0], o.y - f.start[1]) - half >= 1.5 - 1e-3
    assert kinds["crate"] > 40 and kinds["person"] > 20


def test_the_shipped_spec_draws_fields_that_load_over_its_whole_range() -> None:
    spec = load_generator(SHIPPED_SPEC)
    profiles: dict[str, int] = {}
    tight = []
    for seed in range(60):
        f = generated_field(spec, seed)
        profiles[f.profile] = profiles.get(f.profile, 0) + 1
        if f.radius is not None:
            tight.append(min(abs(f.radius - a.y) for a in f.aisles))
    assert set(profiles) == {"straight edges", "straight plants", "curved edges", "curved plants"}
    assert min(tight) >= 25 - 1e-3  # radii down to 25 m, never tighter
    assert {generated_field(spec, s).start[1] for s in range(10)} != {0.0}  # not always aisle 0


@pytest.mark.parametrize("change, token, message", [
    (("name: test", "name: test\nbeds2: 1"), "beds2", "unknown key 'beds2' in a generator spec (did you mean 'beds'?)"),
    (("count: [3, 6]", "count: [6, 3]"), "[6", "beds.count: a range is [low, high] of numbers with low <= high, not [6, 3]"),
    (("count: [3, 6]", "count: [3, 6.5]"), "[3", "beds.count is a whole number: its range is [low, high] of whole numbers"),
    (("weights: [1, 3]", "weights: [1]"), "[1]", "beds.radius: 'weights' is a list of 2 numbers >= 0, not all 0"),
    (("layout: {choose: [edges, plants]}", "layout: hedges"), "hedges", "plants.layout draws 'edges' or 'plants', not 'hedges'"),
    (("where: headland", "where: lane"), "lane", "'where' is 'aisle' or 'headland'"),
    (("depth: 0.08", "depth: 0.2"), "0.2}", "overhang.depth must be <= 0.12, not 0.2"),
    (("start: {aisle: any", "start: {aisle: middle"), "middle", "start: 'aisle' is any, outer, first, last or an aisle number, not 'middle'"),
])
def test_spec_mistakes_are_file_line_col(write_field, change: tuple[str, str], token: str, message: str) -> None:
    text = SPEC.replace(*change)
    path = write_field(text, "bad.yaml")
    with pytest.raises(FileError) as exc:
        load_generator(path)
    lines = path.read_text().splitlines()
    line = next(i for i, t in enumerate(lines, 1) if change[1].splitlines()[-1] in t)
    assert str(exc.value) == f"{path}:{line}:{lines[line - 1].index(token) + 1}: {message}"


def run_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rowpilot", *args], capture_output=True, text=True, timeout=120, cwd=cwd)


@pytest.mark.slow  # three commands
def test_rowpilot_field_generate_writes_the_field_a_sim_can_run(tmp_path: Path) -> None:
    out = tmp_path / "f.yaml"
    r = run_cli("field", "generate", str(SHIPPED_SPEC), "--seed", "5", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert out.read_text() == field_text(load_generator(SHIPPED_SPEC), 5)
    assert load_field(out).name == "realistic 5"
    r = run_cli("field", "generate", str(SHIPPED_SPEC), "--seed", "5")
    assert r.stdout == out.read_text()
    r = run_cli("sim", str(out), "--duration", "5", "--quiet", "--metrics", "-")
    assert r.returncode == 0, r.stderr


def test_a_bad_spec_on_the_command_line_is_one_line_and_exit_2(write_field) -> None:
    path = write_field(SPEC.replace("count: [3, 6]", "count: [6, 3]"), "bad.yaml")
    r = run_cli("field", "generate", str(path), "--seed", "1")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [f"{path}:2:15: beds.count: a range is [low, high] of numbers with "
                                             "low <= high, not [6, 3]"]
