"""Where the robot is against a scan it took before: the rigid motion that lays one scan's points on another's.

A pivot on the spot must tell a slide (the robot moved) from a correction of
its pose (the plant lines re-fitted): the headland frame's pose moves with
both. The scan points themselves move only with the robot: the plants, the
bed ends and anything else standing stay where they were, and a 360 degree
LIDAR on the spot sees them all at every heading. So this lays the points of
a new scan on those of a reference scan by iterated closest points (ICP):
pair each point with the nearest reference point, keep the pairs that agree
(the closest ones: a point the reference never saw, a moving leg, has no
partner near), and solve the small motion that brings the kept pairs
together, repeating from there.

Point to line, not point to point: where the reference's points lie along a
line (a plant line, a canopy's edge), a point is pulled only across it,
since where along a line a ray happened to hit tells nothing of the robot's
motion (the rays fall elsewhere on the line at every heading). A scene of
parallel lines alone (continuous plant lines, their ends out of sight) then
does not show motion along them at all: that direction's information is
nil, and a weak prior (``prior``, a share of the data's) keeps it at the
guess, which the caller makes from its odometry. Isolated points (a single
plant's few hits) and a line's ends (the bed ends) are pulled both ways.

Hand-written on numpy: the nearest neighbours by brute force (the project has
no KD-tree library; at most ``max_points`` of the new scan against
``max_reference`` of the reference), the reference's line directions by a
principal-axis fit of each point's ``neighbours`` nearest, the motion by
Gauss-Newton on three unknowns.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = ["Match", "Reference", "match_scans", "subsample"]


class Match(NamedTuple):
    """A scan laid on a reference: the motion from the reference's place to the scan's, and how well it fits."""

    dx: float  # m, the scan's origin in the reference's frame
    dy: float
    dtheta: float  # rad, the scan's rotation against the reference
    pairs: int  # points kept as agreeing pairs
    share: float  # kept pairs / points matched
    rms: float  # m, the kept pairs' RMS distance (across the reference's lines)
    observed: float  # 0..1: how well the least-seen direction of motion is measured (0: not at all)
    weak: tuple[float, float] = (1.0, 0.0)  # that direction, a unit vector in the reference's frame


class Reference(NamedTuple):
    """A reference scan ready to match against: its points and, for each, the normal of its line (or none)."""

    points: np.ndarray  # (2, m)
    normals: np.ndarray  # (2, m) unit normals; (0, 0) where the point lies on no line (pulled both ways)


def subsample(points: np.ndarray, max_points: int) -> np.ndarray:
    """At most ``max_points`` of ``points`` ((2, n)), evenly spaced through the scan's order."""
    n = points.shape[1]
    if n <= max_points:
        return points
    return points[:, np.linspace(0, n - 1, max_points).astype(int)]


def reference(points: np.ndarray, max_reference: int = 1200, neighbours: int = 6, reach: float = 0.15,
              flat: float = 0.1) -> Reference:
    """``points`` as a reference: a point whose ``neighbours`` nearest (within ``reach`` m) lie along a
    line (the lesser principal spread under ``flat`` of the greater) gets that line's normal."""
    ref = subsample(np.asarray(points, dtype=float), max_reference)
    m = ref.shape[1]
    normals = np.zeros((2, m))
    if m <= neighbours:
        return Reference(ref, normals)
    sq = (ref ** 2).sum(axis=0)
    d2 = sq[:, None] + sq[None, :] - 2.0 * (ref.T @ ref)
    near = np.argpartition(d2, neighbours, axis=1)[:, :neighbours + 1]  # each point and its nearest
    close = np.take_along_axis(d2, near, axis=1).max(axis=1) <= reach ** 2
    pts = ref.T[near]  # (m, k, 2)
    centred = pts - pts.mean(axis=1, keepdims=True)
    cov = np.einsum("mki,mkj->mij", centred, centred)
    values, vectors = np.linalg.eigh(cov)  # ascending: column 0 is the normal of a line
    linear = close & (values[:, 0] <= flat * np.maximum(values[:, 1], 1e-12))
    # a line's end (its neighbours all to one side along it) shows where along the line it is: pulled both ways
    along = np.einsum("mi,mi->m", ref.T - pts.mean(axis=1), vectors[:, :, 1])
    end = np.abs(along) > np.sqrt(np.maximum(values[:, 1], 0.0) / (neighbours + 1))
    linear &= ~end
    normals[:, linear] = vectors[linear, :, 0].T
    return Reference(ref, normals)


