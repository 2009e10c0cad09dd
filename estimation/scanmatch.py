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
no KD-tree library; at most ``MAX_POINTS`` of the new scan against
``MATCH_REFERENCE`` of the reference), the reference's line directions by a
principal-axis fit of each point's ``neighbours`` nearest, the motion by
Gauss-Newton on three unknowns.

Bounded, so that a caller inside a control tick can spread the work: a
match is a :class:`Matching` advanced an iteration at a time, and a
reference is built by :func:`reference_steps` a block of points at a time;
each step's cost is bounded by the caps on points whatever the LIDAR's
density, and the answer is the same however the steps are split over ticks.
"""

from __future__ import annotations

import math
from typing import Generator, NamedTuple

import numpy as np

__all__ = ["MATCH_REFERENCE", "MAX_POINTS", "MAX_REFERENCE", "REFERENCE_DISTANCES", "Match", "Matching", "Reference",
           "match_scans", "reference", "reference_steps", "subsample"]

#: The bounds on a step's cost whatever the LIDAR's density (a 360-ray scan of the simulated field is
#: 115-150 points: none of them binds there): at most ``MAX_POINTS`` of a new scan are laid on at most
#: ``MATCH_REFERENCE`` of the reference's (evenly spaced through the scan), whose line normals come from up
#: to ``MAX_REFERENCE`` of its points (dense enough for a point's 6 nearest to lie within 0.15 m), found
#: ``REFERENCE_DISTANCES`` squared distances a step (a row's partition costs more than a match's pairs).
MAX_POINTS = 300
MATCH_REFERENCE = 400
MAX_REFERENCE = 1200
REFERENCE_DISTANCES = 16_000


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


def reference(points: np.ndarray, max_reference: int = MAX_REFERENCE, neighbours: int = 6, reach: float = 0.15,
              flat: float = 0.1) -> Reference:
    """``points`` as a reference: a point whose ``neighbours`` nearest (within ``reach`` m) lie along a
    line (the lesser principal spread under ``flat`` of the greater) gets that line's normal.

    The whole of :func:`reference_steps` at once."""
    steps = reference_steps(points, max_reference, neighbours, reach, flat)
    while True:
        try:
            next(steps)
        except StopIteration as end:
            return end.value


def reference_steps(points: np.ndarray, max_reference: int = MAX_REFERENCE, neighbours: int = 6,
                    reach: float = 0.15, flat: float = 0.1) -> Generator[None, None, Reference]:
    """:func:`reference` in steps (each the neighbours of as many points as make ``REFERENCE_DISTANCES``
    distances, at least 8), yielding between them; the reference is the generator's return value."""
    ref = subsample(np.asarray(points, dtype=float), max_reference)
    m = ref.shape[1]
    normals = np.zeros((2, m))
    if m <= neighbours:
        return Reference(ref, normals)
    k = neighbours + 1  # each point and its nearest
    aug = np.vstack((-2.0 * ref, (ref ** 2).sum(axis=0)))  # as in Matching: |a|^2 - 2 a.b + |b|^2 by one product
    rows = max(8, REFERENCE_DISTANCES // m)
    for i0 in range(0, m, rows):
        block = ref[:, i0:i0 + rows]
        d2 = np.vstack((block, np.ones(block.shape[1]))).T @ aug + (block ** 2).sum(axis=0)[:, None]
        near = _nearest(d2, k)
        close = np.take_along_axis(d2, near, axis=1).max(axis=1) <= reach ** 2
        pts = ref.T[near]  # (b, k, 2)
        middle = pts.mean(axis=1)
        centred = pts - middle[:, None, :]
        cov = np.einsum("mki,mkj->mij", centred, centred)
        values, vectors = np.linalg.eigh(cov)  # ascending: column 0 is the normal of a line
        linear = close & (values[:, 0] <= flat * np.maximum(values[:, 1], 1e-12))
        # a line's end (its neighbours all to one side along it) shows where along the line it is: pulled both ways
        along = np.einsum("mi,mi->m", block.T - middle, vectors[:, :, 1])
        end = np.abs(along) > np.sqrt(np.maximum(values[:, 1], 0.0) / k)
        linear &= ~end
        normals[:, i0:i0 + rows][:, linear] = vectors[linear, :, 0].T
        if i0 + rows < m:
            yield  # (not after the last block: the step that ends the reference returns it)
    return Reference(ref, normals)


def _nearest(d2: np.ndarray, k: int) -> np.ndarray:
    """The column indices of each row's ``k`` smallest of ``d2`` (any order).

    The row's k-th smallest by np.partition, then the columns at or under it: on rows of a few hundred,
    numpy 2's argpartition and argsort cost 4-6 times as much as that. A tie at the k-th (more than k at
    or under it) takes argpartition."""
    kth = np.partition(d2, k - 1, axis=1)[:, k - 1]
    rows, cols = np.nonzero(d2 <= kth[:, None])
    if len(cols) != d2.shape[0] * k:
        return np.argpartition(d2, k - 1, axis=1)[:, :k]
    return cols.reshape(d2.shape[0], k)


def _median(values: np.ndarray) -> float:
    """np.median's value (the mean of the middle two of an even count), by one partition: a third of its cost."""
    n = len(values)
    half = n // 2
    if n % 2:
        return float(np.partition(values, half)[half])
    low, high = np.partition(values, (half - 1, half))[half - 1:half + 1]
    return float((low + high) / 2.0)


def _solve3(a: list[list[float]], b: list[float]) -> list[float] | None:
    """``a`` x = ``b`` for a symmetric 3x3 ``a`` by Cramer's rule, in Python floats (numpy's solve costs
    more in its call than in its sums at this size); None when singular."""
    (a00, a01, a02), (_, a11, a12), (_, _, a22) = a
    c00, c01, c02 = a11 * a22 - a12 * a12, a02 * a12 - a01 * a22, a01 * a12 - a02 * a11
    det = a00 * c00 + a01 * c01 + a02 * c02
    if not abs(det) > 1e-300:
        return None
    c11, c12, c22 = a00 * a22 - a02 * a02, a01 * a02 - a00 * a12, a00 * a11 - a01 * a01
    b0, b1, b2 = b
    return [(c00 * b0 + c01 * b1 + c02 * b2) / det, (c01 * b0 + c11 * b1 + c12 * b2) / det,
            (c02 * b0 + c12 * b1 + c22 * b2) / det]


def _weakest(a: float, b: float, c: float) -> tuple[float, tuple[float, float]]:
    """The lesser eigenvalue of the symmetric [[a, b], [b, c]] and its unit eigenvector (closed form)."""
    half = 0.5 * (a - c)
    root = math.hypot(half, b)
    low = 0.5 * (a + c) - root
    # the eigenvector of ``low``: (b, low - a) or (low - c, b), whichever is the longer (the better conditioned)
    v = (b, low - a) if abs(low - a) >= abs(low - c) else (low - c, b)
    norm = math.hypot(*v)
    if norm < 1e-300:
        return low, ((1.0, 0.0) if a <= c else (0.0, 1.0))
    return low, (v[0] / norm, v[1] / norm)


class Matching:
    """One match under way, advanced a bounded number of iterations at a time (:func:`match_scans` runs it
    to the end at once): the caller spreads a match over ticks by advancing it a few iterations a tick, and
    the answer is the same, whatever the split, as every step depends only on the scans and the guess.

    An iteration is :func:`match_scans`' formulation summed in another order: each pair's error ``e``
    weighted by ``W`` (``n n^T`` for a point on a reference line, the identity for a lone one), the
    Gauss-Newton sums of ``J^T W J`` and ``J^T W e`` (``J = [I | perp(arm)]``) in one product of a few
    rows, not a Jacobian of a row a lined pair and two a lone one; the same answers to ~1e-15.

    ``done`` once it has converged, run its ``iterations`` or found too few points agreeing; ``result``
    is then the :class:`Match` or None.
    """

    def __init__(self, ref: Reference | np.ndarray, points: np.ndarray, guess: tuple[float, float, float],
                 gate: float = 0.2, iterations: int = 20, max_points: int = MAX_POINTS, prior: float = 0.005,
                 match_reference: int = MATCH_REFERENCE) -> None:
        if not isinstance(ref, Reference):
            ref = reference(ref)
        if ref.points.shape[1] > match_reference:  # the normals stay those found on the denser reference
            chosen = np.linspace(0, ref.points.shape[1] - 1, match_reference).astype(int)
            ref = Reference(ref.points[:, chosen], ref.normals[:, chosen])
        self.gate, self.left, self.prior = gate, iterations, prior
        self.pts = subsample(np.asarray(points, dtype=float), max_points)
        self.done = False
        self.result: Match | None = None
        self.iterations = 0  # run so far
        if ref.points.shape[1] < 10 or self.pts.shape[1] < 10:
            self.done = True
            return
        self.ref = ref.points
        self.ref_aug = np.vstack((-2.0 * ref.points, (ref.points ** 2).sum(axis=0)))
        self.ones = np.ones(self.pts.shape[1])
        self.index = np.arange(self.pts.shape[1])
        # each reference point's weight on a pair's error e: n n^T on a line (across it only), I alone (both
        # ways); as rows (wxx, wxy, wyy), and how many residual rows it stands for (1 or 2)
        nx, ny = ref.normals
        lined = nx * nx + ny * ny > 0.5
        self.weights = np.where(lined, np.vstack((nx * nx, nx * ny, ny * ny)), np.array([[1.0], [0.0], [1.0]]))
        self.rows = np.where(lined, 1.0, 2.0)
        self.guess = [float(g) for g in guess]
        self.x = list(self.guess)
        self.info: list[float] = []
        self.count = 0.0
        self.sq = 0.0
        self.pairs = 0

    def steps(self) -> Generator[None, None, Match | None]:
        """The match an iteration a step, yielding between them; the result is the generator's return value."""
        while not self.done:
            self._iterate()
            if not self.done:
                yield  # (not after the last: the step that ends the match returns its answer)
        return self.result

    def advance(self, iterations: int) -> bool:
        """Run at most ``iterations`` more; True once done."""
        for _ in range(iterations):
            if self.done:
                break
            self._iterate()
        return self.done

    def _iterate(self) -> None:
        gate, x = self.gate, self.x
        c, s = math.cos(x[2]), math.sin(x[2])
        px, py = self.pts
        tx, ty = c * px - s * py, s * px + c * py  # the scan turned: d(moved)/d(theta) = perp(turned)
        mx, my = tx + x[0], ty + x[1]
        # squared distances (n, m) as |a|^2 + |b|^2 - 2 a.b: one matrix product, not an (n, m, 2) array;
        # brute force at this size (at most MAX_POINTS by MAX_REFERENCE) costs less than building a tree
        # squared distances to every reference point, less the scan point's own |a|^2 (the same for its
        # row, so the same nearest): -2 a.b + |b|^2 in one matrix product of (x, y, 1) by (-2 bx, -2 by, |b|^2).
        # Brute force at this size (at most MAX_POINTS by MAX_REFERENCE) costs less than building a tree.
        partial = np.vstack((mx, my, self.ones)).T @ self.ref_aug
        nearest = partial.argmin(axis=1)
        d2 = partial[self.index, nearest] + (mx * mx + my * my)
        dist = np.sqrt(np.maximum(d2, 0.0))
        keep = (dist < gate) & (dist <= 3.0 * max(_median(dist), 0.01))
        pairs = int(np.count_nonzero(keep))
        self.iterations += 1
        if pairs < 10:
            self.done, self.result = True, None
            return
        idx = nearest[keep]
        q = self.ref[:, idx]
        wxx, wxy, wyy = self.weights[:, idx]
        ex, ey = mx[keep] - q[0], my[keep] - q[1]
        ux, uy = -ty[keep], tx[keep]  # d(moved)/d(theta)
        wux, wuy = wxx * ux + wxy * uy, wxy * ux + wyy * uy  # W u
        wex, wey = wxx * ex + wxy * ey, wxy * ex + wyy * ey  # W e
        # the Gauss-Newton sums over the pairs' rows (J = [I | u] a pair, weighted by W), in one product
        sums = np.vstack((wxx, wxy, wyy, wux, wuy, ux * wux + uy * wuy, wex, wey, ux * wex + uy * wey,
                          ex * wex + ey * wey, self.rows[idx])).sum(axis=1).tolist()
        i00, i01, i11, i02, i12, i22, g0, g1, g2, sq, count = sums
        weight = self.prior * count  # the prior on the translation, towards the guess
        g = self.guess
        step = _solve3([[i00 + weight, i01, i02], [i01, i11 + weight, i12], [i02, i12, i22]],
                       [-g0 - weight * (x[0] - g[0]), -g1 - weight * (x[1] - g[1]), -g2])
        if step is None:
            self.done, self.result = True, None
            return
        self.x = [x[0] + step[0], x[1] + step[1], x[2] + step[2]]
        self.info, self.count, self.sq, self.pairs = [i00, i01, i11, i02, i12, i22], count, sq, pairs
        self.left -= 1
        if (math.hypot(step[0], step[1]) < 1e-4 and abs(step[2]) < 1e-5) or self.left <= 0:
            self._finish()

    def _finish(self) -> None:
        self.done = True
        pairs, n = self.pairs, self.pts.shape[1]
        if pairs < 10 or pairs / n < 1.0 / 3.0:
            return
        # the translation's information, the rotation marginalised out: its weaker direction, per row
        i00, i01, i11, i02, i12, i22 = self.info
        r22 = max(i22, 1e-12)
        low, weak = _weakest(i00 - i02 * i02 / r22, i01 - i02 * i12 / r22, i11 - i12 * i12 / r22)
        observed = min(1.0, low / max(0.5 * self.count, 1e-12))
        self.result = Match(self.x[0], self.x[1], self.x[2], pairs, pairs / n, math.sqrt(self.sq / self.count),
                            observed, weak)


def match_scans(ref: Reference | np.ndarray, points: np.ndarray, guess: tuple[float, float, float],
                gate: float = 0.2, iterations: int = 20, max_points: int = MAX_POINTS, prior: float = 0.005,
                match_reference: int = MATCH_REFERENCE) -> Match | None:
    """The motion (``dx``, ``dy``, ``dtheta``) that lays ``points`` ((2, n), the new scan's robot frame)
    on ``ref`` (its frame), from ``guess``; None when too few points agree.

    A pair is kept when its distance is under ``gate`` m and under three times
    the median pair's (a trimmed ICP: outliers never pull the fit). Too few
    pairs kept (under 10, or under a third of the points) is no match: the
    caller has no measurement from this scan rather than a wrong one. The
    whole :class:`Matching` at once.
    """
    matching = Matching(ref, points, guess, gate, iterations, max_points, prior, match_reference)
    matching.advance(iterations)
    return matching.result
