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
from itertools import islice
from typing import Any, NamedTuple

import numpy as np

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.core.freshness import fresh_mask
from rowpilot.core.io import Clock
from rowpilot.estimation.odometry import arc as _arc
from rowpilot.estimation.odometry import tread_speeds
from rowpilot.estimation.rowfit import RowFit, history_columns, aisle_pair_pitch, fit_rows, median
from rowpilot.core.values import MotorCommand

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
            cols = history_columns(hist, len(hist))
        elif new:
            keep = len(hist) - new  # rows of the last array still in the deque, its newest
            cols = np.concatenate((cols[:, cols.shape[1] - keep:], history_columns(islice(hist, keep, None), new)), axis=1)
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
