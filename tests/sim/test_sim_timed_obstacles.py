"""Timed obstacles (``from``/``to`` in a field file): loading, errors, the LIDAR and collisions honour them."""

from __future__ import annotations

import math

import pytest

from rowpilot.sim.field import load_field
from rowpilot.sim.world import World
from rowpilot.core.yamlfile import FileError

# The wall fixture's field without the wall: the robot at x = 1.5 facing +x sees nothing ahead,
# so whatever the front ray sees is the obstacle under test.
OPEN = """
beds: {count: 2, width: 0.8, length: 1.0}
aisle_width: 0.9
headland: 3.0
plants: {layout: edges}
start: {x: 1.5, y: 0.0, heading: 0}
home: {x: -1.0, y: 0.0}
lidar: {noise: 0, dropout: 0, missed: 0}
"""


def front_mm(world: World, seconds: float, command: int = 90) -> list[tuple[float, int]]:
    """(time, mm) of every angle-0 sample while driving ``seconds`` under one command."""
    out = []
    for _ in range(int(round(seconds / 0.01))):
        meas = world.advance(0.01, command, command)
        out += [(world.time, mm) for a, mm in meas if a == 0]
    return out


def test_loaded_with_their_windows(write_field) -> None:
    f = load_field(write_field(OPEN + "obstacles:\n  - {name: person, circle: [2.5, 0], radius: 0.2, from: 1, to: 3}\n"
                               "  - {name: crate, box: [2.0, 1.0, 2.4, 1.3], to: 5}\n"))
    assert f.timed and f.change_times() == (1.0, 3.0, 5.0)
    seg_mask, circle_mask = f.present(0.5)
    assert circle_mask.tolist() == [False] and seg_mask[-4:].all()  # the crate until 5 s
    seg_mask, circle_mask = f.present(3.0)
    assert circle_mask.tolist() == [False] and seg_mask[-4:].all()  # 'to' is exclusive
    seg_mask, circle_mask = f.present(2.0)
    assert circle_mask.tolist() == [True]
    later = f.at_time(6.0)
    assert len(later.circles) == 0 and len(later.segments) == len(f.segments) - 4 and not later.timed
    plain = load_field(write_field(OPEN + "obstacles: [{circle: [2.5, 0], radius: 0.2}]\n", "plain.yaml"))
    assert not plain.timed and plain.present(1e9)[1].tolist() == [True]


@pytest.mark.parametrize(
    "obstacle, token, message",
    [
        ("{circle: [2.5, 0], radius: 0.2, from: 3, to: 2}", "2}", "'to' (2.0) must be after 'from' (3.0)"),
        ("{circle: [2.5, 0], radius: 0.2, from: soon}", "soon", "'from' must be a number, not 'soon'"),
        ("{box: [2, 0, 3, 1], to: -1}", "-1", "'to' must be >= 0, not -1"),
        ("{circle: [2.5, 0], radius: 0.2, untill: 4}", "untill", "unknown key 'untill' in an obstacle"),
    ],
)
def test_errors_name_file_line_col(write_field, obstacle: str, token: str, message: str) -> None:
    path = write_field(OPEN + f"obstacles:\n  - {obstacle}\n", "bad.yaml")
    line = path.read_text().splitlines()[-1]
    with pytest.raises(FileError) as exc:
        load_field(path)
    assert str(exc.value).startswith(f"{path}:{len(path.read_text().splitlines())}:{line.index(token) + 1}: {message}")


def test_the_lidar_sees_a_person_only_while_there(write_field) -> None:
    world = World(load_field(write_field(OPEN + "obstacles: [{circle: [2.5, 0], radius: 0.2, from: 1, to: 3}]\n")))
    samples = front_mm(world, 4.0)
    assert all(mm == 0 for t, mm in samples if t < 0.99 or t > 3.02)  # nothing in range
    during = [mm for t, mm in samples if 1.02 < t < 2.99]
    assert during and all(mm == 800 for mm in during)  # 2.5 - 0.2 - 1.5 m


def test_no_collision_with_a_person_who_left(write_field) -> None:
    # The person stands 0.45 m ahead of the footprint until 1 s; at cruise (0.179 m/s)
    # the robot would reach them after 2.5 s.
    text = OPEN + "obstacles: [{name: person, circle: [2.45, 0], radius: 0.2, to: 1}]\n"
    world = World(load_field(write_field(text)))
    front_mm(world, 6.0, command=70)
    assert world.collisions == [] and world.pose[0] > 2.4


def test_a_collision_with_one_who_came(write_field) -> None:
    text = OPEN + "obstacles: [{name: person, circle: [2.45, 0], radius: 0.2, from: 1}]\n"
    world = World(load_field(write_field(text)))
    front_mm(world, 6.0, command=70)
    assert [c.what for c in world.collisions] == ["person"]
    assert world.collisions[0].x == pytest.approx(2.45 - 0.2 - 0.3, abs=1e-3)
    assert math.isclose(world.collisions[0].time, (2.45 - 0.2 - 0.3 - 1.5) / (0.5 * 25 / 70), abs_tol=0.02)


def test_a_pinned_robot_is_freed_when_the_obstacle_goes(write_field) -> None:
    text = OPEN + "obstacles: [{name: person, circle: [2.2, 0], radius: 0.2, to: 3}]\n"
    world = World(load_field(write_field(text)))
    front_mm(world, 2.0, command=70)
    assert len(world.collisions) == 1 and world.in_contact
    pinned = world.pose[0]
    front_mm(world, 2.0, command=70)
    assert not world.in_contact and world.pose[0] > pinned + 0.1 and len(world.collisions) == 1
