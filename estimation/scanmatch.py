"""Where the robot is against a scan it took before: the rigid motion that lays one scan's points on another's.

A pivot on the spot must tell a slide (the robot moved) from a correction of
its pose (the plant lines re-fitted): the headland frame's pose moves with
both. The scan points themselves move only with the robot: the plants, the
bed ends and anything else standing stay where they were, and a 360 degree
LIDAR on the spot sees them all at every heading. So this lays the points of
a new scan on those of a reference scan by iterated closest points (ICP):
pair each point with the nearest reference point, keep the pairs that agree
(the closest ones: a point the reference never saw, a moving leg, has no
partner near), solve the rotation and translation of the kept pairs in
closed form (2D Kabsch), and repeat from there.

Hand-written on numpy: the nearest neighbours by brute force over at most
``max_points`` of the new scan and ``max_reference`` of the reference (the
project has no KD-tree library; that is a 0.4 M-element distance matrix an
iteration), the closed form a few lines. The reference is kept dense so a
point's true partner is near it: along a continuous plant line only the
line's end tells how far the robot moved along it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = ["Match", "match_scans", "subsample"]


class Match(NamedTuple):
    """A scan laid on a reference: the motion from the reference's place to the scan's, and how well it fits."""

    dx: float  # m, the scan's origin in the reference's frame
    dy: float
    dtheta: float  # rad, the scan's rotation against the reference
    pairs: int  # points kept as agreeing pairs
    share: float  # kept pairs / points matched
    rms: float  # m, the kept pairs' RMS distance


def subsample(points: np.ndarray, max_points: int) -> np.ndarray:
    """At most ``max_points`` of ``points`` ((2, n)), evenly spaced through the scan's order."""
    n = points.shape[1]
    if n <= max_points:
        return points
    return points[:, np.linspace(0, n - 1, max_points).astype(int)]


def _transform(points: np.ndarray, dx: float, dy: float, theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    x, y = points
    return np.vstack((c * x - s * y + dx, s * x + c * y + dy))


def match_scans(reference: np.ndarray, points: np.ndarray, guess: tuple[float, float, float],
                gate: float = 0.2, iterations: int = 20, max_points: int = 300, max_reference: int = 1200) -> Match | None:
    """The motion (``dx``, ``dy``, ``dtheta``) that lays ``points`` ((2, n), the new scan's robot frame)
    on ``reference`` ((2, m), its frame), from ``guess``; None when too few points agree.

    A pair is kept when its distance is under ``gate`` m and under three times
    the median pair's (a trimmed ICP: outliers never pull the fit). Too few
    pairs kept (under 10, or under a third of the points) is no match: the
    caller has no measurement from this scan rather than a wrong one.
    """
    ref = subsample(np.asarray(reference, dtype=float), max_reference)  # dense: a point's partner is near
    pts = subsample(np.asarray(points, dtype=float), max_points)
    if ref.shape[1] < 10 or pts.shape[1] < 10:
        return None
    dx, dy, th = guess
    keep = np.zeros(pts.shape[1], dtype=bool)
    dist = np.zeros(pts.shape[1])
    ref_sq = (ref ** 2).sum(axis=0)
    rows = np.arange(pts.shape[1])
    for _ in range(iterations):
        moved = _transform(pts, dx, dy, th)
        # squared distances (n, m) as |a|^2 + |b|^2 - 2 a.b: one matrix product, not an (n, m, 2) array
        d2 = (moved ** 2).sum(axis=0)[:, None] + ref_sq[None, :] - 2.0 * (moved.T @ ref)
        nearest = d2.argmin(axis=1)
        dist = np.sqrt(np.maximum(d2[rows, nearest], 0.0))
        keep = (dist < gate) & (dist <= 3.0 * max(float(np.median(dist)), 0.01))
        if keep.sum() < 10:
            return None
        a, b = pts[:, keep], ref[:, nearest[keep]]
        ca, cb = a.mean(axis=1, keepdims=True), b.mean(axis=1, keepdims=True)
        a0, b0 = a - ca, b - cb
        # the rotation that best lays a0 on b0 (2D Kabsch: the angle of the summed cross and dot products)
        th = math.atan2(float((a0[0] * b0[1] - a0[1] * b0[0]).sum()), float((a0 * b0).sum()))
        c, s = math.cos(th), math.sin(th)
        was = (dx, dy)
        dx = float(cb[0, 0] - (c * ca[0, 0] - s * ca[1, 0]))
        dy = float(cb[1, 0] - (s * ca[0, 0] + c * ca[1, 0]))
        if math.hypot(dx - was[0], dy - was[1]) < 1e-4:
            break  # converged
    pairs = int(keep.sum())
    share = pairs / pts.shape[1]
    if pairs < 10 or share < 1.0 / 3.0:
        return None
    return Match(dx, dy, th, pairs, share, float(np.sqrt(np.mean(dist[keep] ** 2))))
