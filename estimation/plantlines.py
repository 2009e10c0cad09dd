"""The plant lines in one scan: rowpilot's one line finder, and the aisle the robot is in.

Every field of beds looks alike to a LIDAR: plant lines, all parallel, a
lattice across. :func:`find_lines` finds them in the scan points (robot
frame, m; ``estimation/scan.py``) once per scan, and every consumer reads its
:class:`PlantLines` (``/rows/lines``):

- the row follower and the row end (:func:`aisle`: the line either side);
- the localiser (``estimation/localiser.py``: the heading against the rows,
  the lines across against the lattice, their ends against the bed ends);
- the headland turn (``estimation/headland.py``: the lines in a frame fixed to
  the bed ends).

How it finds them: the points are projected across each direction in
``prior ± search`` (the rows' direction in the robot frame, tracked scan to
scan; a robot turning left sees the rows turn right); the direction whose
histogram of across-offsets (``bin_m`` bins) bunches best (the sum of the
squared counts) wins. Its peaks are the lines, each the points within two
bins of a peak; the shared slope of every line's points about its own mean
refines the direction, and each line is then refitted to the points within
``tolerance`` of it, so a leaf, a stalk or a crate corner a hand's width off
the line does not pull it. A line keeps its extent along the rows (the
farthest points either way: a row going on past a gap is one line), so a
consumer can tell a bed end (lines ending together) from a gap.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from rowpilot.estimation.masks import set_indices

__all__ = ["Line", "PlantLines", "NO_LINES", "find_lines", "AisleFit", "NO_AISLE", "aisle", "line_run", "median"]


class Line(NamedTuple):
    """One plant line, in the robot frame turned to the lines' direction (m)."""

    offset: float  # across, to the left of the robot's reference point (perpendicular to the lines)
    n: int  # points on it
    near: float  # along the lines' direction: the least of its points (behind, or nearest ahead)
    far: float  # the greatest

    @property
    def span(self) -> float:
        return self.far - self.near


class PlantLines(NamedTuple):
    """The lines of one scan: their shared direction (rad in the robot frame, left positive) and each line."""

    direction: float  # the rows' direction in the robot frame, within ±pi/2 (the search's, with no line)
    lines: tuple[Line, ...]  # by offset, right to left
    time: float  # clock time of the points they were found in
    found: bool  # any line at all (else ``direction`` is the prior the search was made round)
    points: int = 0  # scan points searched


NO_LINES = PlantLines(0.0, (), float("-inf"), False)


def median(values: list[float]) -> float:
    """The median of a short list (the middle value, or the two middle ones' mean), without numpy's call cost."""
    s = sorted(values)
    n = len(s)
    if not n:
        raise ValueError("median of no values")
    m = n // 2
    return float(s[m]) if n % 2 else 0.5 * (s[m - 1] + s[m])


@lru_cache(maxsize=16)
def _rows(k: int, nb: int) -> tuple[np.ndarray, np.ndarray]:
    """Each direction's first and last bin in the flat histogram, as (k, 1) columns."""
    first = (nb * np.arange(k, dtype=np.int64))[:, None]
    out = (first, first + (nb - 1))
    for arr in out:
        arr.flags.writeable = False
    return out


@lru_cache(maxsize=16)
def _search_table(search: float, step: float, bin_m: float, reach: float) -> tuple[np.ndarray, np.ndarray, int]:
    """The directions searched (offsets from the prior) and, per direction, [-sin/bin, cos/bin, offset] rows:
    one product with [x; y; 1] (points turned to the prior) gives every point's bin in a flat histogram."""
    deltas = np.arange(-search, search + step / 2, step)
    nb = int(math.ceil(2 * reach / bin_m))
    table = np.column_stack((-np.sin(deltas) / bin_m, np.cos(deltas) / bin_m,
                             reach / bin_m + nb * np.arange(len(deltas), dtype=float)))
    for arr in (deltas, table):
        arr.flags.writeable = False
    return deltas, table, nb


def _columns(*columns: np.ndarray) -> np.ndarray:
    """``np.column_stack((ones, *columns))``: the same (n, 1 + k) C-ordered array, built column by column.

    column_stack's own cost (10-20 µs on these few hundred points) was a tenth of :func:`find_lines`;
    the products it feeds get the very same array, so their floats are the same bit for bit.
    """
    out = np.empty((columns[0].shape[0], 1 + len(columns)))
    out[:, 0] = 1.0
    for j, column in enumerate(columns, 1):
        out[:, j] = column
    return out


