"""The tank: two servo commands -> two tread speeds -> motion of the reference point.

The original's motor formula is ``command = int(95 - 70 * tread_percent)``
(arduino-semantics.md, Motors); the simulator inverts it::

    tread_percent = (neutral - command) / span        clipped to -1..1
    tread_speed   = tread_percent * tread_speed_max * (1 - slip)

with ``neutral`` 95, ``span`` 70 and ``tread_speed_max`` the seed's
MAX_FORWARD_SPEED, 0.5 m/s: the original converted its speeds to tread
percents by dividing by that constant, so a tread percent of 1 is 0.5 m/s. A
command inside ``deadband`` (default 90..95: the controller's stop, 90, and
the formula's zero, 95) leaves the tread at rest; ``stop()`` on the motor
sink sends 90. Then, for a skid-steered tank with tread centre lines
``track_width`` apart::

    v     = (v_left + v_right) / 2
    omega = (v_right - v_left) / (track_width * skid)     positive = CCW (left)

``skid`` >= 1 models the turning loss of skid steering (1 = ideal
kinematics). With ``accel`` set, each tread's speed moves towards its target
at most ``accel`` m/s^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rowpilot.sim.field import RobotSpec


def tread_percent(command: float, spec: RobotSpec) -> float:
    """The inverse of the original's motor formula, with the controller's deadband."""
    db = spec.deadband
    if db is not None and db[0] <= command <= db[1]:
        return 0.0
    p = (spec.neutral - command) / spec.span
    return -1.0 if p < -1.0 else 1.0 if p > 1.0 else p


@dataclass
class TankState:
    x: float
    y: float
    heading: float
    v_left: float = 0.0  # tread ground speeds now, m/s
    v_right: float = 0.0


class Tank:
    """Integrates the tank's pose under tread-speed targets."""

    def __init__(self, spec: RobotSpec, x: float, y: float, heading: float) -> None:
        self.spec = spec
        self.state = TankState(x, y, heading)
        self.target_left = 0.0
        self.target_right = 0.0
        self._effective_track = spec.track_width * spec.skid
        self._scale = spec.tread_speed * (1.0 - spec.slip)
        # The farthest footprint point from the reference point, and a bound on
        # how far any footprint point has travelled (for cheap contact tests).
        self.reach = math.hypot(spec.length / 2, spec.width / 2)
        self.travel = 0.0
        self._speeds: dict[float, float] = {}  # command -> tread speed target, filled as commands come

    def command(self, left: float, right: float) -> None:
        """Set the tread targets from two servo commands."""
        speeds = self._speeds
        vl = speeds.get(left)
        if vl is None:
            vl = speeds[left] = tread_percent(left, self.spec) * self._scale
        vr = speeds.get(right)
        if vr is None:
            vr = speeds[right] = tread_percent(right, self.spec) * self._scale
        self.target_left = vl
        self.target_right = vr

    def halt(self) -> None:
        """Stop both treads at once (a collision)."""
        self.state.v_left = self.state.v_right = 0.0

    def step(self, h: float) -> None:
        """Advance the pose by ``h`` seconds: an exact arc at the piece's mean tread speeds."""
        s = self.state
        accel = self.spec.accel
        if accel is None:
            vl = s.v_left = self.target_left
            vr = s.v_right = self.target_right
        else:
            s.v_left, vl = _ramp(s.v_left, self.target_left, accel, h)
            s.v_right, vr = _ramp(s.v_right, self.target_right, accel, h)
        v = 0.5 * (vl + vr)
        w = (vr - vl) / self._effective_track
        self.travel += (abs(v) + abs(w) * self.reach) * h
        th = s.heading
        if abs(w * h) < 1e-9:
            c, sn = math.cos(th), math.sin(th)
            s.x += v * h * c
            s.y += v * h * sn
        else:
            th2 = th + w * h
            r = v / w
            s.x += r * (math.sin(th2) - math.sin(th))
            s.y -= r * (math.cos(th2) - math.cos(th))
            s.heading = th2

    def sweep(self, taus: list[float], h: float) -> tuple[list[float], list[float], list[float]]:
        """Advance ``h`` s at the tread targets (no acceleration limit): the poses at offsets ``taus``.

        Constant tread speeds make the path one arc, so every pose is exact
        and computed at once. A tick has about ten samples: plain floats,
        each the same IEEE expression the array form took (the sines and
        cosines of an arc are numpy's, as they were).
        """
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
            vc, vs = v * c, v * sn
            return [x0 + vc * tau for tau in taus], [y0 + vs * tau for tau in taus], [th0] * len(taus)
        r = v / w
        s0, c0 = math.sin(th0), math.cos(th0)
        th1 = th0 + w * h
        s.x = x0 + r * (math.sin(th1) - s0)
        s.y = y0 - r * (math.cos(th1) - c0)
        s.heading = th1
        hs = [th0 + w * tau for tau in taus]
        arr = np.array(hs)
        return ([x0 + r * (sn - s0) for sn in np.sin(arr).tolist()],
                [y0 - r * (cs - c0) for cs in np.cos(arr).tolist()], hs)

    def speeds(self) -> tuple[float, float]:
        """(v, omega) of the reference point at the current tread speeds."""
        s = self.state
        return 0.5 * (s.v_left + s.v_right), (s.v_right - s.v_left) / self._effective_track


def _ramp(v0: float, target: float, accel: float, h: float) -> tuple[float, float]:
    """(speed after h, mean speed over h) when the speed moves to target at most accel."""
    dv = target - v0
    reach = accel * h
    if abs(dv) <= reach:
        tau = abs(dv) / accel  # time to reach the target
        mean = ((v0 + target) * 0.5 * tau + target * (h - tau)) / h if h > 0 else target
        return target, mean
    v1 = v0 + math.copysign(reach, dv)
    return v1, 0.5 * (v0 + v1)
