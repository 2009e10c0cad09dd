"""Where the robot is, without GPS: dead reckoning from its own motor commands, corrected by the rows.

The robot has its LIDAR and the commands it sent. :class:`Localise`
integrates the commands (the original motor formula inverted, as
``sim/robot.py`` documents) and corrects the estimate from what every field
of beds looks like to a LIDAR: plant lines, all parallel, a known lattice
across, ending where the beds end.

- **Heading**: the scan is searched for the direction in which its points
  line up best (a small Hough search round the predicted heading); plant
  lines are parallel, so this is the heading against the rows, in an aisle
  (two lines) as in a headland (the ends of many).
- **Across the rows**: the lines found are matched to the lattice of plant
  lines, ``-j * pitch +- aisle_width / 2`` for aisle ``j``; the residual
  corrects ``y``. The aisle width is measured in the aisle (the two lines
  beside the robot), the pitch in a headland (between the middles of two aisles seen whole), starting
  from the ``pitch`` parameter.
- **Along the rows**: where the lines seen near the robot end together is a
  bed end. The first sighting of each end (the start side, the far side) is
  remembered as a landmark; later sightings correct ``x``.

The frame ("rows frame") is fixed at the first scan: ``x`` along the rows,
0 at the start, positive the way the robot faced; ``y`` to the left, 0 on
the start aisle's centre line; heading 0 along +x. Aisle ``j`` (0 the start
aisle, counting to the right) is centred on ``y = -j * pitch``.
"""

from __future__ import annotations

import math
from collections import deque
from itertools import chain, islice
from functools import lru_cache
from typing import Any, Iterable, NamedTuple

import numpy as np

from rowpilot.behaviours import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.behaviours.freshness import fresh_mask
from rowpilot.behaviours.io import Clock
from rowpilot.behaviours.values import MotorCommand

__all__ = ["Pose", "Lattice", "Localise", "tread_speeds", "fit_rows", "RowFit"]

_RADIANS = np.radians(np.arange(360, dtype=float))  # np.radians of each table index


class Pose(NamedTuple):
    x: float  # m along the rows from the start
    y: float  # m to the left of the start aisle's centre line
    heading: float  # rad, -pi..pi, 0 = along +x


class Lattice(NamedTuple):
    """What the localiser has learnt of the field (None: not seen yet)."""

    aisle_width: float  # m, plant line to plant line across an aisle
    pitch: float  # m, aisle centre to aisle centre
    x_lo: float | None  # x of the bed ends where the beds begin behind the start (the start side)
    x_hi: float | None  # x of the far bed ends


def tread_speeds(cmd: MotorCommand | tuple[int, int], neutral: float, span: float,
                 deadband: tuple[float, float] | None, tread_speed: float) -> tuple[float, float]:
    """(left, right) tread speeds in m/s for two servo commands: the original's formula inverted."""
    out = []
    for c in cmd:
        if deadband is not None and deadband[0] <= c <= deadband[1]:
            out.append(0.0)
            continue
        p = (neutral - c) / span
        out.append(max(-1.0, min(1.0, p)) * tread_speed)
    return out[0], out[1]


def _arc(x: float, y: float, th: float, v: float, w: float, dt: float) -> tuple[float, float, float]:
    """The pose after ``dt`` s at speed ``v`` and turn rate ``w``: an exact arc."""
    if abs(w * dt) < 1e-9:
        return x + v * dt * math.cos(th), y + v * dt * math.sin(th), th
    th2 = th + w * dt
    return (x + v / w * (math.sin(th2) - math.sin(th)), y - v / w * (math.cos(th2) - math.cos(th)),
            math.remainder(th2, math.tau))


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


def _columns(rows: Iterable[tuple[float, float, float, float]], n: int) -> np.ndarray:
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


