"""The rows in one scan: the heading at which its points line up, and the plant lines found there.

:func:`fit_rows` is most of :class:`~rowpilot.behaviours.pose.Localise`'s
cost; it and its helpers are pure functions of numpy arrays and floats, kept
apart from the leaf so the build compiles them (``rowpilot/compiled.py``).
Every step keeps the floats of the plain formulation
(``tests/behaviours/plain_pose.py``).
"""

from __future__ import annotations

import math
from functools import lru_cache
from itertools import chain
from typing import Iterable, NamedTuple

import numpy as np

__all__ = ["RowFit", "fit_rows", "median", "aisle_pair_pitch"]


class RowFit(NamedTuple):
    heading: float  # rad: the heading (rows frame) at which the points line up best
    lines: list[tuple[float, int, float, float]]  # per plant line: v (m, across, robot-centred), points, u min, u max
    score: float


def _rows_frame(r: np.ndarray, a: np.ndarray, px: np.ndarray, py: np.ndarray, ph: np.ndarray,
                x: float, y: float, heading_shift: float) -> tuple[np.ndarray, np.ndarray]:
    """Points (u, v) in the rows frame, centred on (x, y), from ranges ``r`` at angles ``a`` taken from poses p."""
    ang = ph + heading_shift + a
    return px + r * np.cos(ang) - x, py + r * np.sin(ang) - y


