"""The robot's footprint against the scan points: how far a motion goes before it touches something.

The footprint is the robot model's (``length`` x ``width``, centred on the
reference point), grown by a margin either side. ``ObstacleStop``
(behaviours/obstacles.py) moves it along the path the goals ask for: a
straight strip (:func:`path_distance`), an arc of the curvature asked
(:func:`arc_distance`: a robot steering away from a plant line is not driving
into it, and a tight arc's swinging tail is seen), or, for a pivot, the
sector it turns through (:func:`pivot_distance`). :class:`TableWay` is the
same question asked of the LIDAR table directly (``FollowRoute``'s): is
anything within reach ahead, behind, or round a pivot.
"""

from __future__ import annotations

import math

import numpy as np

from rowpilot.core.freshness import fresh_mask
from rowpilot.estimation.masks import any_set, first_set
from rowpilot.estimation.scan import AT_CENTRE, Mount

__all__ = ["path_distance", "first_touch", "arc_distance", "pivot_distance", "pivot_clearance", "RING_SLACK",
           "TableWay"]

def path_distance(points: np.ndarray, front: float, half_width: float, look: float) -> float:
    """m from the robot's front (``front`` m ahead of the reference point) to the nearest point in its strip.

    The strip is ``|y| <= half_width`` and ``front - 0.05 <= x <= front + look``
    (a point just behind the front edge counts: it is already touching);
    ``inf`` when nothing is in it.
    """
    x, y = points
    inside = (np.abs(y) <= half_width) & (x >= front - 0.05) & (x <= front + look)
    if not any_set(inside):
        return math.inf
    return max(0.0, float(x[inside].min()) - front)


def first_touch(points: np.ndarray, px: np.ndarray, py: np.ndarray, pth: np.ndarray, front: float,
                half_width: float, margin: float, front_band: bool) -> int | None:
    """Index of the first pose (``px``, ``py``, ``pth`` in the robot frame) at which the footprint touches a point.

    The footprint is ``|x| <= front``, ``|y| <= half_width + margin``: the
    margin widens the way ahead, as the strip of :func:`path_distance` does.
    Without ``front_band`` (a pivot) the margin lengthens it too: a pivot's
    corners sweep its front and back edges across what stands there, and
    a thin plant line's end seen by no ray can sit at a corner (real field
    178: a line's end 6 mm before the front edge, its nearest point seen
    5 cm along it; the pivot touched it).
    A point beside or behind the robot at the start (``x < front - 0.05``
    with ``front_band``, else any point within the grown footprint) is being
    passed, not driven at: it counts only when the body itself
    (``|x| <= front``, ``|y| <= half_width``) would reach it, as a tight arc's
    swinging tail can. With ``front_band`` a point inside just behind the
    front edge is touched at once. None when nothing is touched.
    """
    x, y = points
    grown = half_width + margin
    long = front if front_band else front + margin
    start_in = (np.abs(y) <= grown) & (np.abs(x) <= long)
    if front_band and any_set(start_in & (x >= front - 0.05)):
        return 0
    passed = (x < front - 0.05) if front_band else start_in
    c, s = np.cos(pth)[:, None], np.sin(pth)[:, None]
    dx, dy = x[None, :] - px[:, None], y[None, :] - py[:, None]
    u, v = c * dx + s * dy, c * dy - s * dx  # each point in the footprint's frame at each pose
    au, av = np.abs(u), np.abs(v)
    touched = np.where(passed[None, :], (au <= front) & (av <= half_width), (au <= long) & (av <= grown))
    rows = touched.any(axis=1)
    return first_set(rows) if any_set(rows) else None


#: m the ring of :func:`_ring` is widened by on each side: the two computations it bounds (the sweep's
#: footprint frames, the ring's distances) err by under 1e-11 m for any turn radius a curvature of at
#: least 0.01/m gives (100 m) on points within a few metres.
RING_SLACK = 1e-3


