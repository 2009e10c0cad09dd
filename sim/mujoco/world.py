"""The MuJoCo world: the same interface as :class:`rowpilot.sim.world.World`, with contact dynamics and a 3D scan.

::

    world = MujocoWorld(field, seed=0)
    meas = world.advance(dt, left, right)   # LIDAR measurements sampled during dt, in order
    world.time, world.pose, world.flags(), world.collisions

``advance`` sets each tread's wheel servos to the speed the motor mapping
gives (:func:`rowpilot.sim.robot.tread_percent`, as the 2D world; its
``slip``, ``skid`` and ``accel`` are left to the contacts and the mass); a
tread whose speed is 0 is braked, its wheels held where they stopped
(:data:`~rowpilot.sim.mujoco.scene.BRAKE_SLACK`),
steps the physics at :data:`~rowpilot.sim.mujoco.scene.PHYSICS_HZ` up to the
end of the interval, and casts each LIDAR sample as a ray at its own time:
from the LIDAR site's pose at that moment, interpolated between the two
physics steps around it, in the direction its angle makes in the tilted
scan plane. The ray sees the ground and every solid of the field, so on a
bump the scan can meet the ground or pass over short plants. Noise,
dropouts, missed angles and the packets are :class:`SpinningLidar`'s, drawn
exactly as the 2D world draws them.

A **collision** is a contact between the robot's hull (the wheels touch
only the ground; the treads run under the hull's outline) and a bed, plant
or obstacle (the ground is not one): recorded
(time, pose, what) when it begins after the robot was free. Free means
:data:`FREE_M` of plan clearance (the footprint against the field's 2D
geometry), not a contact that breaks for a step: a robot pushing on a
plant chatters on and off it, and that is one collision. MuJoCo's contacts
then push back; nothing holds the robot in place as the 2D world does.

Deterministic: one MjData, stepped in one thread, from the same model.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from rowpilot.sim.field import Field
from rowpilot.sim.geometry import Footprint
from rowpilot.sim.lidar import SpinningLidar
from rowpilot.sim.mujoco.scene import (CONTACT_SOLID, GROUP_ABSENT, GROUP_SOLID, PHYSICS_HZ, RAY_GROUPS, Scene,
                                       build_scene, ground_height)
from rowpilot.sim.robot import TankState, tread_percent
from rowpilot.sim.world import Collision

__all__ = ["MujocoWorld"]

SETTLE_S = 0.5  # s of physics before t = 0: the suspension sags onto the ground (not part of the run)
FREE_M = 0.02  # m of plan clearance after a contact before touching again is a new collision
_TIME_EPS = 1e-9  # s: a physics step ending within this of an interval's end ends the interval


class _Tank:
    """What the metrics and the session read of the 2D world's tank: ``state`` (x, y, unwrapped heading, tread speeds)."""

    def __init__(self, x: float, y: float, heading: float, reach: float) -> None:
        self.state = TankState(x, y, heading)
        self.travel = 0.0  # a bound on how far any footprint point has moved (m)
        self.reach = reach