class Localise(Leaf):
    """Dead reckoning from the motor commands, corrected from the rows in the LIDAR table.

    Each tick integrates the motor command written last tick (it drove the
    robot since) over the bound clock's time step: tread speeds from the
    original's motor formula inverted (``neutral``, ``span``, ``deadband``,
    ``tread_speed``), ``v = (vL + vR) / 2``, ``omega = (vR - vL) /
    track_width``. Every ``fix_every`` s, with enough fresh table angles,
    each angle's point is placed from the pose estimated when it was
    sampled (so a turning robot's scan is not smeared), and
    :func:`fit_rows` gives the heading; the lines it finds correct ``y``
    against the lattice and, where they end together near the robot,
    ``x`` against the bed ends (module docstring).

    Reads: ``table``, ``stamps``, ``command``, the clock bound as ``clock``.
    Writes: ``pose`` (Pose in the rows frame), ``lattice`` (Lattice),
    ``aisle`` (the nearest aisle's index, 0 = start aisle, counting to the
    right). Returns: SUCCESS (RUNNING-free: it never holds the tree).

    Args:
        neutral, span, deadband: the motor formula, as ``MotorsOut`` and the controller use it.
        tread_speed: m/s of a tread at tread percent 1 (the seed's MAX_FORWARD_SPEED).
        track_width: m between the tread centre lines.
        pitch: m, aisle centre to aisle centre, until measured in a headland.
        fix_every: s between corrections from the scan.
        heading_gain, lateral_gain, along_gain: fraction of each measured error corrected per fix.
        search: degrees either side of the predicted heading searched for the rows.
        end_reach: m; bed ends farther along than this are not used (sparse points there).
        window: s; table angles older than this are not used (a LIDAR turn is 0.375 s).
        max_range: mm the table stores for no return.
    """

    INPUT_PORTS = {
        "table": PortInformation(object),
        "stamps": PortInformation(object),
        "command": PortInformation(MotorCommand),
    }
    OUTPUT_PORTS = {"pose": PortInformation(Pose), "lattice": PortInformation(Lattice), "aisle": PortInformation(int)}
    WIRING = {"table": keys.LIDAR_TABLE, "stamps": keys.LIDAR_STAMPS, "command": keys.MOTORS,
              "pose": keys.POSE, "lattice": keys.POSE_LATTICE, "aisle": keys.POSE_AISLE}

    def __init__(
        self,
        name: str | None = None,
        neutral: float = 95.0,
        span: float = 70.0,
        deadband: list[float] = [90.0, 95.0],
        tread_speed: float = 0.5,
        track_width: float = 0.40,
        pitch: float = 1.7,
        fix_every: float = 0.1,
        heading_gain: float = 1.0,
        lateral_gain: float = 0.4,
        along_gain: float = 0.3,
        search: float = 25.0,
        end_reach: float = 1.5,
        window: float = 0.25,
        max_range: int = 3000,
    ) -> None:
        super().__init__(name or "Localise")
        if span <= 0 or tread_speed <= 0 or track_width <= 0 or pitch <= 0 or fix_every <= 0:
            raise ValueError("span, tread_speed, track_width, pitch and fix_every must be > 0")
        if deadband and len(deadband) != 2:
            raise ValueError("deadband is [low, high] or empty")
        self.neutral, self.span = float(neutral), float(span)
        self.deadband = (float(deadband[0]), float(deadband[1])) if deadband else None
        self.tread_speed, self.track_width = float(tread_speed), float(track_width)
        self.pitch0 = float(pitch)
        self.fix_every = float(fix_every)
        self.heading_gain, self.lateral_gain, self.along_gain = heading_gain, lateral_gain, along_gain
        self.search = math.radians(search)
        self.end_reach = end_reach
        self.max_range = max_range
        self.window = window
        self.clock: Clock | None = None
        self.reset()

    def reset(self) -> None:
        self.x = self.y = self.heading = 0.0
        self.started = False  # the first fix sets the frame
        self.aisle_width: float | None = None
        self.pitch = self.pitch0
        self.x_lo: float | None = None
        self.x_hi: float | None = None
        self._quality: dict[str, float] = {}
        self._pending: dict[str, list[float]] = {}
        self._fixes = 0  # per landmark: how far along it was sighted from
        self._last: float | None = None
        self._last_fix = -math.inf
        self._odo = (0.0, 0.0, 0.0)
        # Skid steering turns less than the treads say: the ratio, learnt from the heading fixes.
        self.turn_scale = 1.0
        self._odo_at_fix = 0.0
        self._search = self.search  # dead reckoning alone, never corrected: the motion between two times
        self._history: deque[tuple[float, float, float, float]] = deque(maxlen=80)
        # The history as columns (_history_array) as the last _scan built it, and how many rows had been
        # appended then: a fix converts only the rows appended since (keyed on the count, never a stale row).
        self._appended = 0
        self._hist_arr: np.ndarray | None = None
        self._hist_appended = 0
        self._vw_key: tuple | None = None  # what _predict's (v, w) were worked out from
        self._vw = (0.0, 0.0)

    def setup(self, **kwargs: Any) -> None:
        clock = kwargs.get("clock")
        if clock is None:
            raise RuntimeError(f"{self.name}: Localise needs a clock bound as 'clock' (simulator and 'rowpilot run' bind one)")
        self.clock = clock

    # -- dead reckoning --------------------------------------------------------
    def _predict(self, dt: float, cmd: MotorCommand) -> None:
        # The command changes a few times a second, the ratio at a fix: (v, w) kept for what they come from.
        key = (cmd, self.turn_scale, self.neutral, self.span, self.deadband, self.tread_speed, self.track_width)
        if key != self._vw_key:
            vl, vr = tread_speeds(cmd, self.neutral, self.span, self.deadband, self.tread_speed)
            self._vw = (0.5 * (vl + vr), (vr - vl) / self.track_width * self.turn_scale)
            self._vw_key = key
        v, w = self._vw
        self.x, self.y, self.heading = _arc(self.x, self.y, self.heading, v, w, dt)
        self._odo = _arc(*self._odo, v, w, dt)

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        now = self.clock()
        bb = self.bb
        if self._last is not None and self.started:
            dt = now - self._last
            if 0.0 < dt < 1.0:
                try:
                    cmd = bb.command
                except KeyError:
                    cmd = MotorCommand(int(self.neutral), int(self.neutral))
                self._predict(dt, cmd)
        self._last = now
        self._history.append((now, *self._odo))
        self._appended += 1
        fixed = now - self._last_fix >= self.fix_every
        if fixed:
            self._last_fix = now
            self._fix(now)
        bb.pose = Pose(self.x, self.y, self.heading)
        bb.aisle = aisle = int(round(-self.y / self.pitch))
        if fixed or not self.started:
            # What it learnt changes only at a fix; so does the message (formatting costs, every tick).
            bb.lattice = Lattice(self.aisle_width or 0.0, self.pitch, self.x_lo, self.x_hi)
            self.feedback_message = (f"x {self.x:+.2f} y {self.y:+.2f} h {math.degrees(self.heading):+.1f} "
                                     f"aisle {aisle} pitch {self.pitch:.2f}")
        return Status.SUCCESS

    # -- corrections from the scan ----------------------------------------------
    def _history_array(self) -> np.ndarray:
        """``np.array(self._history, dtype=float).T``, C-contiguous: rows time, x, y, heading of the odometry.

        The last one built, its dropped columns cut and the rows appended since
        added (keyed on the count of rows appended, so never a stale or missing one).
        """
        hist = self._history
        new = self._appended - self._hist_appended
        cols = self._hist_arr
        if cols is None or not 0 <= new < len(hist):
            cols = _columns(hist, len(hist))
        elif new:
            keep = len(hist) - new  # rows of the last array still in the deque, its newest
            cols = np.concatenate((cols[:, cols.shape[1] - keep:], _columns(islice(hist, keep, None), new)), axis=1)
        self._hist_arr, self._hist_appended = cols, self._appended
        return cols

    def _scan(self, now: float, window: float):
        try:
            table, stamps = self.bb.table, self.bb.stamps
        except KeyError:
            return None
        r = np.asarray(table)  # compared as it is, converted for the points taken only (the same values)
        st = np.asarray(stamps, dtype=float)
        # Only the last part-turn: the older a point, the more the dead reckoning's error smears it.
        ok = r > 0
        ok &= r < self.max_range
        ok &= fresh_mask(st, now, window)
        idx = np.flatnonzero(ok)
        if len(idx) < 90:
            return None
        # np.radians of each index, from a table of one turn (the same products).
        ang = _RADIANS[idx] if len(r) <= len(_RADIANS) else np.radians(idx.astype(float))
        r, st = r[idx].astype(float) / 1000.0, st[idx]
        h = self._history_array()
        # The pose each point was taken from: the estimate now, moved back by the odometry's
        # motion between the point's stamp and now (corrections since do not smear the scan).
        if self.started and h.shape[1] > 1:
            t, hx, hy, th = h
            dd = th[1:] - th[:-1]  # np.diff
            if np.maximum.reduce(np.abs(dd)) < math.pi:
                # No step of half a turn: np.unwrap's correction is all zeros, and it returns th + 0.0.
                oth = th + 0.0
                oth[0] = th[0]
            else:
                oth = np.unwrap(th)
            ox, oy, on = np.interp(st, t, hx), np.interp(st, t, hy), np.interp(st, t, oth)
            nx, ny, nth = hx[-1], hy[-1], oth[-1]
            c, s = math.cos(nth), math.sin(nth)
            ox -= nx
            oy -= ny
            fx, fy = c * ox + s * oy, -s * ox + c * oy  # in the odometry's frame now
            c, s = math.cos(self.heading), math.sin(self.heading)
            px = c * fx
            np.add(self.x, px, out=px)
            px -= s * fy
            py = s * fx
            np.add(self.y, py, out=py)
            py += c * fy
            on -= nth
            ph = np.add(self.heading, on, out=on)
        else:
            px, py, ph = np.full(len(r), self.x), np.full(len(r), self.y), np.full(len(r), self.heading)
        return r, ang, px, py, ph

    def _fix(self, now: float) -> None:
        scan = self._scan(now, self.window if self.started else 0.45)
        if scan is None:
            return
        r, ang, px, py, ph = scan
        first = not self.started
        search = math.radians(25.0) if first else self._search
        step = math.radians(2.0)  # coarse: the shared slope of the lines found refines it
        fit = fit_rows(r, ang, px, py, ph, self.x, self.y, search, step)
        turned = self._odo[2] - self._odo_at_fix  # odometry's turn since the last fix
        self._odo_at_fix = self._odo[2]
        if fit is None:
            self._search = min(math.radians(25.0), 2 * self._search)
            return
        if first:
            self._start(fit)
            return
        # A correction at the edge of the search may be cut short: search wider next time.
        at_edge = abs(fit.heading) > 0.8 * search
        self._search = min(math.radians(25.0), 2 * search) if at_edge else self.search
        turned = math.remainder(turned, math.tau)
        if abs(turned) > math.radians(2.0) and not at_edge:
            ratio = (turned + fit.heading) / turned
            self.turn_scale = min(1.1, max(0.5, self.turn_scale + 0.05 * (ratio - self.turn_scale)))
        self.heading = math.remainder(self.heading + self.heading_gain * fit.heading, math.tau)
        near = [(v, n, lo, hi) for v, n, lo, hi in fit.lines if abs(v) < 1.6]
        self._correct_across(near)
        if abs(fit.heading) > math.radians(1.5):
            return
        # Widths and ends from the whole turn (a part-turn cuts lines short: false ends), and
        # only when it lines up with the estimate (a tilted scan merges, splits and cuts lines).
        self._fixes += 1
        if self._fixes % 3:
            return  # the lattice changes slowly: every third fix is enough
        full = self._scan(now, 0.45)
        if full is None or len(full[0]) < 120:  # a headland leaves many angles without a return
            return
        whole = fit_rows(*full, self.x, self.y, math.radians(1.0), math.radians(0.5))
        if whole is None or abs(whole.heading) > math.radians(1.0):
            return
        self._measure_widths(whole.lines)
        self._correct_along([ln for ln in whole.lines if abs(ln[0]) < 1.6 and ln[1] >= 20])

    def _start(self, fit: RowFit) -> None:
        """The first scan fixes the frame: heading along the rows, y = 0 midway between the two lines beside."""
        left = [v for v, *_ in fit.lines if v > 0]
        right = [v for v, *_ in fit.lines if v < 0]
        self.heading = fit.heading
        if left and right:
            cl, cr = min(left), max(right)
            if 0.4 < cl - cr < 1.6:
                self.aisle_width = cl - cr
                self.y = -(cl + cr) / 2.0
        self.started = True
        self._correct_along([(v, n, lo, hi) for v, n, lo, hi in fit.lines if abs(v) < 1.6])

    def _measure_widths(self, lines: list[tuple[float, int, float, float]]) -> None:
        vs = [v for v, *_ in lines]
        left = [v for v in vs if v > 0]
        right = [v for v in vs if v < 0]
        if left and right and self._in_rows():
            w = min(left) - max(right)
            if self.aisle_width is None:
                if 0.4 < w < 1.6:
                    self.aisle_width = w
            elif abs(w - self.aisle_width) < 0.15:
                self.aisle_width += 0.2 * (w - self.aisle_width)
        # The pitch, from a headland: the distance between the middles of two neighbouring aisles,
        # each seen whole (its two lines one aisle's width apart). Only aisle-facing edges are
        # used: a bed's far edge seen across its end is seen short by a plant's radius (a single
        # plant shows its near side), which made bed + aisle gaps 0.2 m short on plants.yaml.
        # Only lines seen along half a metre or more: a crate's side is a short line too.
        long = [v for v, n, lo, hi in lines if hi - lo >= 0.45 and n >= 10]
        pitch = aisle_pair_pitch(long, self.aisle_width) if not self._in_rows() else None
        if pitch is not None:
            self.pitch += 0.2 * (pitch - self.pitch)

    def _in_rows(self) -> bool:
        lo, hi = self.x_lo, self.x_hi
        return (lo is None or self.x > lo + 0.3) and (hi is None or self.x < hi - 0.3)

    def _correct_across(self, near: list[tuple[float, int, float, float]]) -> None:
        if self.aisle_width is None or not near:
            return
        half, p = self.aisle_width / 2.0, self.pitch
        tol = max(0.12, min(0.25, 0.3 * min(self.aisle_width, p - self.aisle_width)))
        res = []
        for v, *_ in near:
            yy = self.y + v
            best = None
            for side in (1.0, -1.0):
                j = round((side * half - yy) / p)
                e = yy - (-j * p + side * half)
                if best is None or abs(e) < abs(best):
                    best = e
            if best is not None and abs(best) < tol:
                res.append(best)
        if res:
            self.y -= self.lateral_gain * median(res)

    def _correct_along(self, near: list[tuple[float, int, float, float]]) -> None:
        """Bed ends: where two or more lines near the robot end within ``end_reach`` of it, together.

        The points of a line thin out with distance along it, so an end seen
        from afar is seen short: each landmark keeps its nearest sighting,
        and only sightings within ``end_reach / 2`` correct ``x``.
        """
        reach = self.end_reach
        starts = [lo for v, n, lo, hi in near if -reach < lo < reach]  # lines begin here: the beds go on in +x
        ends = [hi for v, n, lo, hi in near if -reach < hi < reach]  # lines end here
        for found, which in ((starts, "x_lo"), (ends, "x_hi")):
            if len(found) < 2:
                continue
            found.sort()
            at = median(found)
            if found[-1] - found[0] > 0.3 and len(found) < 3:
                continue  # two lines that do not end together: a gap, not a bed end
            seen = self.x + at
            mark = getattr(self, which)
            quality = self._quality.get(which, math.inf)
            if mark is not None and abs(seen - mark) >= 1.5:
                continue  # not this end
            if abs(at) < reach / 2 and mark is not None:
                self.x += self.along_gain * (mark - seen)
                seen = self.x + at
            if mark is None:
                # A new landmark only from sightings that agree, fix after fix (not a gap's edge,
                # not a tilted scan), and a far end well beyond the start side's.
                if which == "x_hi" and self.x_lo is not None and seen < self.x_lo + 3.0:
                    continue
                pending = self._pending.setdefault(which, [])
                pending.append(seen)
                if len(pending) < 3 or max(pending[-3:]) - min(pending[-3:]) > 0.1:
                    continue
                seen = median(pending[-3:])
            if abs(at) < quality:
                # A nearer sighting than the one the landmark has: it is the better figure.
                setattr(self, which, seen if mark is None else mark + 0.5 * (seen - mark))
                self._quality[which] = abs(at)
