"""The simulated world: a field, the tank in it, its spinning LIDAR and the flag schedule.

The public API (``rowpilot sim`` and ``rowpilot sim serve`` both build on it)::

    world = World(field, seed=0)
    meas = world.advance(dt, left, right)   # LIDAR measurements sampled during dt, in order
    world.time, world.pose, world.flags(), world.collisions

``advance`` drives ``dt`` seconds under two servo commands (90 = stop), each
LIDAR angle measured from the pose the robot has when that angle is sampled.
The footprint touching a plant or an obstacle is a collision: it is recorded
(time, where, what) and the robot stops there; motion that would push on
into the object is refused, motion that frees it is allowed, and touching
again after being free is a new collision.

Obstacles with ``from``/``to`` in the field file (a person who walks away)
are seen by the LIDAR and collided with only while present; one that
appears on the robot counts as a collision, and the robot is held until it
goes.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, replace

import numpy as np

from rowpilot.sim.field import Field
from rowpilot.sim.geometry import Footprint, RayCaster
from rowpilot.sim.lidar import SpinningLidar
from rowpilot.sim.robot import Tank

__all__ = ["World", "Collision"]


@dataclass(frozen=True)
class Collision:
    time: float  # s
    x: float  # m, the robot's reference point where it stopped
    y: float
    heading: float  # rad
    what: str  # the plant line, plant or obstacle touched

    def to_json(self) -> dict:
        return {"t": round(self.time, 3), "x": round(self.x, 3), "y": round(self.y, 3),
                "heading_deg": round(math.degrees(self.heading), 1), "what": self.what}


class World:
    def __init__(self, field: Field, seed: int = 0) -> None:
        self.field = field
        self.seed = seed
        x, y, h = field.start
        self.tank = Tank(field.robot, x, y, h)
        self.lidar = SpinningLidar(field.lidar, seed)
        # Timed obstacles: the caster and the footprint see the objects present now,
        # rebuilt at each time one appears or goes (at the first tick that starts after it).
        self._changes = [t for t in field.change_times() if t > 0.0]
        present = field.at_time(0.0) if field.timed else field
        self.caster = RayCaster(present.segments, present.circles, field.lidar.range)
        self.footprint = Footprint(present)
        self.time = 0.0
        self.collisions: list[Collision] = []
        self.in_contact = False
        # The last exact clearance, when it was computed and the tank's travel then:
        # clearance now >= that - (travel since), so most ticks need no exact test.
        self._exact = self.footprint.clearance(x, y, h)
        self._exact_time = 0.0
        self._exact_travel = 0.0
        self.sample_times: list[float] = []  # times of the measurements the last advance returned
        self._refused: tuple[float, float, float, float, float] | None = None  # targets and pose refused
        self._offset = field.lidar.offset
        # The mounting rotation: the sensor's angle 0 points this far (rad) left of the robot's heading.
        self._yaw = math.radians(field.lidar.yaw)
        # The objects' time windows, this world's own: the operator (remove_obstacle) ends one early.
        self._segment_times = None if field.segment_times is None else field.segment_times.copy()
        self._circle_times = None if field.circle_times is None else field.circle_times.copy()
        self.removed: list[tuple[float, str]] = []  # (time, name) of the obstacles the operator took away
        self._windows = field.flags
        self._flag_edges = sorted({w.start for w in self._windows} | {w.end for w in self._windows if w.end is not None})
        self._flags_span: tuple[float, float, frozenset[str]] = (0.0, -math.inf, frozenset())  # lo, hi, the set
        # The true distance at each angle from the pose the robot rests at (see _measure_still).
        self._still_key: tuple | None = None
        # The heading of the last tick driven straight, and the one whose turn of directions is worked out.
        self._straight_heading: float | None = None
        self._turn_heading: float | None = None
        self._turn_directions: tuple[list[float], list[float]] = ([], [])
        self._still_dist = np.full(360, np.nan)

    # -- state -----------------------------------------------------------------
    @property
    def pose(self) -> tuple[float, float, float]:
        """(x m, y m, heading rad in -pi..pi)."""
        s = self.tank.state
        return s.x, s.y, math.remainder(s.heading, math.tau)

    @property
    def clearance(self) -> float:
        """Distance (m) from the footprint to the nearest plant or obstacle now; 0 in contact."""
        return self._exact_now()[0]

    @property
    def nearest(self) -> str | None:
        """What the nearest plant line, plant or obstacle is."""
        return self._exact_now()[1]

    @property
    def clearance_bound(self) -> float:
        """A lower bound on :attr:`clearance` that costs nothing to read."""
        return self._exact[0] - (self.tank.travel - self._exact_travel)

    def clearance_may_be_below(self, floor: float) -> bool:
        """False if :attr:`clearance` is shown to be at least ``floor`` without computing it.

        The tank's travel bound first (free), then the footprint's objects
        near the floor (:meth:`Footprint.at_least`).
        """
        if self.clearance_bound >= floor:
            return False
        s = self.tank.state
        return not self.footprint.at_least(s.x, s.y, s.heading, self.tank.travel, floor)

    def _exact_now(self) -> tuple[float, str | None]:
        if self._exact_time != self.time:
            s = self.tank.state
            self._exact = self.footprint.clearance(s.x, s.y, s.heading)
            self._exact_time = self.time
            self._exact_travel = self.tank.travel
        return self._exact

    def flags(self) -> frozenset[str]:
        """The scheduled flags active now."""
        t = self.time
        lo, hi, active = self._flags_span
        if lo <= t < hi:
            return active
        # The set changes only where a window starts or ends: work it out once per span between them.
        active = frozenset(w.flag for w in self._windows if w.active(t))
        i = bisect.bisect_right(self._flag_edges, t)
        edges = self._flag_edges
        self._flags_span = (edges[i - 1] if i else -math.inf, edges[i] if i < len(edges) else math.inf, active)
        return active

    # -- stepping ----------------------------------------------------------------
    def advance(self, dt: float, left: float, right: float) -> list[tuple[int, int]]:
        """Drive ``dt`` s under servo commands ``left``/``right``; the LIDAR measurements sampled meanwhile."""
        if dt < 0:
            raise ValueError("dt must be >= 0")
        t0 = self.time
        t1 = t0 + dt
        if self._changes and t0 >= self._changes[0]:
            self._objects_changed(t0)
        tank = self.tank
        tank.command(left, right)
        slots = self.lidar.slots_before(t1)
        rate = self.lidar.rate
        times = [k / rate for k in slots]
        s = tank.state
        if self.in_contact and self._refused == (tank.target_left, tank.target_right, s.x, s.y, s.heading):
            # Pinned, and told to push the way that was refused from this very pose: refused again.
            self.time = t1
            self.sample_times = times
            return self._measure_still(slots, s.x, s.y, s.heading) if times else []
        self._refused = None
        saved = (s.x, s.y, s.heading, s.v_left, s.v_right)
        # At rest and told to stay: every sample of this interval is taken from the same pose.
        still = s.v_left == 0.0 and s.v_right == 0.0 and tank.target_left == 0.0 and tank.target_right == 0.0
        if self.field.robot.accel is None:
            xs, ys, hs = tank.sweep([t - t0 for t in times], dt)
        else:
            xs, ys, hs = self._drive(t0, t1, times, check=False)
        self.time = t1
        if self.clearance_bound <= 0.0 and self.clearance <= 0.0:
            # Contact somewhere in this interval: drive it again, testing every piece.
            s.x, s.y, s.heading, s.v_left, s.v_right = saved
            xs, ys, hs = self._drive(t0, t1, times, check=True)
            self._exact_time = -1.0  # the pose changed: recompute on demand
            if abs(s.x - saved[0]) + abs(s.y - saved[1]) + abs(s.heading - saved[2]) < 1e-6:
                # Refused at once (under a micrometre): the same push from here is refused again.
                self._refused = (tank.target_left, tank.target_right, s.x, s.y, s.heading)
        else:
            self.in_contact = False
        self.sample_times = times
        if not times:
            return []
        if still and (s.x, s.y, s.heading) == saved[:3]:
            return self._measure_still(slots, s.x, s.y, s.heading)
        return self._measure(slots, xs, ys, hs)

    def _present(self, t: float) -> Field:
        """The field's objects there at ``t``, by this world's windows (the operator may have shortened one)."""
        return replace(self.field, segment_times=self._segment_times, circle_times=self._circle_times).at_time(t)

    # -- the operator (rowpilot sim --operator) ------------------------------------
    def remove_obstacle(self, index: int) -> None:
        """Take obstacle ``index`` (Field.obstacles) away now: the LIDAR and collisions no longer see it."""
        o = self.field.obstacles[index]
        t = self.time
        if self._segment_times is not None:
            for i in o.segments:
                self._segment_times[i, 1] = min(float(self._segment_times[i, 1]), t)
        if self._circle_times is not None and o.circle is not None:
            self._circle_times[o.circle, 1] = min(float(self._circle_times[o.circle, 1]), t)
        self.removed.append((t, o.name))
        self._objects_changed(t)

    def remove_circles(self, indices: list[int]) -> None:
        """Take circles ``indices`` (Field.circles: clumps of canopy a grower tucked back) away now."""
        if not indices:
            return
        t = self.time
        times = self._circle_times
        if times is None:
            times = np.tile(np.array([-math.inf, math.inf]), (len(self.field.circles), 1))
        for i in indices:
            times[i, 1] = min(float(times[i, 1]), t)
        self._circle_times = times
        self._objects_changed(t)

    def circles_present(self) -> list[int]:
        """Indices (Field.circles) of the circles there now."""
        times, t = self._circle_times, self.time
        if times is None:
            return list(range(len(self.field.circles)))
        return [i for i in range(len(self.field.circles)) if float(times[i, 0]) <= t < float(times[i, 1])]

    def obstacles_present(self) -> list[int]:
        """Indices (Field.obstacles) of the obstacles there now."""
        t = self.time
        out = []
        for o in self.field.obstacles:
            if o.circle is not None and self._circle_times is not None:
                w = self._circle_times[o.circle]
            elif o.segments and self._segment_times is not None:
                w = self._segment_times[o.segments[0]]
            else:
                out.append(o.index)
                continue
            if float(w[0]) <= t < float(w[1]):
                out.append(o.index)
        return out

    def place(self, x: float, y: float, heading: float) -> None:
        """Put the robot down at (x, y, heading), at rest (an operator lifting it back into its aisle)."""
        tank = self.tank
        s = tank.state
        s.x, s.y, s.heading = x, y, heading
        tank.halt()
        self._objects_changed(self.time)  # the clearance bound held for the old pose only

    def _objects_changed(self, t: float) -> None:
        """A timed obstacle appeared or went: cast and collide against the objects present at ``t``."""
        while self._changes and self._changes[0] <= t:
            self._changes.pop(0)
        present = self._present(t)
        self.caster = RayCaster(present.segments, present.circles, self.field.lidar.range)
        self.footprint = Footprint(present)
        s = self.tank.state
        # The clearance bound holds only for the old objects: take an exact one now.
        self._exact = self.footprint.clearance(s.x, s.y, s.heading)
        self._exact_time = self.time
        self._exact_travel = self.tank.travel
        self._refused = None
        if self._exact[0] > 0.0:
            self.in_contact = False  # what it was pinned against has gone

    def _drive(self, t0: float, t1: float, times: list[float], check: bool):
        """Integrate to each sample time and to t1; the sensor poses at the sample times.

        With ``check``, test the footprint after every piece. In the first
        piece that ends in contact, find the moment of contact (bisection, to
        a microsecond), stop there, record the collision (unless already in
        contact) and stay put for the rest of the interval. Where the robot
        stops does not depend on how the interval is cut into pieces.
        """
        tank = self.tank
        s = tank.state
        xs, ys, hs = [], [], []
        t = t0
        stuck = False
        for tk in (*times, t1):
            h = tk - t
            if h > 0 and not stuck:
                before = (s.x, s.y, s.heading, s.v_left, s.v_right)
                tank.step(h)
                if check:
                    clearance, what = self.footprint.clearance(s.x, s.y, s.heading)
                    if clearance <= 0.0:
                        contact = t + self._free_for(before, h)
                        tank.halt()
                        stuck = True
                        if not self.in_contact:
                            self.collisions.append(
                                Collision(contact, s.x, s.y, math.remainder(s.heading, math.tau), what or "?")
                            )
                        self.in_contact = True
            t = tk
            xs.append(s.x)
            ys.append(s.y)
            hs.append(s.heading)
        if stuck:
            tank.halt()
        xs.pop(), ys.pop(), hs.pop()  # the pose at t1 is not a sample
        return xs, ys, hs

    def _free_for(self, before: tuple[float, float, float, float, float], h: float) -> float:
        """From state ``before``, how long the robot can drive before contact; leaves it there."""
        tank = self.tank
        s = tank.state
        lo, hi = 0.0, h  # free after lo, in contact after hi
        while hi - lo > 1e-6:
            mid = 0.5 * (lo + hi)
            s.x, s.y, s.heading, s.v_left, s.v_right = before
            tank.step(mid)
            if self.footprint.clearance(s.x, s.y, s.heading)[0] > 0.0:
                lo = mid
            else:
                hi = mid
        s.x, s.y, s.heading, s.v_left, s.v_right = before
        if lo > 0.0:
            tank.step(lo)
        return lo

    def _measure(self, slots: range, xs: list[float], ys: list[float], hs: list[float]) -> list[tuple[int, int]]:
        """The packets of samples ``slots`` taken from poses (xs, ys, hs), one each."""
        fx, fy = self._offset
        if fx or fy:
            h = np.array(hs)
            ch, sh = np.cos(h), np.sin(h)
            xs = (np.array(xs) + fx * ch - fy * sh).tolist()
            ys = (np.array(ys) + fx * sh + fy * ch).tolist()
        s = self.tank.state
        self.caster.follow(s.x, s.y)
        return self._packets(slots, self.caster.cast_few(xs, ys, *self._directions(slots, hs)))

    def _directions(self, slots: range, hs: list[float]) -> tuple[list[float], list[float]]:
        """cos and sin of each sample's world angle (its pose's heading + its LIDAR angle), numpy's.

        A robot driving straight keeps one heading for seconds: from the
        second such tick on, the directions of a whole turn at that heading
        are worked out at once and sliced (the same angles, elementwise).
        """
        if self._yaw:
            yaw = self._yaw
            hs = [h + yaw for h in hs]
        n = len(hs)
        h0 = hs[0]
        if n <= 360 and hs.count(h0) == n:
            if self._turn_heading != h0 and self._straight_heading == h0:
                a = self.lidar.turn_radians(h0)
                self._turn_directions = (np.cos(a).tolist(), np.sin(a).tolist())
                self._turn_heading = h0
            self._straight_heading = h0
            if self._turn_heading == h0:
                i = slots.start % 360
                c, sn = self._turn_directions
                return c[i:i + n], sn[i:i + n]
        angle = np.array(hs) + self.lidar.radians(slots)
        return np.cos(angle).tolist(), np.sin(angle).tolist()

    def _measure_still(self, slots: range, x: float, y: float, heading: float) -> list[tuple[int, int]]:
        """:meth:`_measure` with every sample from pose (x, y, heading): each angle is cast once per pose.

        A robot at rest (Idle, waiting at home, pinned against a plant) sees
        the same true distance at an angle every turn; only the noise differs.
        The distances are those ``_measure`` would cast, ray for ray.
        """
        self.caster.follow(x, y)
        key = (x, y, heading, self.caster, self.caster.culled_around)
        if self._still_key != key:
            self._still_key = key
            self._still_dist = np.full(360, np.nan)
        cache = self._still_dist
        angles = self.lidar.angles(slots)
        dist = cache[angles]
        missing = np.isnan(dist)
        if missing.any():
            h = np.array([heading])
            ox, oy = np.array([x]), np.array([y])
            fx, fy = self._offset
            if fx or fy:
                ch, sh = np.cos(h), np.sin(h)
                ox = ox + fx * ch - fy * sh
                oy = oy + fx * sh + fy * ch
            want = angles[missing]
            got = self.caster.cast(ox, oy, heading + self._yaw + np.radians(want))
            cache[want] = got
            dist[missing] = got
        return self._packets(slots, dist.tolist())

    def _packets(self, slots: range, dist: list[float]) -> list[tuple[int, int]]:
        """The (angle, mm) packets the samples send, given their true distances; drops missed angles' times."""
        packets, sent = self.lidar.packets(slots, dist)
        if sent is not None:
            self.sample_times = [t for t, ok in zip(self.sample_times, sent) if ok]
        return packets
