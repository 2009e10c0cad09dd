"""The LIDAR table's fresh returns as points in the robot frame, de-skewed by the motion since each was sampled.

A table angle was sampled up to one LIDAR turn ago (0.375 s at 115200 baud);
the robot has moved since, so each point is carried into the current robot
frame with the motion asked for: at a pivot of 0.4 rad/s a point one turn old
would otherwise sit 8.6 deg off. ``behaviours/scan.py``'s ``ScanPoints``
writes the result for every leaf that works on points.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np

from rowpilot.core.freshness import STALE_AFTER, fresh_mask
from rowpilot.estimation.masks import set_indices

__all__ = ["table_points", "window_median", "Mount", "AT_CENTRE", "mount"]

_ANGLES = np.radians(np.arange(360, dtype=float))
_COS, _SIN = np.cos(_ANGLES), np.sin(_ANGLES)


class Mount(NamedTuple):
    """Where the LIDAR sits on the robot, as the table's angles need it: each angle's direction in the
    robot frame (cos, sin of the sensor's angle plus its mounting yaw) and the sensor's centre (m)."""

    cos: np.ndarray
    sin: np.ndarray
    ahead: float
    left: float


#: A sensor at the reference point, its angle 0 ahead (the original tank's).
AT_CENTRE = Mount(_COS, _SIN, 0.0, 0.0)


@lru_cache(maxsize=8)
def mount(offset: tuple[float, float] = (0.0, 0.0), yaw_deg: float = 0.0) -> Mount:
    """The :class:`Mount` of a sensor ``offset`` m (ahead, left) from the reference point, its angle 0
    ``yaw_deg`` counter-clockwise from the heading (``RobotModel.lidar``). At the centre facing ahead it is
    :data:`AT_CENTRE` itself, so the original tank's points are the same floats as before."""
    if offset == (0.0, 0.0) and yaw_deg == 0.0:
        return AT_CENTRE
    turned = _ANGLES + np.radians(yaw_deg)
    cos, sin = np.cos(turned), np.sin(turned)
    for arr in (cos, sin):
        arr.flags.writeable = False
    return Mount(cos, sin, float(offset[0]), float(offset[1]))


def table_points(
    table: np.ndarray,
    stamps: np.ndarray,
    now: float | None,
    stale_after: float = STALE_AFTER,
    max_range: int = 3000,
    min_range: int = 100,
    speed: float = 0.0,
    rate: float = 0.0,
    at: Mount = AT_CENTRE,
) -> np.ndarray:
    """The fresh returns of ``table`` as a (2, n) array of robot-frame points, m.

    ``at`` is where the sensor is mounted (:func:`mount`): a return is
    placed from the sensor's centre along its angle turned by the mounting
    yaw. ``speed`` (m/s ahead) and ``rate`` (rad/s, left positive) are the
    robot's motion since the samples were taken; a point ``age`` s old is
    moved back by ``speed * age`` and turned by ``-rate * age`` about the
    reference point (the sensor went round it with the robot). With ``now``
    None (no clock) every angle counts and nothing is de-skewed.
    """
    r = np.asarray(table)
    ok = (r > min_range) & (r < max_range)
    if now is not None:
        ok &= fresh_mask(stamps, now, stale_after)
    idx = set_indices(ok)
    d = r[idx] * 0.001
    # The (2, n) result is filled in place: np.vstack's own cost was a fifth of this function's, and
    # every element is the same product as before, bit for bit.
    out = np.empty((2, idx.shape[0]))
    x, y = out
    cos, sin = at.cos, at.sin
    if now is not None and (speed or rate):
        x[:] = d * cos[idx]
        y[:] = d * sin[idx]
        if at is not AT_CENTRE:
            x += at.ahead
            y += at.left
        age = now - stamps[idx]
        x -= speed * age
        turn = -rate * age
        c, s = np.cos(turn), np.sin(turn)
        xs = x * s
        x *= c
        x -= s * y
        y *= c
        y += xs
    else:
        np.multiply(d, cos[idx], out=x)
        np.multiply(d, sin[idx], out=y)
        if at is not AT_CENTRE:
            x += at.ahead
            y += at.left
    return out


def window_median(table: Any, angle: int, spread: int) -> int:
    """The median of the table entries ``angle - spread .. angle + spread`` (degrees, wrapping)."""
    values = sorted(int(table[(angle + d) % 360]) for d in range(-spread, spread + 1))
    return values[len(values) // 2]