def _rotate(points: np.ndarray, theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    x, y = points
    return np.vstack((c * x - s * y, s * x + c * y))


def match_scans(ref: Reference | np.ndarray, points: np.ndarray, guess: tuple[float, float, float],
                gate: float = 0.2, iterations: int = 20, max_points: int = 300, prior: float = 0.005) -> Match | None:
    """The motion (``dx``, ``dy``, ``dtheta``) that lays ``points`` ((2, n), the new scan's robot frame)
    on ``ref`` (its frame), from ``guess``; None when too few points agree.

    A pair is kept when its distance is under ``gate`` m and under three times
    the median pair's (a trimmed ICP: outliers never pull the fit). Too few
    pairs kept (under 10, or under a third of the points) is no match: the
    caller has no measurement from this scan rather than a wrong one.
    """
    if not isinstance(ref, Reference):
        ref = reference(ref)
    pts = subsample(np.asarray(points, dtype=float), max_points)
    if ref.points.shape[1] < 10 or pts.shape[1] < 10:
        return None
    rp, rn = ref.points, ref.normals
    ref_sq = (rp ** 2).sum(axis=0)
    rows = np.arange(pts.shape[1])
    g = np.array(guess, dtype=float)
    x = g.copy()
    keep = np.zeros(pts.shape[1], dtype=bool)
    res = np.zeros(0)
    observed, weak = 0.0, (1.0, 0.0)
    for _ in range(iterations):
        turned = _rotate(pts, float(x[2]))
        moved = turned + x[:2, None]
        # squared distances (n, m) as |a|^2 + |b|^2 - 2 a.b: one matrix product, not an (n, m, 2) array
        d2 = (moved ** 2).sum(axis=0)[:, None] + ref_sq[None, :] - 2.0 * (moved.T @ rp)
        nearest = d2.argmin(axis=1)
        dist = np.sqrt(np.maximum(d2[rows, nearest], 0.0))
        keep = (dist < gate) & (dist <= 3.0 * max(float(np.median(dist)), 0.01))
        if keep.sum() < 10:
            return None
        p, q, n = moved[:, keep], rp[:, nearest[keep]], rn[:, nearest[keep]]
        arm = turned[:, keep]  # d(moved)/d(theta) = perp(arm)
        lined = (n ** 2).sum(axis=0) > 0.5
        # one row a lined pair (across its line), two a lone point's (x and y)
        nx = np.concatenate((n[0, lined], np.ones((~lined).sum()), np.zeros((~lined).sum())))
        ny = np.concatenate((n[1, lined], np.zeros((~lined).sum()), np.ones((~lined).sum())))
        ax = np.concatenate((arm[0, lined], arm[0, ~lined], arm[0, ~lined]))
        ay = np.concatenate((arm[1, lined], arm[1, ~lined], arm[1, ~lined]))
        ex = np.concatenate((p[0, lined] - q[0, lined], p[0, ~lined] - q[0, ~lined], p[0, ~lined] - q[0, ~lined]))
        ey = np.concatenate((p[1, lined] - q[1, lined], p[1, ~lined] - q[1, ~lined], p[1, ~lined] - q[1, ~lined]))
        res = nx * ex + ny * ey
        jac = np.vstack((nx, ny, nx * -ay + ny * ax)).T  # (rows, 3)
        info = jac.T @ jac
        weight = prior * len(res)  # the prior on the translation, towards the guess
        lhs = info + np.diag([weight, weight, 0.0])
        rhs = -(jac.T @ res) - np.array([weight * (x[0] - g[0]), weight * (x[1] - g[1]), 0.0])
        try:
            step = np.linalg.solve(lhs, rhs)
        except np.linalg.LinAlgError:
            return None
        x = x + step
        # the translation's information, the rotation marginalised out: its weaker direction, per row
        tt = info[:2, :2] - np.outer(info[:2, 2], info[2, :2]) / max(info[2, 2], 1e-12)
        values, vectors = np.linalg.eigh(tt)
        observed = float(min(1.0, values[0] / max(0.5 * len(res), 1e-12)))
        weak = (float(vectors[0, 0]), float(vectors[1, 0]))
        if math.hypot(step[0], step[1]) < 1e-4 and abs(step[2]) < 1e-5:
            break  # converged
    pairs = int(keep.sum())
    share = pairs / pts.shape[1]
    if pairs < 10 or share < 1.0 / 3.0:
        return None
    return Match(float(x[0]), float(x[1]), float(x[2]), pairs, share, float(np.sqrt(np.mean(res ** 2))), observed, weak)