def find_lines(points: np.ndarray, prior: float = 0.0, search: float = math.radians(24.0),
               step: float = math.radians(2.0), time: float = float("-inf"), bin_m: float = 0.03,
               min_points: int = 5, tolerance: float = 0.05, reach: float = 4.0) -> PlantLines:
    """The plant lines in robot-frame ``points`` ((2, n), m), searched at directions ``prior ± search``.

    A line needs ``min_points`` points. The shared direction is refined by
    the slope of every line's points about its mean, weighted by how far they
    spread along it (a stub says little about it). The histogram reaches
    ``reach`` m across either way (a point beyond counts in its edge bin).

    Written for small arrays (a scan is a few hundred points): about fifty
    numpy calls, each over every direction or every line at once; the
    refinement is the first-order turn (under 1e-4 relative for the residual
    of a search step of a few degrees).
    """
    n = points.shape[1]
    if n < 2 * min_points:
        return PlantLines(prior, (), time, False, n)
    deltas, table, nb = _search_table(search, step, bin_m, reach)
    k = len(deltas)
    c0, s0 = math.cos(prior), math.sin(prior)
    # The table's rows turned by the prior: [-sin(p+d), cos(p+d)] = [-sin d, cos d] @ R(p)
    turned = table[:, :2] @ np.array(((c0, s0), (-s0, c0)))
    q = turned @ points
    q += table[:, 2:]  # (k, n): each point's bin per direction, offset into the flat histogram
    idx = q.astype(np.int64)
    rows = _rows(k, nb)
    np.maximum(idx, rows[0], out=idx)  # a point farther across than reach counts in its direction's edge bin
    np.minimum(idx, rows[1], out=idx)
    counts = np.bincount(idx.ravel(), minlength=nb * k).reshape(k, nb)
    # Each direction's sum of squared counts: integers, exact in any order (np.einsum's Python-level
    # dispatch cost more than the sum itself).
    score = np.add.reduce(counts * counts, axis=1)
    best = int(score.argmax())
    d = prior + float(deltas[best])
    v = q[best]
    v -= nb * best + reach / bin_m
    v *= bin_m  # across the lines, m
    hist = counts[best]
    smooth = 2 * hist
    smooth[1:] += hist[:-1]
    smooth[:-1] += hist[1:]  # the [1, 2, 1] smoothing, in integers (4x the mean)
    # Peaks: bins at least as high as the one before and higher than the one after, highest first;
    # a lower peak within 0.18 m of a higher one is the same line's shoulder (lines are ~0.3 m apart or more).
    top = smooth >= min_points
    top[1:] &= smooth[1:] >= smooth[:-1]
    top[:-1] &= smooth[:-1] > smooth[1:]
    found = set_indices(top)
    heights = smooth[found].tolist()
    peaks: list[float] = []
    taken: list[int] = []
    apart = max(3, round(0.18 / bin_m))
    for h, i in sorted(zip(heights, found.tolist()), key=lambda hi: (-hi[0], hi[1])):
        if all(abs(i - j) > apart for j in taken):
            taken.append(i)
            peaks.append((i + 0.5) * bin_m - reach)
    if not peaks:
        return PlantLines(math.remainder(d, math.pi), (), time, False, n)
    x, y = points[0], points[1]
    c, s = math.cos(d), math.sin(d)
    u = c * x + s * y  # along the direction found
    members = (np.abs(v - np.array(peaks)[:, None]) <= 2.0 * bin_m).astype(float)  # (lines, n)
    # Each line's count and sums of u, v, u^2, uv in one product: (lines, n) @ (n, 5).
    sums = (members @ _columns(u, v, u * u, u * v)).T.tolist()
    num = den = 0.0
    for m, su, sv, suu, suv in zip(*sums):
        if m >= min_points:
            num += suv - su * sv / m
            den += suu - su * su / m
    slope = num / den if den > 1e-9 else 0.0  # the points still rise along the lines: turned too little
    mids = [(sv - slope * su) / m for m, su, sv, _, _ in zip(*sums) if m >= min_points]
    if not mids:
        return PlantLines(math.remainder(d, math.pi), (), time, False, n)
    d += math.atan(slope)
    w = v - slope * u  # across the refined direction (to first order)
    u += slope * v  # along it
    # The refit: every point within tolerance of its refined line.
    on = np.abs(w - np.array(mids)[:, None]) <= tolerance
    count_sum = (on @ _columns(w)).tolist()  # each line's points and their sum across
    # (the ufuncs' reductions are what .min() / .max() call, without numpy's Python-level wrapper)
    near = np.minimum.reduce(np.where(on, u, np.inf), axis=1).tolist()
    far = np.maximum.reduce(np.where(on, u, -np.inf), axis=1).tolist()
    lines = [Line(sw / c_, int(c_), lo_, hi_) for (c_, sw), lo_, hi_ in zip(count_sum, near, far) if c_ >= min_points]
    # Lines have no sense (pi periodic): the direction is kept within +-pi/2, the lines' frame turned with it.
    wrapped = math.remainder(d, math.pi)
    if round((d - wrapped) / math.pi) % 2:
        lines = [Line(-ln.offset, ln.n, -ln.far, -ln.near) for ln in lines]
    lines.sort()
    return PlantLines(wrapped, tuple(lines), time, bool(lines), n)


