"""The MuJoCo scene of a field: MJCF built in code from the field file, nothing written by hand per field.

What it holds (docs/mujoco.md has the reasons and the figures):

- **The ground**: an infinite plane, or, with ``terrain.bumps``, a height
  field over the field and 3 m around it (an egg-crate ``bump_height`` crest
  to trough, sampled at least 8 points a wavelength) above a plane at its
  troughs. A slope (``slope_along_deg``, ``slope_across_deg``) tilts gravity
  instead of the scene: the whole field lies on one plane, so the field's
  coordinates stay the plane's and every pose the metrics read is in them.
- **The field's solids** (:attr:`Field.solids`): beds, canopies, plants
  and obstacles as boxes and upright cylinders from below the lowest ground
  to their ``top`` (their tops level, as a bed former leaves them; the
  bumps are the aisles' and headlands').
- **The tank**: a box hull (``length`` x ``width``, 7 to 22 cm above the
  ground) on :data:`WHEELS_PER_SIDE` wheels a side along each tread's centre
  line (``track_width`` apart), each on a sprung, damped slide (the road
  wheels' suspension: a rigid hull on eight rigid contacts is
  hyperstatic, and MuJoCo's contacts then chatter) and a hinge driven by a
  velocity servo (the gearmotor's rotor inertia on it, :data:`WHEEL_ARMATURE`),
  which holds the wheel where it stopped while its tread is
  at rest (the controller's brake, :data:`BRAKE_SLACK`). Mass ``robot.mass``,
  tread-ground friction ``robot.friction`` (static friction held by MuJoCo's
  noslip pass); skid, slip and sinking come from the contacts.
- **The LIDAR's site**: ``lidar.offset`` ahead/left of the reference point,
  ``lidar.height`` above the ground, its angle 0 turned ``lidar.yaw`` from the
  heading, and the scan plane pitched ``lidar.tilt_deg`` about the robot's
  left axis (the robot's front dips, whichever way the sensor faces).

A contact sensor counts the robot's contacts with the solids each step
(the world reads one number; the contacts themselves only when it rises).

Geom groups: 0 the ground, 1 the solids, 2 the robot, 3 a timed obstacle
while it is absent; the LIDAR's rays see groups 0 and 1.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import mujoco
import numpy as np

from rowpilot.sim.field import Field, Solid

__all__ = ["Scene", "build_scene", "field_gravity", "ground_height", "PHYSICS_HZ", "WHEELS_PER_SIDE", "CONTACT_SOLID"]

PHYSICS_HZ = 500  # physics steps per simulated second (the floor)
WHEELS_PER_SIDE = 4
WHEEL_RADIUS = 0.06  # m, at most; a short robot gets smaller wheels (see _wheels)
HULL_BOTTOM, HULL_TOP = 0.07, 0.22  # m above the ground at rest
WHEEL_MASS_SHARE = 0.01  # of robot.mass, per wheel
SAG = 0.01  # m, the suspension's static deflection (sets its stiffness)
DAMPING_RATIO = 0.7  # of the suspension's critical damping
# The wheel servos: torque up to twice what breaks a loaded wheel's traction on flat ground (the
# motors can spin the treads; what limits the robot is friction), and a gain that holds the speed
# within SERVO_DROOP m/s of its target up to that torque.
TORQUE_OVER_TRACTION = 2.0
SERVO_DROOP = 0.005  # m/s
# Each wheel's hinge carries its gearmotor's rotor, seen through the gearbox (MuJoCo's armature): a
# rotor of 4e-6 kg m^2 (a 37 mm gearmotor's) through 50:1. Without it a wheel is 0.3 kg on 6 cm,
# 4e-4 kg m^2, and a servo at its torque limit (integrated explicitly: only its unclamped damping is
# implicit) spins it 16 rad/s in one 2 ms step: in every pivot the wheels chattered between +-17 rad/s
# for a target of 1.5, and the skid read 2.5 where it is 1.65 (1.66 at 0.01, 1.64 at 0.03 kg m^2).
WHEEL_ARMATURE = 0.01  # kg m^2
# A stopped motor controller brakes: a tread commanded to rest holds its wheels where they stopped (a
# position hold up to the motor's torque, as a controller holding zero speed on its encoder, or a
# shorted, geared motor, does), where the velocity servo alone would let the load turn them at its droop
# (0.3 mm/s facing up a 6 deg slope). The hold gives full torque at BRAKE_SLACK of tread travel.
BRAKE_SLACK = 0.001  # m
# MuJoCo's friction is soft: a contact loaded below its friction limit still slides, at a speed its
# force sets (2.3-2.6 mm/s for the tank parked on 6 deg, 1.2 mm/s on 3 deg). Coulomb's static
# friction holds it: tan 6 deg = 0.105 against friction 0.8. MuJoCo's noslip pass, after the main
# solver, takes that slip out of the friction forces (it leaves a contact past its limit sliding).
NOSLIP_ITERATIONS = 10
GROUND_MARGIN = 3.0  # m of terrain beyond the field's bounds
SUNK = 0.05  # m, how far below the lowest ground the solids reach
OTHER_FRICTION = 0.5  # beds, plants, obstacles (MuJoCo takes the larger of two geoms' friction)

GROUP_GROUND, GROUP_SOLID, GROUP_ROBOT, GROUP_ABSENT = 0, 1, 2, 3
# What touches what (MuJoCo's contype/conaffinity bits): the wheels the ground only, the hull the ground
# and the solids. The treads run under the hull's outline, the footprint the 2D world tests: what meets
# a plant or a wall is the hull. A wheel spinning against a wall climbed it (the tank stood on its tail).
CONTACT_GROUND, CONTACT_SOLID = 1, 2
RAY_GROUPS = np.array([1, 1, 0, 0, 0, 0], dtype=np.uint8)  # what the LIDAR sees: the ground and the solids


@dataclass
class Scene:
    """A compiled field: the model and what the world needs to find in it."""

    model: mujoco.MjModel
    xml: str
    first_solid: int  # geom id of field.solids[0]; the solids follow in order, the robot's geoms after them
    solid_count: int
    tank_body: int
    wheel_radius: float
    left_actuators: np.ndarray  # actuator ids of each side's wheels
    right_actuators: np.ndarray
    left_dofs: np.ndarray  # dof addresses of each side's wheel hinges
    right_dofs: np.ndarray
    left_angles: np.ndarray  # qpos addresses of each side's wheel hinges
    right_angles: np.ndarray
    servo_kv: float  # N m s/rad, the wheel servos' velocity gain
    brake_kp: float  # N m/rad, the hold's stiffness while a tread is stopped (BRAKE_SLACK)
    lidar_site: tuple[float, float, float]  # in the tank's body frame
    lidar_tilt: float  # rad, > 0 dips the front
    gravity: tuple[float, float, float]  # in the field's (the plane's) frame


def ground_height(field: Field, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
    """The bumps' height (m) above the field's plane at (x, y): 0 without bumps."""
    t = field.terrain
    if t.bump_height <= 0.0:
        return np.zeros_like(np.asarray(x, dtype=float) + np.asarray(y, dtype=float))
    px, py = _bump_phases(field)
    k = math.tau / t.bump_wavelength
    return 0.5 * t.bump_height * np.sin(k * np.asarray(x) + px) * np.sin(k * np.asarray(y) + py)


def _bump_phases(field: Field) -> tuple[float, float]:
    # Their own stream of the layout seed: the plants' layout and heights are the same with or without bumps.
    rng = np.random.default_rng(np.random.SeedSequence([field.layout_seed, 4]))
    return float(rng.uniform(0, math.tau)), float(rng.uniform(0, math.tau))


def field_gravity(field: Field) -> tuple[float, float, float]:
    """Gravity (m/s^2) in the frame of the field's plane: x along the beds, z its normal."""
    t = field.terrain
    a, b = math.tan(math.radians(t.slope_along_deg)), math.tan(math.radians(t.slope_across_deg))
    # The plane z = a x + b y: x runs along the beds up the slope, z is the normal, y completes the frame.
    ex = np.array([1.0, 0.0, a]) / math.hypot(1.0, a)
    ez = np.array([-a, -b, 1.0]) / math.sqrt(1.0 + a * a + b * b)
    ey = np.cross(ez, ex)
    g = np.array([0.0, 0.0, -9.81])
    return float(g @ ex), float(g @ ey), float(g @ ez)


