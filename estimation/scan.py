"""The LIDAR table's fresh returns as points in the robot frame, de-skewed by the motion since each was sampled.

A table angle was sampled up to one LIDAR turn ago (0.375 s at 115200 baud);
the robot has moved since, so each point is carried into the current robot
frame with the motion asked for: at a pivot of 0.4 rad/s a point one turn old
would otherwise sit 8.6 deg off. ``behaviours/scan.py``'s ``ScanPoints``
writes the result for every leaf that works on points.
"""

from __future__ import annotations

import numpy as np

from rowpilot.core.freshness import STALE_AFTER, fresh_mask
from rowpilot.estimation.masks import set_indices

__all__ = ["table_points", "window_median"]

_ANGLES = np.radians(np.arange(360, dtype=float))
_COS, _SIN = np.cos(_ANGLES), np.sin(_ANGLES)


def table_points(
    table: np.ndarray,
    stamps: np.ndarray,
    now: float | None,
    stale_after: float = STALE_AFTER,
    max_range: int = 3000,
    min_range: int = 100,
    speed: float = 0.0,
    rate: float = 0.0,
) -> np.ndarray:
    """The fresh returns of ``table`` as a (2, n) array of robot-frame points, m.

    ``speed`` (m/s ahead) and ``rate`` (rad/s, left positive) are the robot's
    motion since the samples were taken; a point ``age`` s old is moved back
    by ``speed * age`` and turned by ``-rate * age``. With ``now`` None
    (no clock) every angle counts and nothing is de-skewed.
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
    if now is not None and (speed or rate):
        x[:] = d * _COS[idx]
        y[:] = d * _SIN[idx]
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
        np.multiply(d, _COS[idx], out=x)
        np.multiply(d, _SIN[idx], out=y)
    return out


def window_median(table: Any, angle: int, spread: int) -> int:
    """The median of the table entries ``angle - spread .. angle + spread`` (degrees, wrapping)."""
    values = sorted(int(table[(angle + d) % 360]) for d in range(-spread, spread + 1))
    return values[len(values) // 2]