def _ring(x: np.ndarray, y: np.ndarray, curvature: float, front: float, grown: float) -> np.ndarray:
    """Points that a footprint (``|x| <= front``, ``|y| <= grown``) moved along an arc of ``curvature`` can touch.

    Each pose on the arc is the start pose turned about the turn centre
    ``(0, 1/curvature)``, so a point is touched at some pose only if its
    distance from the centre is one the footprint has from it: between
    ``|r| - grown`` (0 when the centre lies within, or within 1 cm of, the
    footprint's width) and ``hypot(front, |r| + grown)``, widened by
    :data:`RING_SLACK`. A superset of the touched points: the exact test is
    :func:`first_touch`'s.
    """
    r = 1.0 / curvature
    inner = abs(r) - grown
    inner = inner - RING_SLACK if inner > 0.01 else 0.0
    outer = math.hypot(front, abs(r) + grown) + RING_SLACK
    dy = y - r
    rho2 = x * x + dy * dy
    return (rho2 >= inner * inner) & (rho2 <= outer * outer)


def arc_distance(points: np.ndarray, curvature: float, front: float, half_width: float, margin: float,
                 look: float, step: float = 0.02) -> float:
    """m the reference point travels along an arc of ``curvature`` (1/m, positive left) before the footprint touches a point.

    The footprint (:func:`first_touch`) is moved along the arc up to
    ``look``, in steps that move no corner more than ``step`` m; ``inf`` when
    nothing is touched. Nearly straight arcs (radius over 100 m) are the
    strip of :func:`path_distance`.
    """
    if abs(curvature) < 0.01:
        return path_distance(points, front, half_width + margin, look)
    x, y = points
    # Fast path: most arcs asked for touch nothing (an aisle's plant lines lie beside the sweep), and the
    # exact sweep below costs ~30 us. The footprint moved along the arc is turned about the turn centre,
    # so only points in the ring it covers about that centre can be touched; the ring is widened by
    # RING_SLACK, far beyond the float error of either computation, so the points left out are never
    # touched and the sweep over the rest finds the same first pose (tests/behaviours/plain_leaves.py).
    ring = _ring(x, y, curvature, front, half_width + margin)
    if not any_set(ring):
        return math.inf
    reach = look + math.hypot(front, half_width + margin)
    near = (x * x + y * y <= reach * reach) & ring
    if not any_set(near):
        return math.inf
    # Sampled rather than solved: the footprint's edges against each point's circle about the turn
    # centre is four cases per point; a few hundred points by a few dozen poses is one numpy pass.
    # The step is the farthest corner's: on a tight arc the tail swings faster than the middle goes.
    step /= 1.0 + abs(curvature) * math.hypot(front, half_width + margin)
    d = np.arange(0.0, look + 0.5 * step, step)
    th = curvature * d
    i = first_touch(points[:, near], np.sin(th) / curvature, (1.0 - np.cos(th)) / curvature, th,
                    front, half_width, margin, front_band=True)
    return math.inf if i is None else float(d[i])


def pivot_distance(points: np.ndarray, direction: float, front: float, half_width: float, margin: float,
                   look: float, step: float = 0.02) -> float:
    """rad a pivot (``direction`` > 0: left) turns before the footprint (:func:`first_touch`) touches a point.

    ``inf`` when nothing is touched within ``look`` rad.
    """
    x, y = points
    reach = math.hypot(front + margin, half_width + margin)
    near = x * x + y * y <= reach * reach
    if not any_set(near):
        return math.inf
    step /= reach  # rad: no corner moves more than ``step`` m
    th = math.copysign(1.0, direction) * np.arange(0.0, look + 0.5 * step, step)
    zero = np.zeros_like(th)
    i = first_touch(points[:, near], zero, zero, th, front, half_width, margin, front_band=False)
    return math.inf if i is None else float(abs(th[i]))


def pivot_clearance(points: np.ndarray, radius: float) -> float:
    """m from the circle of ``radius`` the footprint sweeps in a full turn on the spot to the nearest point (negative: inside)."""
    x, y = points
    if x.size == 0:
        return math.inf
    return float(np.sqrt((x * x + y * y).min())) - radius