def _fmt(*v: float) -> str:
    return " ".join(repr(round(float(x), 9)) for x in v)


def _yaw_quat(yaw: float) -> str:
    return _fmt(math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


def _wheels(field: Field) -> tuple[float, np.ndarray]:
    """The wheel radius and the wheels' positions along the hull (m ahead of the reference point)."""
    spec = field.robot
    r = min(WHEEL_RADIUS, spec.length / (2 * WHEELS_PER_SIDE))
    reach = spec.length / 2 - r
    return r, np.linspace(-reach, reach, WHEELS_PER_SIDE)


def _mjcf(field: Field) -> tuple[str, tuple[int, int]]:
    """The scene's MJCF, and the height field's (rows, columns) (0, 0 without one)."""
    spec, lidar, terrain = field.robot, field.lidar, field.terrain
    root = ET.Element("mujoco", model="rowpilot field")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(root, "option", timestep=repr(1.0 / PHYSICS_HZ), integrator="implicitfast", cone="elliptic",
                  noslip_iterations=str(NOSLIP_ITERATIONS), gravity=_fmt(*field_gravity(field)))
    world = ET.SubElement(root, "worldbody")
    friction = _fmt(spec.friction, 0.005, 0.0001)
    half_bump = 0.5 * terrain.bump_height
    shape = (0, 0)
    if terrain.bump_height > 0.0:
        xmin, ymin, xmax, ymax = field.bounds
        xmin, ymin, xmax, ymax = xmin - GROUND_MARGIN, ymin - GROUND_MARGIN, xmax + GROUND_MARGIN, ymax + GROUND_MARGIN
        cell = min(0.05, terrain.bump_wavelength / 8)
        shape = (int(math.ceil((ymax - ymin) / cell)) + 1, int(math.ceil((xmax - xmin) / cell)) + 1)
        asset = ET.SubElement(root, "asset")
        ET.SubElement(asset, "hfield", name="bumps", nrow=str(shape[0]), ncol=str(shape[1]),
                      size=_fmt((xmax - xmin) / 2, (ymax - ymin) / 2, terrain.bump_height, 0.1))
        ET.SubElement(world, "geom", name="bumps", type="hfield", hfield="bumps", group=str(GROUP_GROUND),
                      pos=_fmt((xmin + xmax) / 2, (ymin + ymax) / 2, -half_bump), friction=friction)
        # Beyond the height field: its troughs' level, a hair below so the two never both touch a wheel.
        ET.SubElement(world, "geom", name="ground", type="plane", size="0 0 1", group=str(GROUP_GROUND),
                      pos=_fmt(0, 0, -half_bump - 1e-3), friction=friction)
    else:
        ET.SubElement(world, "geom", name="ground", type="plane", size="0 0 1", group=str(GROUP_GROUND),
                      friction=friction)
    bottom = -half_bump - SUNK
    # The solids in one static body of their own: the contact sensor below counts the robot's contacts with it.
    solids = ET.SubElement(world, "body", name="field")
    for i, s in enumerate(field.solids):
        _solid(solids, i, s, bottom)

    r, along = _wheels(field)
    n = 2 * WHEELS_PER_SIDE
    wheel_mass = WHEEL_MASS_SHARE * spec.mass
    share = spec.mass / n  # each wheel's share of the load
    sprung = (spec.mass - n * wheel_mass) / n  # of the hull's, on each spring
    stiffness = sprung * 9.81 / SAG
    damping = DAMPING_RATIO * 2.0 * math.sqrt(stiffness * sprung)
    traction = spec.friction * share * 9.81 * r  # N m that break a wheel's traction on flat ground
    torque = TORQUE_OVER_TRACTION * traction
    kv = torque * r / SERVO_DROOP
    x0, y0, h0 = field.start
    tank = ET.SubElement(world, "body", name="tank", pos=_fmt(x0, y0, 0.0), quat=_yaw_quat(h0))
    ET.SubElement(tank, "freejoint", name="tank")
    hull_h = (HULL_TOP - HULL_BOTTOM) / 2
    ET.SubElement(tank, "geom", name="hull", type="box", group=str(GROUP_ROBOT),
                  pos=_fmt(0, 0, HULL_BOTTOM + hull_h), size=_fmt(spec.length / 2, spec.width / 2, hull_h),
                  mass=repr(spec.mass - n * wheel_mass), contype=str(CONTACT_GROUND | CONTACT_SOLID),
                  conaffinity=str(CONTACT_GROUND | CONTACT_SOLID))
    fx, fy = lidar.offset
    tilt, yaw = math.radians(lidar.tilt_deg), math.radians(lidar.yaw)
    # The mount turned by yaw about the body's z, then pitched about its y: q_tilt * q_yaw (at yaw 0 the
    # tilt's own quaternion, as before).
    ct, st, cy, sy = math.cos(tilt / 2), math.sin(tilt / 2), math.cos(yaw / 2), math.sin(yaw / 2)
    ET.SubElement(tank, "site", name="lidar", pos=_fmt(fx, fy, lidar.height),
                  quat=_fmt(ct * cy, st * sy, st * cy, ct * sy))
    actuator = ET.SubElement(root, "actuator")
    for side, y in (("left", spec.track_width / 2), ("right", -spec.track_width / 2)):
        for i, x in enumerate(along):
            name = f"{side}{i}"
            wheel = ET.SubElement(tank, "body", name=name, pos=_fmt(x, y, r))
            # springref: the spring's rest length, so the static load sags the wheel back to r below the hull
            ET.SubElement(wheel, "joint", name=f"{name}_spring", type="slide", axis="0 0 1",
                          stiffness=repr(stiffness), damping=repr(damping), springref=repr(-SAG))
            ET.SubElement(wheel, "joint", name=f"{name}_axle", type="hinge", axis="0 1 0",
                          armature=repr(WHEEL_ARMATURE))
            ET.SubElement(wheel, "geom", name=name, type="sphere", size=repr(r), mass=repr(wheel_mass),
                          group=str(GROUP_ROBOT), friction=friction, condim="3")
            ET.SubElement(actuator, "velocity", name=name, joint=f"{name}_axle", kv=repr(kv),
                          forcerange=_fmt(-torque, torque))
    sensor = ET.SubElement(root, "sensor")
    ET.SubElement(sensor, "contact", name="touch", subtree1="tank", body2="field", data="found")
    ET.indent(root)
    return ET.tostring(root, encoding="unicode"), shape


def _solid(world: ET.Element, i: int, s: Solid, bottom: float) -> None:
    h = (s.top - bottom) / 2
    attrs = {"name": f"solid{i}", "group": str(GROUP_ABSENT if s.window[0] > 0.0 else GROUP_SOLID),
             "friction": _fmt(OTHER_FRICTION, 0.005, 0.0001),
             "contype": str(CONTACT_SOLID), "conaffinity": str(CONTACT_SOLID)}
    if s.window[0] > 0.0:  # a timed obstacle absent at the start: no contacts, no rays until it comes
        attrs.update(contype="0", conaffinity="0")
    if s.shape == "box":
        ET.SubElement(world, "geom", type="box", pos=_fmt(s.x, s.y, bottom + h), size=_fmt(s.half[0], s.half[1], h),
                      quat=_yaw_quat(s.yaw), **attrs)
    else:
        ET.SubElement(world, "geom", type="cylinder", pos=_fmt(s.x, s.y, bottom + h), size=_fmt(s.half[0], h), **attrs)


def build_scene(field: Field) -> Scene:
    """Compile the field's scene (the height field's elevations are written into the compiled model)."""
    xml, shape = _mjcf(field)
    model = mujoco.MjModel.from_xml_string(xml)
    if shape != (0, 0):
        size = model.hfield_size[0]
        cx, cy = model.geom_pos[model.geom("bumps").id][:2]
        xs = cx + np.linspace(-size[0], size[0], shape[1])
        ys = cy + np.linspace(-size[1], size[1], shape[0])
        z = ground_height(field, xs[None, :], ys[:, None])
        # Rows run along y from -size[1], columns along x; 0..1 spans the bumps' crest to trough.
        model.hfield_data[:] = ((z + 0.5 * field.terrain.bump_height) / field.terrain.bump_height).ravel()
    first = model.geom("solid0").id if field.solids else model.ngeom
    r, _ = _wheels(field)

    def ids(side: str) -> np.ndarray:
        return np.array([model.actuator(f"{side}{i}").id for i in range(WHEELS_PER_SIDE)])

    def dofs(side: str) -> np.ndarray:
        return np.array([model.jnt_dofadr[model.joint(f"{side}{i}_axle").id] for i in range(WHEELS_PER_SIDE)])

    def angles(side: str) -> np.ndarray:
        return np.array([model.jnt_qposadr[model.joint(f"{side}{i}_axle").id] for i in range(WHEELS_PER_SIDE)])

    torque = float(model.actuator_forcerange[model.actuator("left0").id][1])

    lidar = field.lidar
    return Scene(
        model=model, xml=xml, first_solid=first, solid_count=len(field.solids), tank_body=model.body("tank").id,
        wheel_radius=r, left_actuators=ids("left"), right_actuators=ids("right"),
        left_dofs=dofs("left"), right_dofs=dofs("right"), left_angles=angles("left"), right_angles=angles("right"),
        servo_kv=float(model.actuator_gainprm[model.actuator("left0").id][0]), brake_kp=torque * r / BRAKE_SLACK,
        lidar_site=(lidar.offset[0], lidar.offset[1], lidar.height), lidar_tilt=math.radians(lidar.tilt_deg),
        gravity=field_gravity(field),
    )
