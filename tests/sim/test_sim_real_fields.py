"""Fields as they are (issue 20): curved beds, ragged ends, overhanging canopy, any start, turned boxes, lidar.yaw.

Each key is checked for what it builds (the geometry the LIDAR and the
collision model see, in field coordinates) and for its mistakes
(``file:line:col: message``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rowpilot.core.yamlfile import FileError
from rowpilot.sim.field import ARC_SAGITTA, OVERHANG_RADIUS, Bend, load_field
from rowpilot.sim.world import World

BASE = """
beds: {{count: 4, width: 0.8, length: 20.0{beds}}}
aisle_width: 0.9
headland: 2.0
{extra}
start: {{aisle: {aisle}, x: 0.5, heading: 0}}
home: {{aisle: {aisle}, x: -1.0}}
lidar: {{noise: 0, dropout: 0, missed: 0}}
"""


def text(beds: str = "", extra: str = "", aisle: int = 0) -> str:
    return BASE.format(beds=beds, extra=extra, aisle=aisle)


@settings(max_examples=200, deadline=None)
@given(radius=st.one_of(st.floats(25, 500), st.floats(-500, -25)), s=st.floats(-3, 40), n=st.floats(-8, 3))
def test_field_coordinates_round_trip(radius: float, s: float, n: float) -> None:
    bend = Bend(radius, 15.0)
    x, y = bend.from_field(s, n)
    s2, n2 = bend.to_field(x, y)
    assert s2 == pytest.approx(s, abs=1e-9) and n2 == pytest.approx(n, abs=1e-9)


def test_a_straight_field_s_n_is_x_y(write_field) -> None:
    f = load_field(write_field(text()))
    assert f.radius is None
    assert f.to_field(3.2, -1.1) == (3.2, -1.1) and f.direction(7.0) == 0.0


@pytest.mark.parametrize("radius", [25.0, -25.0, 80.0])
def test_curved_plant_lines_keep_their_offset_and_bend_the_right_way(write_field, radius: float) -> None:
    f = load_field(write_field(text(beds=f", radius: {radius}")))
    assert f.radius == radius
    ns = sorted({round(n, 6) for _, _, n in f.plant_lines()})
    for line in f.primitives().plant_lines:
        n_line = [f.to_field(x, y)[1] for x, y in line.points]
        assert max(n_line) - min(n_line) < 1e-9  # the points are on the arc
        assert any(abs(n_line[0] - n) < 1e-9 for n in ns)
        # chords stray from the arc by no more than the sagitta
        mid = (line.points[:-1] + line.points[1:]) / 2
        stray = [abs(f.to_field(x, y)[1] - n_line[0]) for x, y in mid]
        assert max(stray) <= ARC_SAGITTA + 1e-9
        s_end = f.to_field(*line.points[-1])[0]
        assert s_end == pytest.approx(20.0, abs=1e-9)
    # positive bends left: the far end of aisle 0 lies to the left (+y) of the straight line
    x, y = f.from_field(20.0, 0.0)
    assert (y > 0) == (radius > 0)
    assert f.direction(20.0) == pytest.approx(20.0 / radius)


def test_the_start_and_home_in_a_curved_aisle_are_on_its_centre_line_facing_along_it(write_field) -> None:
    f = load_field(write_field(text(beds=", radius: -30", aisle=2)))
    s, n = f.to_field(*f.start[:2])
    assert (s, n) == (pytest.approx(0.5), pytest.approx(-2 * f.pitch))
    assert f.start[2] == pytest.approx(0.5 / -30.0)
    assert f.region(*f.start[:2]) == ("aisle 2", 2)
    assert f.region(*f.home) == ("headland start", None)


def test_regions_of_a_curved_field(write_field) -> None:
    f = load_field(write_field(text(beds=", radius: 40")))
    assert f.region(*f.from_field(10.0, -f.pitch)) == ("aisle 1", 1)
    assert f.region(*f.from_field(10.0, 0.45 + 0.4)) == ("beds", None)
    assert f.region(*f.from_field(21.0, -f.pitch)) == ("headland far", None)
    assert f.region(*f.from_field(-1.0, 0.0)) == ("headland start", None)
    assert f.region(*f.from_field(10.0, 3.0)) == ("out", None)
    assert f.region(*f.from_field(23.0, 0.0)) == ("out", None)
    x0, y0, x1, y1 = f.bounds
    assert (f.segments[:, [0, 2]] >= x0).all() and (f.segments[:, [0, 2]] <= x1).all()
    assert (f.segments[:, [1, 3]] >= y0).all() and (f.segments[:, [1, 3]] <= y1).all()


@pytest.mark.parametrize("beds, message", [
    (", radius: 3", "'radius' must be at least 5 m either way (or absent: straight beds), not 3"),
    (", radius: -5.5", "'radius' -5.5 puts the bend's centre inside the field"),
    (", radius: 5", "'radius' 5: the beds and headlands would bend through 275 degrees; at most 270"),
])
def test_radius_mistakes_are_located(write_field, beds: str, message: str) -> None:
    t = text(beds=beds)
    if "radius: 5," in t:  # a field narrow enough that only the span is wrong
        t = t.replace("count: 4", "count: 2")
    path = write_field(t, "bad.yaml")
    with pytest.raises(FileError) as exc:
        load_field(path)
    line = path.read_text().splitlines()[0]
    assert str(exc.value).startswith(f"{path}:1:{line.index('radius') + len('radius: ') + 1}: {message}")


def test_ragged_ends_shift_each_bed_end_in_by_up_to_ragged(write_field) -> None:
    f = load_field(write_field(text(beds=", ragged: 0.5")))
    assert len(f.bed_ends) == 4
    for s0, s1 in f.bed_ends:
        assert 0.0 <= s0 <= 0.5 and 19.5 <= s1 <= 20.0
    assert len({round(s0, 6) for s0, _ in f.bed_ends}) == 4  # drawn independently
    for a in f.aisles:
        (b0, b1), (c0, c1) = f.bed_ends[a.index], f.bed_ends[a.index + 1]
        assert (a.x0, a.x1, a.both0, a.both1) == (min(b0, c0), max(b1, c1), max(b0, c0), min(b1, c1))
    # each plant line runs from its bed's start to its end
    for line in f.primitives().plant_lines:
        s0, s1 = f.bed_ends[line.bed]
        assert (line.points[0][0], line.points[-1][0]) == (pytest.approx(s0), pytest.approx(s1))
    # beyond a bed's own end, beside the others, is headland
    b0 = f.bed_ends[0][0]
    assert f.region(b0 / 2, 0.45 + 0.4) == ("headland start", None)
    again = load_field(write_field(text(beds=", ragged: 0.5"), "again.yaml"))
    assert again.bed_ends == f.bed_ends  # seeded: the same field file, the same ends


def test_a_field_without_the_new_keys_lays_out_as_before(write_field) -> None:
    # ragged and overhang draw from streams of their own: the layout's own draws are untouched
    plants = ("\nplants: {layout: plants, spacing: 0.3, radius: 0.1, missing: 0.2, "
              "random_gaps: {per_line: 1, length: [0.5, 1.0]}}")
    plain = load_field(write_field(text(extra=plants), "plain.yaml"))
    over = load_field(write_field(text(extra=plants.replace("}}", "}, overhang: {probability: 0.5, depth: 0.1}}")),
                                  "over.yaml"))
    kept = [i for i, k in enumerate(over.circle_kinds) if not k.startswith("plant overhang")]
    assert np.array_equal(over.circles[kept], plain.circles)


def test_ragged_must_leave_a_bed(write_field) -> None:
    path = write_field(text(beds=", ragged: 10"), "bad.yaml")
    with pytest.raises(FileError, match="'ragged' 10 would leave no bed"):
        load_field(path)


@pytest.mark.parametrize("plants", ["plants: {overhang: {probability: 0.4, depth: 0.1}}",
                                    "plants: {layout: plants, spacing: 0.25, radius: 0.1, "
                                    "overhang: {probability: 0.4, depth: 0.1}}"])
def test_overhang_reaches_into_the_aisles_by_at_most_depth(write_field, plants: str) -> None:
    f = load_field(write_field(text(beds=", radius: 50", extra=plants)))
    lines = {(bed, edge): n for bed, edge, n in f.plant_lines()}
    discs = [(c, k) for c, k in zip(f.circles.tolist(), f.circle_kinds) if k.startswith("plant overhang")]
    assert 10 < len(discs) < 200  # 8 lines x 40 stretches x 0.4
    reach = []
    for (x, y, r), kind in discs:
        assert r == OVERHANG_RADIUS
        bed, edge = int(kind.split("bed ")[1].split()[0]), kind.split()[4].rstrip(",")
        _, n = f.to_field(x, y)
        past = (lines[(bed, edge)] - (n - r)) if edge == "lower" else ((n + r) - lines[(bed, edge)])
        reach.append(past)
    assert min(reach) >= -1e-9 and max(reach) <= 0.1 + 1e-9 and max(reach) > 0.05
    # a contact with canopy is a contact with a plant
    assert all(k.startswith("plant") for _, k in discs)


@pytest.mark.parametrize("plants, token, message", [
    ("{overhang: {probability: 0.4, depth: 0.2}}", "0.2", "'depth' must be <= 0.12, not 0.2"),
    ("{overhang: {probability: 1.5, depth: 0.1}}", "1.5", "'probability' must be <= 1, not 1.5"),
    ("{overhang: {probability: 0.5}}", "{probability", "missing 'depth'"),
    ("{overhang: {probability: 0.5, depth: 0.1, size: 2}}", "size", "unknown key 'size' in 'overhang'"),
])
def test_overhang_mistakes_are_located(write_field, plants: str, token: str, message: str) -> None:
    path = write_field(text(extra="plants: " + plants), "bad.yaml")
    with pytest.raises(FileError) as exc:
        load_field(path)
    line = next(i for i, t in enumerate(path.read_text().splitlines(), 1) if t.startswith("plants:"))
    col = path.read_text().splitlines()[line - 1].index(token) + 1
    assert str(exc.value) == f"{path}:{line}:{col}: {message}"


@pytest.mark.parametrize("aisle", [0, 2])
def test_the_start_and_home_may_be_in_any_aisle_even_the_outermost(write_field, aisle: int) -> None:
    f = load_field(write_field(text(aisle=aisle)))
    assert f.aisle_at(*f.start[:2]) == aisle
    assert f.home == (-1.0, -aisle * f.pitch)


def test_a_box_turned_by_heading_turns_about_its_centre(write_field) -> None:
    f = load_field(write_field(text(extra="obstacles: [{name: crate, box: [5.0, -0.2, 5.6, 0.2], heading: 90}]")))
    (box,) = f.primitives().boxes
    assert (box.x, box.y, box.length, box.width) == (pytest.approx(5.3), pytest.approx(0.0), pytest.approx(0.6),
                                                     pytest.approx(0.4))
    assert box.heading == pytest.approx(math.pi / 2)
    rows = f.segments[list(f.obstacles[0].segments)]
    xs, ys = rows[:, [0, 2]], rows[:, [1, 3]]
    assert (xs.min(), xs.max(), ys.min(), ys.max()) == (pytest.approx(5.1), pytest.approx(5.5), pytest.approx(-0.3),
                                                         pytest.approx(0.3))


def test_a_circle_has_no_heading(write_field) -> None:
    path = write_field(text(extra="obstacles: [{circle: [5, 0], radius: 0.2, heading: 10}]"), "bad.yaml")
    with pytest.raises(FileError, match="'heading' turns a box; a circle has none"):
        load_field(path)


def test_primitives_are_what_the_lidar_and_the_collision_model_see(write_field) -> None:
    f = load_field(write_field(text(beds=", radius: -60, ragged: 0.3", extra=(
        "plants: {overhang: {probability: 0.2, depth: 0.08}}\n"
        "obstacles: [{name: crate, box: [5, -0.2, 5.6, 0.2]}, {name: post, circle: [21, -1], radius: 0.1, to: 30}]"))))
    p = f.primitives()
    assert sum(len(line.points) - 1 for line in p.plant_lines) + 4 * len(p.boxes) == len(f.segments)
    assert len(p.plants) + len(p.discs) == len(f.circles)
    assert [b.kind for b in p.boxes] == ["crate"] and [(d.kind, d.t_to) for d in p.discs] == [("post", 30.0)]
    assert [d.kind for d in f.primitives(t=40.0).discs] == []
    assert len(p.beds) == 4 and len(p.centre_lines) == 3
    for bed in p.beds:  # counter-clockwise outlines
        x, y = bed.outline[:, 0], bed.outline[:, 1]
        assert 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) > 0
    line = p.centre_lines[1]
    assert all(f.to_field(x, y)[1] == pytest.approx(-f.pitch) for x, y in line)


def test_at_time_keeps_the_obstacle_records_pointing_at_their_rows(write_field) -> None:
    f = load_field(write_field(text(extra=(
        "obstacles: [{name: person, circle: [8, 0], radius: 0.2, from: 5, to: 9},"
        " {name: crate, box: [12, -0.2, 12.5, 0.2]}]"))))
    later = f.at_time(20.0)
    assert [o.name for o in later.obstacles] == ["crate"]
    (crate,) = later.obstacles
    assert all(later.segment_kinds[i] == "crate" for i in crate.segments)


@pytest.mark.parametrize("yaw", [90.0, -90.0])
def test_lidar_yaw_turns_where_angle_0_points(write_field, yaw: float) -> None:
    # a wall 1 m ahead of the robot: with the sensor turned by yaw, it is seen at angle -yaw
    wall = "obstacles: [{name: wall, box: [2.5, -5.0, 2.6, 5.0]}]"
    t = text(extra=wall).replace("lidar: {noise: 0", f"lidar: {{yaw: {yaw}, noise: 0")
    t = t.replace("length: 20.0", "length: 1.0").replace("x: 0.5, heading", "x: 1.5, heading").replace("aisle: 0, x: 1.5", "aisle: 0, x: 1.5")
    f = load_field(write_field(t))
    assert f.lidar.yaw == yaw
    world = World(f, seed=0)
    packets = [p for _ in range(40) for p in world.advance(0.01, 90, 90)]
    seen = dict(packets)
    ahead = int(-yaw) % 360
    assert seen[ahead] == 1000


def test_lidar_yaw_is_bounded(write_field) -> None:
    path = write_field(text().replace("lidar: {noise: 0", "lidar: {yaw: 200, noise: 0"), "bad.yaml")
    with pytest.raises(FileError, match="'yaw' must be <= 180, not 200"):
        load_field(path)