@lru_cache(maxsize=16)
def _shift_table(search: float, step: float, nb: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The heading shifts searched, each one's offset into the flat histogram, and [cos, sin, 1, offset] of each.

    Read-only, built once per (search, step, bins).
    """
    shifts = np.arange(-search, search + step / 2, step)
    offsets = nb * np.arange(len(shifts), dtype=np.int64)[:, None]
    trig = np.column_stack((np.cos(shifts), np.sin(shifts), np.ones(len(shifts)), offsets[:, 0].astype(float)))
    for arr in (shifts, offsets, trig):
        arr.flags.writeable = False
    return shifts, offsets, trig


# The search's bins by the angle-sum formula (_search_bins) differ from the plain formula's values
# by rounding alone: under 1e-9 of a bin within these bounds (about 6e-10 at worst). Nearer than
# _BIN_MARGIN to a bin edge, or outside the bounds, the plain formula decides (one search in ~300).
_BIN_MARGIN = 1e-7
_BOUNDS = (100.0, 1e3, 20.0, 20.0)  # |r| m, |py| m, |ph| rad, |a| rad
_BOUND_Y, _BOUND_BIN, _BOUND_SEARCH = 1e3, 0.01, 6.0  # |y| m, the smallest bin_m, |search| rad (|step| <= 1)
_BOUND_CELLS = 1 << 20  # shifts x bins: the flat histogram's bins, kept below 2**20 (their floats' ulp 2e-10)


def _search_bins(r: np.ndarray, a: np.ndarray, py: np.ndarray, ph: np.ndarray, y: float, bin_m: float,
                 trig: np.ndarray, nb: int) -> np.ndarray | None:
    """``trunc((py + r * sin(ph + shift + a) - y + 4) / bin_m) + nb * shift index`` per shift and point, or None.

    The plain formula takes a sine per shift and point (most of the
    search's cost); ``sin(t + s) = sin t cos s + cos t sin s`` takes one per
    point, and the shifts' terms (with each shift's offset into the flat
    histogram) are one matrix product. The two formulas' values differ by
    rounding only, far less than ``_BIN_MARGIN`` of a bin: where every value
    is farther than that from a bin edge they fall in the same bins, which
    are returned. None where one is not, or a value may fall outside the
    histogram (the plain formula clips it), or the inputs are outside the
    bounds the margin is proven for: the caller uses the plain formula, whose
    rounding then decides.
    """
    if not (bin_m >= _BOUND_BIN and -_BOUND_Y <= y <= _BOUND_Y):
        return None
    for bound, arr in zip(_BOUNDS, (r, py, ph, a)):
        if not (np.maximum.reduce(arr) <= bound and np.minimum.reduce(arr) >= -bound):
            return None  # (a NaN fails too)
    t = ph + a
    rb = r / bin_m
    terms = np.empty((4, len(r)))  # per point, in bins: r sin t, r cos t, py - y + 4; and 1 for the offset
    np.multiply(np.sin(t), rb, out=terms[0])
    np.multiply(np.cos(t, out=t), rb, out=terms[1])
    base = np.subtract(py, y, out=terms[2])
    base += 4.0
    base /= bin_m
    terms[3] = 1.0
    # |r sin(t + s)| <= |r|: every value a bin or more inside the histogram, the plain clipping does nothing.
    reach = np.maximum.reduce(np.abs(rb))
    if not (np.minimum.reduce(base) - reach >= 1.0 and np.maximum.reduce(base) + reach <= nb - 1.0):
        return None
    q = trig @ terms
    idx = q.astype(np.int64)
    frac = np.subtract(q, idx, out=q)
    if not (np.minimum.reduce(frac, axis=None) > _BIN_MARGIN
            and np.maximum.reduce(frac, axis=None) < 1.0 - _BIN_MARGIN):
        return None  # a value next to a bin edge: only the plain formula's rounding can say which side
    return idx


def fit_rows(r: np.ndarray, a: np.ndarray, px: np.ndarray, py: np.ndarray, ph: np.ndarray, x: float, y: float,
             search: float, step: float, bin_m: float = 0.03, min_points: int = 8,
             min_span: float = 0.3) -> RowFit | None:
    """The heading correction and the plant lines of one scan.

    ``r`` (m) and ``a`` (rad) are the scan's ranges and angles, ``px, py,
    ph`` the estimated pose each was taken from. Headings ``-search ..
    search`` (rad, in ``step``) are added to ``ph``; the one whose points
    bunch best across the rows (the sum of squared histogram counts of
    ``v`` in ``bin_m`` bins) wins. Then lines are the histogram's peaks with
    ``min_points`` or more points spanning ``min_span`` m along, and the
    shared slope of the points about their lines refines the heading.
    Returns None when no line is found.

    Written for speed (it is most of Localise's cost), with the same floats
    as the plain formulation (``tests/behaviours/plain_pose.py``): the bins
    of the search by one sine per point where that provably gives the same
    bins (:func:`_search_bins`), else by the plain operations in their
    order; the scores summed as integers (squared counts: exact in any order); the
    peaks' selection done for all candidates at once, each line's sums and
    dot products on 1-D arrays as before (numpy's pairwise sums and BLAS's
    dot give other bits on other layouts).
    """
    if len(r) < 2 * min_points:
        return None
    nb = int(math.ceil(8.0 / bin_m))
    shifts, offsets, trig = _shift_table(search, step, nb)
    k = len(shifts)
    # One sine a point pays off from about 8 shifts (the 5 of a fine search: the plain path is cheaper).
    fast = k >= 8 and abs(search) <= _BOUND_SEARCH and abs(step) <= 1.0 and k * nb <= _BOUND_CELLS
    idx = _search_bins(r, a, py, ph, y, bin_m, trig, nb) if fast else None  # the flat bins
    if idx is None:
        v = np.add(ph, shifts[:, None])  # ph + shift + a, then py + r * sin(.) - y: the plain order
        np.add(v, a, out=v)
        np.sin(v, out=v)
        np.multiply(r, v, out=v)
        np.add(py, v, out=v)
        np.subtract(v, y, out=v)
        q = np.add(v, 4.0, out=v)
        np.divide(q, bin_m, out=q)
        idx = q.astype(np.int64)
        np.maximum(idx, 0, out=idx)  # np.clip's checks cost more than the clipping
        np.minimum(idx, nb - 1, out=idx)
        idx += offsets
    counts = np.bincount(idx.ravel(), minlength=nb * k).reshape(k, nb)
    score = np.einsum("ij,ij->i", counts, counts)
    best = int(score.argmax())
    shift = float(shifts[best])
    u, v1 = _rows_frame(r, a, px, py, ph, x, y, shift)
    hist = counts[best]
    smooth = 2 * hist  # the [1, 2, 1] convolution, in integers: the same values as the plain floats
    smooth[1:] += hist[:-1]
    smooth[:-1] += hist[1:]
    smooth = smooth / 4.0
    order = np.argsort(-smooth)
    # The peaks tried, in the plain loop's order: it goes down the sorted smooth histogram and
    # stops at the first below min_points / 4, and which bins are taken depends on that order alone.
    tried = order[:int(np.count_nonzero(smooth >= min_points / 4.0))].tolist()
    half = max(2, int(round(0.06 / bin_m)))
    taken = bytearray(nb)
    peaks = []
    for i in tried:
        if taken.find(1, max(0, i - half), i + half + 1) >= 0:
            continue
        lo, hi = max(0, i - 3 * half), min(nb, i + 3 * half + 1)
        taken[lo:hi] = b"\x01" * (hi - lo)  # lines are at least ~0.4 m apart
        peaks.append(i)
    lines = []
    slope_num = slope_den = 0.0
    if peaks:
        centres = (np.array(peaks, dtype=float) + 0.5) * bin_m - 4.0
        near = np.abs(v1 - centres[:, None]) <= 2.0 * bin_m
        counted = np.add.reduce(near, axis=1).tolist()
        for sel, n in zip(near, counted):
            if n < min_points:
                continue
            us = u[sel]
            umin, umax = float(np.minimum.reduce(us)), float(np.maximum.reduce(us))
            if umax - umin < min_span:
                continue
            vs = v1[sel]
            um, vm = np.add.reduce(us) / n, np.add.reduce(vs) / n  # ndarray.mean's sum and division
            du, dv = us - um, vs - vm
            slope_num += float(du @ dv)
            slope_den += float(du @ du)
            lines.append((float(vm), n, umin, umax, float(um)))
    if not lines:
        return None
    # The points of every line share one slope: what is left of the heading error.
    slope = slope_num / slope_den if slope_den > 1e-9 else 0.0
    # Lines still rising by ``slope`` in the rows frame: the points are turned that much too far.
    shift -= math.atan(slope)
    # The line positions at u = 0 after removing the tilt.
    out = [(vm - slope * um, n, umin, umax) for vm, n, umin, umax, um in lines]
    out.sort()
    return RowFit(shift, out, float(score[best]))


def history_columns(rows: Iterable[tuple[float, float, float, float]], n: int) -> np.ndarray:
    """``n`` rows of four floats as four contiguous columns (np.fromiter: no type discovery per row)."""
    return np.fromiter(chain.from_iterable(rows), np.float64, 4 * n).reshape(n, 4).T.copy()


def median(values: list[float]) -> float:
    """``float(np.median(values))`` of a short list of floats, without numpy's 10-20 us a call.

    The middle value, or the two middle ones' sum halved, as numpy's mean of
    them gives it. With a zero among them (numpy's partition may pick -0.0 or
    0.0) or a NaN, numpy itself.
    """
    s = sorted(values)
    n = len(s)
    if not n or 0.0 in s or any(v != v for v in s):
        return float(np.median(values))
    m = n // 2
    return float(s[m]) if n % 2 else float(s[m - 1] + s[m]) / 2.0


def aisle_pair_pitch(lines: list[float], aisle_width: float | None, tol: float = 0.08) -> float | None:
    """Median distance between the middles of two neighbouring aisles in ``lines`` (sorted offsets, m).

    An aisle is two consecutive lines ``aisle_width`` (within ``tol``) apart; two aisles are
    neighbours when one bed (a gap of 0.3-2.0 m) lies between them. None when no such pair is seen.
    """
    if aisle_width is None or len(lines) < 4:
        return None
    v = np.asarray(lines, dtype=float)
    g = np.diff(v)
    found = [0.5 * (v[i + 2] + v[i + 3]) - 0.5 * (v[i] + v[i + 1]) for i in range(len(v) - 3)
             if abs(g[i] - aisle_width) < tol and abs(g[i + 2] - aisle_width) < tol and 0.3 < g[i + 1] < 2.0]
    found = [p for p in found if 0.7 < p < 3.2]
    return median(found) if found else None
