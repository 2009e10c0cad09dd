"""The MuJoCo world against its own model: speed, pivot, ranges, contacts, terrain, determinism.

These tests need the ``mujoco`` extra, which the set-up installs (it comes
with ``.[test]``): without it, this module fails to import and every test in
it fails; none is skipped.
"""

from __future__ import annotations

import math

import mujoco  # noqa: F401  (the extra: missing, this module fails, as it should)
import numpy as np
import pytest

from rowpilot.sim.field import FIELDS_DIR, load_field
from rowpilot.sim.mujoco import MujocoWorld
from rowpilot.sim.mujoco.scene import PHYSICS_HZ, build_scene, field_gravity, ground_height
from rowpilot.sim.robot import tread_percent

# Open ground: two short beds far behind the robot (x 0..1), noise off. The robot starts at x = 3.
OPEN = """
beds: {count: 2, width: 0.8, length: 1.0}
aisle_width: 0.9
headland: 12.0
start: {x: 3.0, y: 0.0, heading: 0}
home: {x: -1.0, y: 0.0}
lidar: {noise: 0, dropout: 0, missed: 0}
"""


def _drive(world: MujocoWorld, seconds: float, left: float, right: float, rate: float = 100.0) -> list:
    out = []
    for _ in range(int(round(seconds * rate))):
        out += world.advance(1.0 / rate, left, right)
    return out


def test_every_shipped_field_builds() -> None:
    for path in sorted(FIELDS_DIR.glob("**/*.yaml")):
        if "generators" in path.parts:  # generator specs (rowpilot field generate), not fields
            continue
        f = load_field(path)
        scene = build_scene(f)
        assert scene.solid_count == len(f.solids) > 0, path.name
        assert scene.model.opt.timestep == pytest.approx(1.0 / PHYSICS_HZ) and PHYSICS_HZ >= 500
        # The solids' geoms are named in order after the ground, the robot's after them.
        assert scene.model.geom(f"solid{len(f.solids) - 1}").id == scene.first_solid + len(f.solids) - 1


def test_generated_curved_and_ragged_fields_build() -> None:
    from rowpilot.core.yamlfile import loads
    from rowpilot.sim.field import field_from_dict
    from rowpilot.sim.generate import field_text, load_generator

    spec = load_generator(FIELDS_DIR / "generators" / "realistic.yaml")
    fields = [field_from_dict(loads(field_text(spec, n), f"realistic-{n}.yaml")) for n in range(4)]
    assert any(f.radius is not None for f in fields) and any(f.bed_ends for f in fields)
    for f in fields:
        scene = build_scene(f)
        assert scene.solid_count == len(f.solids) > 0


@pytest.mark.parametrize("command", [70, 60, 120])
def test_a_constant_command_drives_at_the_mapped_speed(write_field, command: int) -> None:
    f = load_field(write_field(OPEN))
    world = MujocoWorld(f, seed=0)
    _drive(world, 1.0, command, command)  # up to speed
    x0 = world.pose[0]
    _drive(world, 2.0, command, command)
    speed = (world.pose[0] - x0) / 2.0
    want = tread_percent(command, f.robot) * f.robot.tread_speed
    assert speed == pytest.approx(want, rel=0.05)
    assert abs(world.pose[1]) < 0.01 and abs(world.pose[2]) < math.radians(0.5)  # straight


def test_a_pivot_turns_at_the_track_width_rate_over_the_skid(write_field, capsys) -> None:
    """The model: omega = (v_right - v_left) / (track_width * skid). Skid comes from the contacts."""
    f = load_field(write_field(OPEN))
    world = MujocoWorld(f, seed=0)
    v = tread_percent(70, f.robot) * f.robot.tread_speed
    right, left = 70, 120  # right forward, left back at the same speed
    assert tread_percent(left, f.robot) * f.robot.tread_speed == pytest.approx(-v)
    _drive(world, 1.0, left, right)
    h0, start = world.tank.state.heading, world.pose[:2]
    _drive(world, 4.0, left, right)
    omega = (world.tank.state.heading - h0) / 4.0
    ideal = 2 * v / f.robot.track_width
    skid = ideal / omega
    with capsys.disabled():
        print(f"\n  MuJoCo pivot: {omega:.3f} rad/s against {ideal:.3f} ideal: skid {skid:.2f}")
    assert omega > 0  # counter-clockwise
    # Skid steering loses turn rate to the treads' sideways scrub: more than 1, and a tank that still turns.
    assert 1.2 < skid < 4.0
    assert math.dist(world.pose[:2], start) < 0.1  # on the spot