class MujocoWorld:
    """A field in MuJoCo behind :class:`rowpilot.sim.world.World`'s interface (the module docstring)."""

    def __init__(self, field: Field, seed: int = 0) -> None:
        self.field = field
        self.seed = seed
        self.scene: Scene = build_scene(field)
        m = self.model = self.scene.model
        d = self.data = mujoco.MjData(m)
        self.ts = m.opt.timestep
        x0, y0, h0 = field.start
        spec = field.robot
        self.tank = _Tank(x0, y0, h0, math.hypot(spec.length / 2, spec.width / 2))
        self._braked = {"left": False, "right": False}  # a side stopped: its wheels held where they stopped
        self._place(x0, y0, h0)
        self.lidar = SpinningLidar(field.lidar, seed)
        self.time = 0.0
        self.collisions: list[Collision] = []
        self.in_contact = False
        self.sample_times: list[float] = []
        self._steps = 0  # physics steps since t = 0; the physics is at self._steps * ts, never behind self.time
        # The LIDAR site's pose (x, y, z, then its matrix row by row) one step before the physics' time, and at it.
        self._site_id = m.site("lidar").id
        self._touch = m.sensor_adr[m.sensor("touch").id]
        self._poses = np.empty((64, 12))
        self._site_before = self._site_now = np.concatenate([d.site_xpos[self._site_id], d.site_xmat[self._site_id]])
        self._speeds: dict[float, float] = {}  # servo command -> wheel angular speed target
        self._geomid = np.zeros(1, dtype=np.int32)
        self._pnt, self._vec = np.empty(3), np.empty(3)
        # A turn of angles' directions in the site's frame, laid out twice (as SpinningLidar's angles).
        self._local = self._local_of(range(720))
        # Timed obstacles: their geoms come and go at the first advance that starts at or after each change.
        first = self.scene.first_solid
        self._timed = [(first + i, s.window) for i, s in enumerate(field.solids) if math.isfinite(s.window[0])
                       or math.isfinite(s.window[1])]
        self._changes = [t for t in field.change_times() if t > 0.0]
        self._what = [s.what for s in field.solids]
        self._footprint = Footprint(field.at_time(0.0) if field.timed else field)
        self._exact: tuple[float, str | None] = self._footprint.clearance(x0, y0, h0)
        self._exact_at = (0.0, 0.0)  # (time, travel) the exact clearance was taken at

    # -- start -------------------------------------------------------------------
    def _place(self, x: float, y: float, heading: float) -> None:
        """Put the tank on the ground at the start pose and let its suspension settle (before t = 0)."""
        m, d = self.model, self.data
        spec = self.field.robot
        # On bumps: high enough that no wheel starts in the ground (the settling lets it down).
        z = 0.0
        if self.field.terrain.bump_height > 0.0:
            c, s = math.cos(heading), math.sin(heading)
            under = [(x + c * ax - s * ay, y + s * ax + c * ay) for ax in (-spec.length / 2, 0.0, spec.length / 2)
                     for ay in (-spec.track_width / 2, spec.track_width / 2)]
            z = max(float(ground_height(self.field, px, py)) for px, py in under) + 0.005
        d.qpos[:3] = (x, y, z)
        d.qpos[3:7] = (math.cos(heading / 2), 0.0, 0.0, math.sin(heading / 2))
        mujoco.mj_forward(m, d)
        self._set_targets(0.0, 0.0)
        for _ in range(int(round(SETTLE_S * PHYSICS_HZ))):
            mujoco.mj_step(m, d)
        d.time = 0.0
        mujoco.mj_kinematics(m, d)
        self._sync_tank()

    # -- state -------------------------------------------------------------------
    @property
    def pose(self) -> tuple[float, float, float]:
        """(x m, y m, heading rad in -pi..pi) of the reference point in the field's plane."""
        s = self.tank.state
        return s.x, s.y, math.remainder(s.heading, math.tau)

    @property
    def clearance(self) -> float:
        """Distance (m) from the footprint, in plan, to the nearest plant or obstacle now; 0 in contact."""
        return self._exact_now()[0]

    @property
    def nearest(self) -> str | None:
        return self._exact_now()[1]

    @property
    def clearance_bound(self) -> float:
        """A lower bound on :attr:`clearance` that costs nothing to read."""
        return self._exact[0] - (self.tank.travel - self._exact_at[1])

    def clearance_may_be_below(self, floor: float) -> bool:
        """False if :attr:`clearance` is shown to be at least ``floor`` (by the travel bound, else exactly)."""
        if self.clearance_bound >= floor:
            return False
        return self._exact_now()[0] < floor

    def _exact_now(self) -> tuple[float, str | None]:
        if self._exact_at[0] != self.time:
            s = self.tank.state
            self._exact = self._footprint.clearance(s.x, s.y, s.heading)
            self._exact_at = (self.time, self.tank.travel)
        return self._exact

    def flags(self) -> frozenset[str]:
        """The scheduled flags active now."""
        t = self.time
        return frozenset(w.flag for w in self.field.flags if w.active(t))

    # -- stepping ------------------------------------------------------------------
    def advance(self, dt: float, left: float, right: float) -> list[tuple[int, int]]:
        """Drive ``dt`` s under servo commands ``left``/``right``; the LIDAR measurements sampled meanwhile."""
        if dt < 0:
            raise ValueError("dt must be >= 0")
        t0, t1 = self.time, self.time + dt
        if self._changes and t0 >= self._changes[0]:
            self._objects_changed(t0)
        spec = self.field.robot
        self._set_targets(self._speed(left, spec), self._speed(right, spec))
        slots = self.lidar.slots_before(t1)
        rate = self.lidar.rate
        times = [k / rate for k in slots]
        m, d, ts = self.model, self.data, self.ts
        # The LIDAR site's poses (position, then its matrix) from one step before the physics' time on,
        # a row a step: the samples lie among them. A step's kinematics (d.site_*) are those of the state
        # it started from, so the pose at the end of the last step is worked out at the end.
        first_step = self._steps - 1
        poses = self._poses
        need = int((t1 - self._steps * ts) / ts) + 3
        if need > len(poses):
            poses = self._poses = np.empty((2 * need, 12))
        poses[0] = self._site_before
        poses[1] = self._site_now
        n = 1
        site = self._site_id
        sensor, touch = d.sensordata, self._touch
        while self._steps * ts < t1 - _TIME_EPS:
            mujoco.mj_step(m, d)
            self._steps += 1
            if sensor[touch] > 0.0:
                self._contacts()
            poses[n, :3] = d.site_xpos[site]
            poses[n, 3:] = d.site_xmat[site]
            n += 1
        if n > 1:
            mujoco.mj_kinematics(m, d)
            poses[n, :3] = d.site_xpos[site]
            poses[n, 3:] = d.site_xmat[site]
            self._site_before, self._site_now = poses[n - 1].copy(), poses[n].copy()
            self._sync_tank()
        n += 1
        self.time = t1
        if self.in_contact and sensor[touch] == 0.0 and self._exact_now()[0] >= FREE_M:
            self.in_contact = False
        self.sample_times = times
        if not times:
            return []
        return self._measure(slots, times, poses[:n], first_step)

    def _speed(self, command: float, spec) -> float:
        w = self._speeds.get(command)
        if w is None:
            w = self._speeds[command] = tread_percent(command, spec) * spec.tread_speed / self.scene.wheel_radius
        return w

    def _set_targets(self, left: float, right: float) -> None:
        """Each side's wheel speed target; a side at 0 brakes: its servos hold the wheels' angles of that moment."""
        sc = self.scene
        self._set_side("left", sc.left_actuators, sc.left_angles, left)
        self._set_side("right", sc.right_actuators, sc.right_angles, right)

    def _set_side(self, side: str, actuators: np.ndarray, angles: np.ndarray, target: float) -> None:
        # The servo force is gain * ctrl + bias1 * angle + bias2 * speed: a velocity servo (kv, 0, -kv) on
        # the target speed while driving, a position servo (kp, -kp, -kv) on the angles held while braked.
        m, d, sc = self.model, self.data, self.scene
        braked = target == 0.0
        if braked != self._braked[side]:
            self._braked[side] = braked
            kp = sc.brake_kp if braked else 0.0
            m.actuator_gainprm[actuators, 0] = kp if braked else sc.servo_kv
            m.actuator_biasprm[actuators, 1] = -kp
            if braked:
                d.ctrl[actuators] = d.qpos[angles]
        if not braked:
            d.ctrl[actuators] = target

    def _contacts(self) -> None:
        """A step began in contact with a solid (the sensor says so): a new collision if the robot was free."""
        if self.in_contact:
            return
        self.in_contact = True  # until it is FREE_M clear (advance checks once a tick)
        d = self.data
        first, count = self.scene.first_solid, self.scene.solid_count
        what = "?"
        for g1, g2 in d.contact.geom.tolist():
            for g in (g1, g2):
                if first <= g < first + count:
                    what = self._what[g - first]
        # The contacts are those of the state the step started from: so are the time and pose recorded.
        body = self.scene.tank_body
        x, y = (float(v) for v in d.xpos[body][:2])
        self.collisions.append(Collision((self._steps - 1) * self.ts, x, y, _yaw(d.xquat[body]), what))

    def _objects_changed(self, t: float) -> None:
        """A timed obstacle appeared or went: its geom takes part (contacts, rays) only while present."""
        while self._changes and self._changes[0] <= t:
            self._changes.pop(0)
        m = self.model
        for gid, (start, end) in self._timed:
            present = start <= t < end
            m.geom_contype[gid] = m.geom_conaffinity[gid] = CONTACT_SOLID if present else 0
            m.geom_group[gid] = GROUP_SOLID if present else GROUP_ABSENT
        self._footprint = Footprint(self.field.at_time(t))
        s = self.tank.state
        self._exact = self._footprint.clearance(s.x, s.y, s.heading)
        self._exact_at = (self.time, self.tank.travel)

    def _sync_tank(self) -> None:
        """The tank's plan pose (heading unwrapped, as the 2D tank's), its travel bound and tread speeds."""
        d, body = self.data, self.scene.tank_body
        s, tank = self.tank.state, self.tank
        x, y = (float(v) for v in d.xpos[body][:2])
        turn = math.remainder(_yaw(d.xquat[body]) - s.heading, math.tau)
        tank.travel += math.hypot(x - s.x, y - s.y) + abs(turn) * tank.reach
        s.x, s.y, s.heading = x, y, s.heading + turn
        qvel, r, n = d.qvel, self.scene.wheel_radius, len(self.scene.left_dofs)
        s.v_left = sum(float(qvel[i]) for i in self.scene.left_dofs) / n * r
        s.v_right = sum(float(qvel[i]) for i in self.scene.right_dofs) / n * r

    # -- the scan ----------------------------------------------------------------
    def _measure(self, slots: range, times: list[float], poses: np.ndarray, first_step: int) -> list[tuple[int, int]]:
        """Cast each sample from the site's pose at its time, interpolated between the physics steps around it.

        About ten samples a tick: plain floats cost less than numpy's per-call overhead here.
        """
        rows = poses.tolist()
        last = len(rows) - 2
        inv = 1.0 / self.ts
        k0 = slots.start % 360
        local = self._local if len(times) <= 360 else self._local_of(slots)
        if len(times) > 360:
            k0 = 0
        m, d, gid = self.model, self.data, self._geomid
        pnt, vec = self._pnt, self._vec
        dist = []
        for j, t in enumerate(times):
            u = t * inv - first_step
            i = min(int(u), last)
            a = u - i
            p, q = rows[i], rows[i + 1]
            x, y, z, r00, r01, r02, r10, r11, r12, r20, r21, r22 = (pv + a * (qv - pv) for pv, qv in zip(p, q))
            lx, ly = local[k0 + j]
            # The site's x and y axes (its matrix's columns) span the scan plane.
            dx, dy, dz = r00 * lx + r01 * ly, r10 * lx + r11 * ly, r20 * lx + r21 * ly
            norm = math.sqrt(dx * dx + dy * dy + dz * dz)  # (interpolated matrices are nearly orthonormal)
            pnt[0], pnt[1], pnt[2] = x, y, z
            vec[0], vec[1], vec[2] = dx / norm, dy / norm, dz / norm
            r = mujoco.mj_ray(m, d, pnt, vec, RAY_GROUPS, 1, -1, gid)
            dist.append(r if r >= 0.0 else math.inf)
        packets, sent = self.lidar.packets(slots, dist)
        if sent is not None:
            self.sample_times = [t for t, ok in zip(self.sample_times, sent) if ok]
        return packets

    def _local_of(self, slots: range) -> list[tuple[float, float]]:
        """Each sample's direction in the site's scan plane (cos, sin of its angle); the site carries the tilt."""
        return list(zip(np.cos(self.lidar.radians(slots)).tolist(), np.sin(self.lidar.radians(slots)).tolist()))


def _yaw(q: np.ndarray) -> float:
    """Heading (rad) of a body quaternion (w, x, y, z): where its x axis points in plan."""
    w, x, y, z = (float(v) for v in q)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