_RADIANS = np.radians(np.arange(360))  # each table angle


class TableWay:
    """Whether a table point is in the robot's way: ahead, behind, or round a pivot on the spot.

    The way is the footprint's front (or back) edge band and ``stop_distance``
    m beyond, ``half_width + 0.03`` m either side; for a pivot, the circle
    the footprint sweeps, 0.03 m wider. Built once per footprint: per
    direction, the distances at which each table angle's ray can be in the
    way, so most ticks (nothing near) cost three numpy calls.
    """

    def __init__(self, half_length: float, half_width: float, stop_distance: float,
                 at: Mount = AT_CENTRE) -> None:
        self.half_length, self.half_width, self.stop_distance = half_length, half_width, stop_distance
        self.at = at  # where the LIDAR is mounted (estimation/scan.py)
        self._near = self._reach()

    def _reach(self) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """Per direction, the table distances (mm, open bounds per angle) at which a point can be in the way.

        Each angle's ray crosses the region :meth:`blocked` tests (the box
        ahead or behind, the pivot circle) grown by 1 mm on every side, over
        an interval of distances, widened by another 1 mm: a point outside it
        is never in the way, whatever the rounding of its coordinates.
        """
        hl, hw = self.half_length, self.half_width
        xa, xb, yh = hl - 0.05 - 0.001, hl + self.stop_distance + 0.001, hw + 0.03 + 0.001
        out = {0: (np.zeros(360), np.full(360, 1000.0 * (math.hypot(hl, hw) + 0.03 + 0.001) + 1.0))}
        for direction in (1, -1):
            lo, hi = np.full(360, math.inf), np.full(360, -math.inf)
            for k in range(360):
                c, s = direction * math.cos(math.radians(k)), abs(math.sin(math.radians(k)))
                if c <= 0.0:
                    continue
                r_in, r_out = xa / c, xb / c
                if s > 0.0:
                    r_out = min(r_out, yh / s)
                if r_in < r_out:
                    lo[k], hi[k] = 1000.0 * r_in - 1.0, 1000.0 * r_out + 1.0
            out[direction] = (lo, hi)
        return out

    def blocked(self, table: np.ndarray, stamps: np.ndarray, now: float, direction: int) -> bool:
        """Anything in the table (fresh) in the way: ahead (+1), behind (-1), or round a pivot (0)."""
        # An integer table is compared and divided as it is: each int converts to the same double the
        # float copy held (and numpy compares and divides in float64), without a copy every tick.
        t = np.asarray(table)
        if t.dtype.kind not in "iu":
            t = t.astype(float)
        # Fast path: most ticks nothing is near the way at all; the exact test below (about 15 numpy
        # calls) is made only over the angles whose distance could put a point in it (_reach).
        if self.at is AT_CENTRE:
            lo, hi = self._near[direction]
            near = (t > lo) & (t < hi)
            if not any_set(near):
                return False
            ok = near & fresh_mask(np.asarray(stamps, dtype=float), now)
            r = t[ok] / 1000.0
            a = _RADIANS[ok]
            px, py = r * np.cos(a), r * np.sin(a)
        else:
            # A sensor mounted off the centre or turned: every fresh return placed from where it is (the
            # fast path's distance bounds hold for a sensor at the centre only).
            ok = (t > 0) & fresh_mask(np.asarray(stamps, dtype=float), now)
            r = t[ok] / 1000.0
            px, py = r * self.at.cos[ok] + self.at.ahead, r * self.at.sin[ok] + self.at.left
        if direction == 0:
            return any_set(np.hypot(px, py) < math.hypot(self.half_length, self.half_width) + 0.03)
        ahead = px * direction
        return any_set((ahead > self.half_length - 0.05) & (ahead < self.half_length + self.stop_distance)
                       & (np.abs(py) < self.half_width + 0.03))