def test_ranges_to_a_wall_a_bed_and_a_plant_match_their_geometry(write_field) -> None:
    f = load_field(write_field("""
beds: {count: 2, width: 0.8, length: 4.0}
aisle_width: 0.9
headland: 3.0
plants: {layout: plants, spacing: 1.0, radius: 0.1, height: [0.4, 0.4]}
obstacles: [{name: wall, box: [6.0, -5.0, 6.1, 5.0]}]
start: {x: 3.5, y: 0.0, heading: 0}
home: {x: -1.0, y: 0.0}
lidar: {noise: 0.01, dropout: 0, missed: 0, range: 3.0}
"""))
    world = MujocoWorld(f, seed=1)
    got: dict[int, list[int]] = {}
    for angle, mm in _drive(world, 2.0, 90, 90):
        got.setdefault(angle, []).append(mm)
    x, y, _ = world.pose
    # The wall ahead: 6.0 - x (the LIDAR at the reference point).
    assert np.mean(got[0]) / 1000 == pytest.approx(6.0 - x, abs=0.01)
    # A plant at 90 deg (left): plants at x = 0.5, 1.5, 2.5, 3.5 on the lower line of bed 0 (y = 0.45),
    # centres 0.1 inside it: the one at x = 3.5 is straight left, its near face at y = 0.45.
    assert np.mean(got[90]) / 1000 == pytest.approx(0.45 - y, abs=0.01)
    # At 270 deg (right) the plant at x = 3.5 on the upper line of bed 1 (y = -0.45) faces it.
    assert np.mean(got[270]) / 1000 == pytest.approx(0.45 + y, abs=0.01)
    low = MujocoWorld(load_field(write_field(f"""
beds: {{count: 2, width: 0.8, length: 4.0, height: 0.3}}
aisle_width: 0.9
headland: 3.0
plants: {{layout: plants, spacing: 1.0, radius: 0.1, height: [0.5, 0.5]}}
start: {{x: 3.0, y: 0.0, heading: 0}}
home: {{x: -1.0, y: 0.0}}
lidar: {{noise: 0.01, dropout: 0, missed: 0}}
""", "bed.yaml")), seed=2)
    bed: dict[int, list[int]] = {}
    for angle, mm in _drive(low, 2.0, 90, 90):
        bed.setdefault(angle, []).append(mm)
    # The scan (0.25 m) is below the 0.3 m bed: between plants it meets the bed's side, 0.45 / sin(a) away.
    assert np.mean(bed[120]) / 1000 == pytest.approx(0.45 / math.sin(math.radians(120)), abs=0.01)
    # Noise: the spread of one angle's readings is the field's 10 mm.
    assert np.std(got[0]) / 1000 == pytest.approx(0.01, rel=0.5)


def test_the_scan_meets_the_ground_when_tilted_and_passes_over_low_plants(write_field) -> None:
    tilted = MujocoWorld(load_field(write_field(OPEN.replace("missed: 0}", "missed: 0, tilt_deg: 10, height: 0.3}"))), 0)
    seen = dict(_drive(tilted, 1.0, 90, 90))
    # Dipped 10 deg ahead: the ray ahead meets the ground 0.3 / sin(10 deg) = 1.73 m along it (1.70 m ahead).
    assert seen[0] / 1000 == pytest.approx(0.3 / math.sin(math.radians(10)), abs=0.01)
    assert seen[180] == 0  # behind, it rises: nothing within range
    low = load_field(write_field("""
beds: {count: 3, width: 0.8, length: 10.0, height: 0.1}
aisle_width: 0.9
headland: 2.0
plants: {height: [0.15, 0.2]}
start: {aisle: 0, x: 5.0, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0, dropout: 0, missed: 0, height: 0.25}
""", "low.yaml"))
    scan = dict(_drive(MujocoWorld(low, 0), 1.0, 90, 90))
    assert scan[90] == 0 and scan[270] == 0  # the plants are below the scan: the rows are not seen