class AisleFit(NamedTuple):
    """The plant lines either side of the robot, in the robot frame (m; x ahead, y left)."""

    slope: float | None  # dy/dx of both lines; positive: the rows point left of the robot's heading
    left: float | None  # y of the left line at x = 0 (None: not seen)
    right: float | None  # y of the right line at x = 0
    left_end: float | None  # x of the farthest left-line point ahead
    right_end: float | None
    ahead: int  # points in the side bands ahead of the robot, beyond ``reach``
    width: float  # the aisle width measured so far (left - right), m

    @property
    def heading(self) -> float:
        """The rows' direction in the robot frame, rad (the robot's heading error is minus this)."""
        return 0.0 if self.slope is None else math.atan(self.slope)

    def middle(self) -> float | None:
        """y of the aisle's middle at x = 0, from both lines or from one and the measured width."""
        if self.left is not None and self.right is not None:
            return 0.5 * (self.left + self.right)
        if self.left is not None:
            return self.left - 0.5 * self.width
        if self.right is not None:
            return self.right + 0.5 * self.width
        return None


NO_AISLE = AisleFit(None, None, None, None, None, 0, 0.9)


def aisle(found: PlantLines, points: np.ndarray, width: float, near: float = 0.2, far: float = 0.8,
          min_points: int = 6, min_span: float = 0.6, reach: float = 1.5, max_heading: float = math.radians(45.0),
          gap: float = 0.35, tol: float = 0.1) -> AisleFit:
    """The aisle the robot is in: the nearest line either side ``near..far`` m across, from ``found``.

    A line steered on has ``min_points`` points spanning ``min_span`` m
    along (what remains beside the robot past a bed end, or an object's side,
    is no line to steer on); lines at more than ``max_heading`` to the robot
    are no aisle it is in. ``ahead`` counts the points in the side bands
    beyond ``reach`` ahead (where a row that goes on after a gap shows).
    ``width`` is the caller's running measure of the aisle width.

    A line's end is its farthest point, unless a part of it past a gap
    (neighbours more than ``gap`` m apart, within ``tol`` of the line)
    begins beyond where the other line has ended: a bed does not go on
    alone past the other bed's end after a gap, but a crate in line with it
    in the headland does (issue 20: real field 4 drove out to the crate's
    far side, then past the field's known edge). Its end is then where its
    points end before that gap, when that gap lies within ``reach`` (farther,
    the points thin out to a gap's size at a grazing angle) and this line ran
    on at least as far as the other, within a gap (a line broken well short of
    the other's end is a hole in a ragged canopy). A gap in one line mid-row
    leaves it alone: the other line runs on beside it.
    """
    x, y = points[0], points[1]
    ay = np.abs(y)
    band = (ay >= near) & (ay <= far)
    ahead = int(np.count_nonzero(band & (x > reach)))
    d = found.direction
    if not found.lines or abs(d) > max_heading:
        return AisleFit(None, None, None, None, None, ahead, width)
    cos_d = math.cos(d)
    steered = [line for line in found.lines if line.n >= min_points and line.span >= min_span]
    # The nearest line either side; but not one that begins only past where a line farther out on its side
    # ends: that lies beyond the bed end (a crate's side face in the headland, in the aisle's mouth, read as
    # the line: real field 17 drove 1.3 m past the bed end beside one, to the field's known edge).
    lefts = sorted((line for line in steered if near <= line.offset <= far), key=lambda line: line.offset)
    rights = sorted((line for line in steered if -far <= line.offset <= -near), key=lambda line: -line.offset)
    left, right = _aisle_line(lefts), _aisle_line(rights)
    if left is None and right is None:
        return AisleFit(None, None, None, None, None, ahead, width)

    def at_zero(line: Line | None) -> float | None:
        return None if line is None else line.offset / cos_d

    sin_d = math.sin(d)
    along = x * cos_d + y * sin_d

    def end(line: Line | None, other: Line | None) -> float | None:
        if line is None:
            return None
        far_x = line.far
        if other is not None and other.far < far_x:
            run = line_run(along[np.abs(y * cos_d - x * sin_d - line.offset) <= tol], gap, other.far)
            # Only a gap within ``reach`` (farther on, a line's points thin out to the gap's size at a grazing
            # angle), and only where this line runs on at least as far as the other, within a gap: a line
            # broken well short of where the other ends is a hole in a ragged canopy, not a bed end (the
            # MuJoCo world's canopy_straddle turned inside its first aisle, a metre short of the end).
            if run is not None and other.far - gap <= run < reach:
                far_x = run
        return far_x * cos_d - line.offset * sin_d

    return AisleFit(math.tan(d), at_zero(left), at_zero(right), end(left, right), end(right, left), ahead, width)


def _aisle_line(side: list[Line], gap: float = 0.05) -> Line | None:
    """The aisle's line among the candidates of one side (nearest first): the nearest that does not begin
    past the far end of one farther out (within ``gap`` m)."""
    for i, line in enumerate(side):
        if not any(line.near > outer.far - gap for outer in side[i + 1:]):
            return line
    return None


def line_run(along: np.ndarray, gap: float, after: float) -> float | None:
    """Where a line's points end before its first gap (neighbours more than ``gap`` m apart) past ``after``.

    ``along`` holds the line's points along it (m, robot at 0). The part
    past such a gap begins beyond ``after`` (where the other line ends);
    None when no gap has its far side there.
    """
    mine = np.sort(along)
    breaks = np.flatnonzero(np.diff(mine) > gap)
    past = breaks[mine[breaks + 1] > after]
    return None if past.size == 0 else float(mine[past[0]])
