"""The World API, determinism for a seed, collisions, and the flag schedule."""

from __future__ import annotations

import io
import math

import pytest

from rowpilot.sim.field import DEFAULT_FIELD, Field, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.sim.world import World

V_CRUISE = 0.5 * 25 / 70


def test_the_public_api() -> None:
    field = load_field(DEFAULT_FIELD)
    assert isinstance(field, Field)
    world = World(field, seed=0)
    assert world.time == 0.0
    assert world.pose == pytest.approx(field.start)
    meas = world.advance(0.1, 70, 70)
    assert isinstance(meas, list) and len(meas) == 96
    assert all(type(a) is int and type(d) is int and 0 <= a < 360 and d >= 0 for a, d in meas)
    assert world.time == pytest.approx(0.1)
    x, y, h = world.pose
    assert (x, y, h) == pytest.approx((0.5 + 0.1 * V_CRUISE, 0.0, 0.0))
    assert world.flags() == frozenset() and world.collisions == []
    assert world.advance(0.0, 90, 90) == []  # no time, no samples


def test_determinism_for_a_seed() -> None:
    field = load_field(DEFAULT_FIELD)

    def run(seed: int) -> list:
        world = World(field, seed=seed)
        return [world.advance(0.01, 70 + (i % 7), 70 - (i % 5)) for i in range(300)] + [world.pose]

    assert run(4) == run(4)
    assert run(4) != run(5)


def test_a_whole_simulation_is_deterministic() -> None:
    field = load_field(DEFAULT_FIELD)
    traces = []
    for _ in range(2):
        out = io.StringIO()
        sim = Simulation(field, seed=11, trace=out)
        result = sim.run(8.0)
        traces.append(out.getvalue())
    assert traces[0] == traces[1] and traces[0].count("\n") == 800
    assert result["distance_m"] > 1.0


def test_collision_is_counted_located_and_stops_the_robot(wall_field) -> None:
    world = World(wall_field)
    for _ in range(800):  # 8 s at cruise: would be 1.43 m, the wall is 1 m - 0.3 m (half the length) away
        world.advance(0.01, 70, 70)
    assert len(world.collisions) == 1
    c = world.collisions[0]
    assert c.what == "wall"
    assert c.x == pytest.approx(2.5 - 0.3, abs=1e-5)  # the front of the footprint at the wall
    assert c.time == pytest.approx((2.2 - 1.5) / V_CRUISE, abs=1e-5)
    assert world.pose[0] == pytest.approx(c.x, abs=1e-9)  # stopped there, though still commanded on
    assert world.clearance < 1e-3 and world.in_contact
    # backing off frees it; driving on touches again: a second collision
    for _ in range(100):
        world.advance(0.01, 110, 110)
    assert not world.in_contact and world.clearance > 0.05
    for _ in range(200):
        world.advance(0.01, 70, 70)
    assert len(world.collisions) == 2


@pytest.mark.parametrize("dt", [0.002, 0.01, 0.037, 0.25])
def test_where_it_stops_does_not_depend_on_the_step(wall_field, dt: float) -> None:
    world = World(wall_field)
    while world.time < 6.0:
        world.advance(dt, 70, 70)
    assert world.pose[0] == pytest.approx(2.2, abs=1e-6) and len(world.collisions) == 1
    assert world.collisions[0].time == pytest.approx(0.7 / V_CRUISE, abs=1e-5)


def test_turning_into_a_plant_line(write_field) -> None:
    field = load_field(write_field("""
        beds: {count: 3, width: 0.8, length: 10.0}
        aisle_width: 0.9
        headland: 2.0
        start: {aisle: 0, x: 2.0, heading: 20}
        home: {aisle: 0, x: -1.0}
        lidar: {noise: 0, dropout: 0, missed: 0}
    """))
    world = World(field)
    for _ in range(600):
        world.advance(0.01, 70, 70)
    c = world.collisions[0]
    assert c.what == "plant line (bed 0 lower)"
    # the front-left corner touches y = 0.45
    corner_y = c.y + 0.3 * math.sin(c.heading) + 0.25 * math.cos(c.heading)
    assert corner_y == pytest.approx(0.45, abs=1e-3)


def test_the_flag_schedule(write_field) -> None:
    field = load_field(write_field("""
        beds: {count: 2, width: 0.8, length: 4.0}
        aisle_width: 0.9
        headland: 2.0
        start: {aisle: 0, x: 0.5}
        home: {aisle: 0, x: -1.0}
        flags:
          - {flag: armBusy, from: 0.5, to: 1.0}
          - {flag: basketFull, at: 0.8}
    """))
    world = World(field)
    seen = {}
    for i in range(150):
        seen[round(world.time, 2)] = world.flags()
        world.advance(0.01, 95, 95)
    assert seen[0.49] == frozenset()
    assert seen[0.5] == seen[0.79] == {"armBusy"}
    assert seen[0.8] == seen[0.99] == {"armBusy", "basketFull"}
    assert seen[1.0] == seen[1.49] == {"basketFull"}


def test_hand_toggled_flags_flip_the_schedule() -> None:
    sim = Simulation(load_field(DEFAULT_FIELD))
    sim.flags.toggle("batteryLow")
    sim.step()
    assert sim.flags.last == {"batteryLow"}
    sim.flags.toggle("batteryLow")
    sim.step()
    assert sim.flags.last == frozenset()


def test_circles_taken_away_are_no_longer_seen_or_touched(tmp_path) -> None:
    # The operator tucking canopy back (app/sessions/operator.py): a clump gone from the LIDAR and the footprint.
    path = tmp_path / "canopy.yaml"
    path.write_text("beds: {count: 2, width: 0.8, length: 8.0}\naisle_width: 0.8\nheadland: 3.0\n"
                    "plants: {overhang: {probability: 1.0, depth: 0.12}}\nobstacles: []\n"
                    "start: {aisle: 0, x: 0.8, heading: 0}\nhome: {aisle: 0, x: -1.0}\n"
                    "lidar: {noise: 0, dropout: 0, missed: 0}\n", encoding="utf-8")
    world = World(load_field(path), seed=0)
    world.place(3.92, 0.0, math.pi)
    everything = world.circles_present()
    assert everything == list(range(len(world.field.circles)))
    near = world.nearest
    index = world.field.circle_kinds.index(near)
    before = world.clearance
    world.remove_circles([index])
    assert world.circles_present() == [i for i in everything if i != index]
    assert world.nearest != near and world.clearance > before
    world.remove_circles([])  # nothing to take: nothing changes
    assert len(world.circles_present()) == len(everything) - 1