def test_a_lidar_mounted_turned_sees_the_wall_at_its_own_angle(write_field) -> None:
    # a wall 1 m ahead of the reference point; the LIDAR 0.2 m ahead, its angle 0 facing the robot's left
    wall = OPEN + "obstacles: [{name: wall, box: [4.0, -5.0, 4.1, 5.0], height: 0.5}]\n"
    turned = load_field(write_field(wall.replace("missed: 0}", "missed: 0, offset: [0.2, 0.0], yaw: 90}")))
    seen = dict(_drive(MujocoWorld(turned, 0), 1.0, 90, 90))
    assert seen[270] / 1000 == pytest.approx(0.8, abs=0.01)  # its angle 270: the robot's heading
    assert seen[0] == 0 or seen[0] / 1000 > 2.5  # its angle 0: along the wall, no return near


def test_a_contact_with_a_wall_is_a_collision_the_ground_is_not(write_field) -> None:
    f = load_field(write_field(OPEN + "obstacles: [{name: wall, box: [4.0, -5.0, 4.1, 5.0], height: 0.5}]\n"))
    world = MujocoWorld(f, seed=0)
    _drive(world, 2.0, 60, 60)  # 0.25 m/s; the front is 0.7 m from the wall
    assert world.collisions == [] and not world.in_contact
    _drive(world, 3.0, 60, 60)
    assert len(world.collisions) == 1
    c = world.collisions[0]
    assert c.what == "wall" and c.x == pytest.approx(4.0 - 0.3, abs=0.02) and 2.0 < c.time < 5.0
    assert world.pose[0] < 4.0 - 0.3 + 0.02  # the wall held it
    r = world.data.xmat[world.scene.tank_body].reshape(3, 3)
    assert abs(r[2, 0]) < math.sin(math.radians(2))  # and level: the treads do not climb it (only the hull meets it)
    assert world.clearance == pytest.approx(0.0, abs=0.02)
    _drive(world, 2.0, 120, 120)  # back off, then into it again: a second collision
    assert not world.in_contact
    _drive(world, 5.0, 60, 60)
    assert len(world.collisions) == 2


def test_a_timed_obstacle_is_there_only_while_it_is(write_field) -> None:
    f = load_field(write_field(OPEN + "obstacles: [{name: person, circle: [4.5, 0], radius: 0.2, from: 1, to: 3}]\n"))
    world = MujocoWorld(f, seed=0)
    ahead = []
    for _ in range(400):
        ahead += [(world.time, mm) for angle, mm in world.advance(0.01, 90, 90) if angle == 0]
    # Before 1 s and after 3 s nothing within range ahead; meanwhile the person's near side, 1.3 m away.
    assert {mm for t, mm in ahead if t < 0.95} == {0}
    assert {mm for t, mm in ahead if t > 3.05} == {0}
    during = [mm for t, mm in ahead if 1.05 < t < 2.95]
    assert during and all(mm / 1000 == pytest.approx(4.5 - 0.2 - 3.0, abs=0.005) for mm in during)
    assert world.collisions == []


def test_slopes_tilt_gravity_and_bumps_shape_the_ground(write_field) -> None:
    f = load_field(write_field(OPEN + "terrain: {slope_along_deg: 6, slope_across_deg: -4, "
                                      "bumps: {height: 0.04, wavelength: 1.0}}\n"))
    gx, gy, gz = field_gravity(f)
    assert math.hypot(gx, gy, gz) == pytest.approx(9.81)
    assert gx == pytest.approx(-9.81 * math.sin(math.radians(6)))  # downhill is -x
    assert gy > 0  # the ground falls towards +y
    world = MujocoWorld(f, seed=0)
    # The ground under a ray cast straight down is the bumps' height there.
    m, d = world.model, world.data
    for x, y in ((1.3, 2.1), (7.7, -3.2), (-0.4, 0.9)):
        dist = mujoco.mj_ray(m, d, np.array([x, y, 1.0]), np.array([0.0, 0.0, -1.0]), None, 1, world.scene.tank_body,
                             np.zeros(1, np.int32))
        assert 1.0 - dist == pytest.approx(float(ground_height(f, x, y)), abs=2e-3)
    heights = ground_height(f, np.linspace(-5, 5, 200)[None, :], np.linspace(-5, 5, 200)[:, None])
    assert heights.max() - heights.min() == pytest.approx(0.04, abs=1e-3)
    # Parked across the slope on its wheels' brakes, it stays put (friction 0.8 against tan 7 deg).
    x0 = world.pose
    _drive(world, 2.0, 90, 90)
    assert math.dist(world.pose[:2], x0[:2]) < 0.02


