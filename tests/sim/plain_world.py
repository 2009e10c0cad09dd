"""The simulator's hot paths written plainly, as they were before they were made fast: references for tests.

Each function is the array formulation a fast path in ``rowpilot.sim``
replaced (numpy over every ray and object, every sample's noise as an array
expression, a packet's bytes through the cached encoder one call each). The
tests patch them in and check that a run records exactly the same bytes
(tests/sim/test_fast_world.py), and the geometry property tests compare the
plain-float caster with :meth:`RayCaster.cast` ray by ray.
"""

from __future__ import annotations

import math

import numpy as np

from rowpilot.sim.robot import Tank
from rowpilot.core.wire.lidar_ascii import encode


def sweep(self: Tank, taus, h: float):
    """``Tank.sweep``: the poses at offsets ``taus`` as numpy array expressions."""
    taus = np.asarray(taus, dtype=float)
    s = self.state
    vl = s.v_left = self.target_left
    vr = s.v_right = self.target_right
    v = 0.5 * (vl + vr)
    w = (vr - vl) / self._effective_track
    self.travel += (abs(v) + abs(w) * self.reach) * h
    x0, y0, th0 = s.x, s.y, s.heading
    if abs(w * h) < 1e-9:
        c, sn = math.cos(th0), math.sin(th0)
        s.x = x0 + v * h * c
        s.y = y0 + v * h * sn
        return x0 + (v * c) * taus, y0 + (v * sn) * taus, np.full(len(taus), th0)
    r = v / w
    s0, c0 = math.sin(th0), math.cos(th0)
    th1 = th0 + w * h
    s.x = x0 + r * (math.sin(th1) - s0)
    s.y = y0 - r * (math.cos(th1) - c0)
    s.heading = th1
    hs = th0 + w * taus
    return x0 + r * (np.sin(hs) - s0), y0 - r * (np.cos(hs) - c0), hs


def measure(self, distances_m):
    """What ``SpinningLidar.packets`` was built on: the noise, the range test and the dropouts as arrays."""
    distances_m = np.asarray(distances_m, dtype=float)
    n = len(distances_m)
    mm = distances_m + np.array(self._noise.take_list(n))
    keep_drop = np.array(self._drop.take_list(n), dtype=bool)
    sent = np.array(self._miss.take_list(n), dtype=bool)
    np.multiply(mm, 1000.0, out=mm)
    np.rint(mm, out=mm)
    keep = (mm >= self._mm_min) & (mm <= self._mm_max)
    keep &= keep_drop
    return np.where(keep, mm, 0.0).astype(np.int64), sent


def world_measure(self, slots: range, xs, ys, hs):
    """``World._measure``: the offset, the angles and the cast over all rays as numpy arrays."""
    lidar = self.lidar
    h = np.asarray(hs, dtype=float)
    ox, oy = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    fx, fy = self._offset
    if fx or fy:
        ch, sh = np.cos(h), np.sin(h)
        ox = ox + fx * ch - fy * sh
        oy = oy + fx * sh + fy * ch
    s = self.tank.state
    self.caster.follow(s.x, s.y)
    return self._packets(slots, self.caster.cast(ox, oy, h + lidar.radians(slots)))


def world_packets(self, slots: range, dist):
    """``World._packets``: masks and fancy indexing over the samples."""
    mm, sent = measure(self.lidar, dist)
    angles = self.lidar.angles(slots)
    if sent.all():
        return list(zip(angles.tolist(), mm.tolist()))
    keep = np.nonzero(sent)[0]
    self.sample_times = [self.sample_times[i] for i in keep.tolist()]
    return list(zip(angles[keep].tolist(), mm[keep].tolist()))


def push(self, measurements: list[tuple[int, int]], times: list[float]) -> None:
    """``LidarByteSource.push``: each packet through the encoder."""
    n = min(len(measurements), len(times))
    if n:
        self._times += times[:n]
        self._bytes += b"".join([encode(angle, mm) for angle, mm in measurements[:n]])


def patch(monkeypatch) -> None:
    """Put every plain formulation above in place of its fast path."""
    from rowpilot.sim.lidar import LidarByteSource
    from rowpilot.sim.world import World

    monkeypatch.setattr(Tank, "sweep", sweep)
    monkeypatch.setattr(World, "_measure", world_measure)
    monkeypatch.setattr(World, "_packets", world_packets)
    monkeypatch.setattr(LidarByteSource, "push", push)
    monkeypatch.setattr(World, "clearance_may_be_below", clearance_may_be_below)
    monkeypatch.setattr(World, "flags", world_flags)


def clearance_may_be_below(self, floor: float) -> bool:
    """``World.clearance_may_be_below``: the tank's travel bound alone (the exact clearance whenever it fails)."""
    return self.clearance_bound < floor


def world_flags(self) -> frozenset[str]:
    """``World.flags``: every window asked afresh."""
    t = self.time
    return frozenset(w.flag for w in self._windows if w.active(t))