@pytest.mark.parametrize("terrain, heading", [("slope_along_deg: 6", 180), ("slope_along_deg: 6", -73),
                                              ("slope_across_deg: 6", 0)])
def test_stopped_on_a_slope_the_treads_hold(write_field, terrain: str, heading: float) -> None:
    """A stopped controller brakes and static friction holds (0.8 against tan 6 deg): no creep.

    MuJoCo's soft friction let the parked tank slide 2.3-2.6 mm/s on 6 deg, and the wheel servos'
    droop let the load turn the wheels: terrain_along_6 slid onto a plant line standing in its call.
    """
    f = load_field(write_field(OPEN.replace("heading: 0", f"heading: {heading}") + f"terrain: {{{terrain}}}\n"))
    world = MujocoWorld(f, seed=0)
    _drive(world, 1.0, 70, 70)  # driving, then stopped
    _drive(world, 1.0, 90, 90)
    before = world.pose
    _drive(world, 20.0, 90, 90)
    assert math.dist(world.pose[:2], before[:2]) < 0.5e-3
    _drive(world, 2.0, 70, 70)  # the brake lets go: it drives off again
    assert math.dist(world.pose[:2], before[:2]) > 0.2


def test_past_its_friction_limit_the_tank_slides(write_field) -> None:
    """The noslip pass holds only what Coulomb friction holds: friction 0.3 against tan 25 deg slides."""
    f = load_field(write_field(OPEN + "robot: {friction: 0.3}\nterrain: {slope_across_deg: 25}\n"))
    world = MujocoWorld(f, seed=0)
    before = world.pose
    _drive(world, 2.0, 90, 90)
    assert before[1] - world.pose[1] > 1.0  # the ground rises towards +y


def test_a_wheel_at_its_torque_limit_does_not_overshoot(write_field) -> None:
    """The gearmotor's rotor inertia: from rest into a pivot, no wheel spins past its target by a third.

    Without it a servo at its torque limit spun a wheel 16 rad/s in one step (a target of 1.5).
    """
    f = load_field(write_field(OPEN))
    world = MujocoWorld(f, seed=0)
    sc = world.scene
    target = tread_percent(82, f.robot) * f.robot.tread_speed / sc.wheel_radius
    peak = 0.0
    for _ in range(200):
        world.advance(0.01, 82, 107)
        peak = max(peak, float(np.abs(world.data.qvel[np.concatenate([sc.left_dofs, sc.right_dofs])]).max()))
    assert peak < 1.33 * abs(target)


def test_the_same_run_twice_is_identical(write_field) -> None:
    f = load_field(FIELDS_DIR / "default.yaml")
    a, b = MujocoWorld(f, seed=3), MujocoWorld(f, seed=3)
    for i in range(300):
        cmd = (70, 75) if i < 150 else (80, 65)
        assert a.advance(0.01, *cmd) == b.advance(0.01, *cmd)
        assert a.sample_times == b.sample_times
    assert a.pose == b.pose and a.data.qpos.tolist() == b.data.qpos.tolist()
    c = MujocoWorld(f, seed=4)  # another seed: other noise, the same physics
    c_meas = [c.advance(0.01, 70, 75) for _ in range(10)]
    a2 = MujocoWorld(f, seed=3)
    assert [a2.advance(0.01, 70, 75) for _ in range(10)] != c_meas


def test_any_interval_lengths_give_samples_at_their_times(write_field) -> None:
    """sim serve advances by whatever real time passed: the samples stay in order, one slot each."""
    f = load_field(write_field(OPEN))
    world = MujocoWorld(f, seed=0)
    slots: list[float] = []
    for dt in [0.0023, 0.0007, 0.011, 0.0, 0.005] * 40:
        world.advance(dt, 70, 70)
        slots += world.sample_times
    assert slots == sorted(slots) and len(slots) == len(set(slots))
    assert slots[-1] < world.time
    assert len(slots) == math.ceil(world.time * world.lidar.rate - 1e-9)  # every slot, none twice
