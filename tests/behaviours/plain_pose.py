"""Plain formulations of the pose, row-fit and scan-point hot paths, as they were before the speed work.

``tests/behaviours/test_fast_pose.py`` runs simulations with these patched
in and compares every byte with the shipped fast paths, and compares the
functions themselves, float for float, on varied inputs. Keep them as they
are: they are the reference, not code to improve.
"""

from __future__ import annotations

import math

import numpy as np

from rowpilot.core.freshness import fresh_mask
from rowpilot.estimation.odometry import arc as _arc
from rowpilot.estimation.robot import tread_speeds
from rowpilot.estimation.rowfit import RowFit as PoseFit
from rowpilot.estimation.rowfit import _rows_frame
from rowpilot.behaviours.rows import RowFit
from rowpilot.estimation.scan import _COS, _SIN


# -- behaviours/pose.py ------------------------------------------------------------
def pose_fit_rows(r: np.ndarray, a: np.ndarray, px: np.ndarray, py: np.ndarray, ph: np.ndarray, x: float, y: float,
                  search: float, step: float, bin_m: float = 0.03, min_points: int = 8,
                  min_span: float = 0.3) -> PoseFit | None:
    if len(r) < 2 * min_points:
        return None
    shifts = np.arange(-search, search + step / 2, step)
    ang = ph[None, :] + shifts[:, None] + a[None, :]
    v = py[None, :] + r[None, :] * np.sin(ang) - y
    nb = int(math.ceil(8.0 / bin_m))
    idx = np.clip(((v + 4.0) / bin_m).astype(np.int64), 0, nb - 1)
    counts = np.bincount((idx + nb * np.arange(len(shifts))[:, None]).ravel(), minlength=nb * len(shifts))
    counts = counts.reshape(len(shifts), nb).astype(float)
    score = (counts * counts).sum(axis=1)
    best = int(np.argmax(score))
    shift = float(shifts[best])
    u, v1 = _rows_frame(r, a, px, py, ph, x, y, shift)
    hist = counts[best]
    smooth = np.convolve(hist, [1.0, 2.0, 1.0], mode="same") / 4.0
    order = np.argsort(-smooth)
    taken = np.zeros(nb, dtype=bool)
    lines = []
    slope_num = slope_den = 0.0
    half = max(2, int(round(0.06 / bin_m)))
    for i in order.tolist():
        if smooth[i] < min_points / 4.0:
            break
        if taken[max(0, i - half):i + half + 1].any():
            continue
        taken[max(0, i - 3 * half):i + 3 * half + 1] = True  # lines are at least ~0.4 m apart
        centre = (i + 0.5) * bin_m - 4.0
        sel = np.abs(v1 - centre) <= 2.0 * bin_m
        n = int(sel.sum())
        if n < min_points:
            continue
        us, vs = u[sel], v1[sel]
        if float(us.max() - us.min()) < min_span:
            continue
        du, dv = us - us.mean(), vs - vs.mean()
        slope_num += float(du @ dv)
        slope_den += float(du @ du)
        lines.append((float(vs.mean()), n, float(us.min()), float(us.max()), float(us.mean())))
    if not lines:
        return None
    slope = slope_num / slope_den if slope_den > 1e-9 else 0.0
    shift -= math.atan(slope)
    out = [(vm - slope * um, n, umin, umax) for vm, n, umin, umax, um in lines]
    out.sort()
    return PoseFit(shift, out, float(score[best]))


def localise_predict(self, dt: float, cmd) -> None:
    vl, vr = tread_speeds(cmd, self.neutral, self.span, self.deadband, self.tread_speed)
    v = 0.5 * (vl + vr)
    w = (vr - vl) / self.track_width * self.turn_scale
    self.x, self.y, self.heading = _arc(self.x, self.y, self.heading, v, w, dt)
    self._odo = _arc(*self._odo, v, w, dt)


def np_median(values: list[float]) -> float:
    """What Localise's corrections took of a list: numpy's median."""
    return float(np.median(values))


def localise_scan(self, now: float, window: float):
    try:
        table, stamps = self.bb.table, self.bb.stamps
    except KeyError:
        return None
    r = np.asarray(table, dtype=float)
    st = np.asarray(stamps, dtype=float)
    ok = (r > 0) & (r < self.max_range) & fresh_mask(st, now, window)
    if int(ok.sum()) < 90:
        return None
    ang = np.radians(np.nonzero(ok)[0].astype(float))
    r, st = r[ok] / 1000.0, st[ok]
    h = np.array(self._history)
    if self.started and len(h) > 1:
        oth = np.unwrap(h[:, 3])
        ox, oy, on = np.interp(st, h[:, 0], h[:, 1]), np.interp(st, h[:, 0], h[:, 2]), np.interp(st, h[:, 0], oth)
        nx, ny, nth = h[-1, 1], h[-1, 2], oth[-1]
        c, s = math.cos(nth), math.sin(nth)
        fx, fy = c * (ox - nx) + s * (oy - ny), -s * (ox - nx) + c * (oy - ny)
        c, s = math.cos(self.heading), math.sin(self.heading)
        px, py = self.x + c * fx - s * fy, self.y + s * fx + c * fy
        ph = self.heading + (on - nth)
    else:
        px, py, ph = np.full(len(r), self.x), np.full(len(r), self.y), np.full(len(r), self.heading)
    return r, ang, px, py, ph


# -- behaviours/rows.py ------------------------------------------------------------
def rows_fit_once(x: np.ndarray, y: np.ndarray, side: np.ndarray, min_span: float
                  ) -> tuple[float, np.ndarray, np.ndarray] | None:
    n = np.bincount(side, minlength=2).astype(float)
    safe = np.maximum(n, 1.0)
    mx = np.bincount(side, x, 2) / safe
    my = np.bincount(side, y, 2) / safe
    dx, dy = x - mx[side], y - my[side]
    spans = [np.ptp(x[side == k]) if n[k] else 0.0 for k in (0, 1)]
    long_ = np.array([spans[0] >= min_span, spans[1] >= min_span])
    if not long_.any():
        return None
    w = long_[side]
    sxx = float(dx[w] @ dx[w])
    if sxx <= 1e-6:
        return None
    slope = float(dx[w] @ dy[w]) / sxx
    return slope, my - slope * mx, n


def rows_fit_rows(points: np.ndarray, width: float, near: float = 0.2, far: float = 0.8, reach: float = 1.5,
                  min_points: int = 6, tolerance: float = 0.05, iterations: int = 2, min_span: float = 0.6,
                  prior: RowFit | None = None, gate: float = 0.08) -> RowFit:
    px, py = x, y = points
    ay = np.abs(y)
    band = (ay >= near) & (ay <= far)
    ahead = int(np.count_nonzero(band & (x > reach)))
    sel = band & (np.abs(x) <= reach)
    within = sel
    if prior is not None and prior.slope is not None:
        for c, on_side in ((prior.left, y > 0), (prior.right, y < 0)):
            if c is not None:
                sel &= ~on_side | (np.abs(y - prior.slope * x - c) <= gate)
    x, y = x[sel], y[sel]
    side = (y < 0).astype(np.int64)
    fit = None
    tolerances = [3.0 * tolerance] + [tolerance] * max(0, iterations - 1)
    for i in range(iterations + 1):
        n = np.bincount(side, minlength=2)
        if n.max(initial=0) < min_points:
            return RowFit(None, None, None, None, None, ahead, width)
        if n.min() < min_points:
            keep = n[side] >= min_points
            x, y, side = x[keep], y[keep], side[keep]
        fit = rows_fit_once(x, y, side, min_span)
        if fit is None:
            return RowFit(None, None, None, None, None, ahead, width)
        if i == iterations:
            break
        slope, cs, _ = fit
        keep = np.abs(y - slope * x - cs[side]) <= tolerances[i]
        x, y, side = x[keep], y[keep], side[keep]
    assert fit is not None
    slope, cs, n = fit
    used = [n[k] >= min_points and np.ptp(x[side == k]) >= min_span for k in (0, 1)]
    if not any(used):
        return RowFit(None, None, None, None, None, ahead, width)
    lines = [float(cs[0]) if used[0] else None, float(cs[1]) if used[1] else None]
    ends: list[float | None] = [None, None]
    for k, sign in ((0, 1.0), (1, -1.0)):
        c = lines[k] if lines[k] is not None else (lines[1 - k] + sign * width if lines[1 - k] is not None else None)
        if c is None:
            continue
        on = within & (np.abs(py - slope * px - c) <= tolerance)
        if on.any():
            end = float(px[on].max())
            ends[k] = end if lines[k] is not None or end > float(x[side == 1 - k].max()) else None
    return RowFit(slope, lines[0], lines[1], ends[0], ends[1], ahead, width)


# -- behaviours/scan.py ------------------------------------------------------------
def table_points(table: np.ndarray, stamps: np.ndarray, now: float | None, stale_after: float = 0.5,
                 max_range: int = 3000, min_range: int = 100, speed: float = 0.0, rate: float = 0.0) -> np.ndarray:
    r = np.asarray(table)
    ok = (r > min_range) & (r < max_range)
    if now is not None:
        ok &= fresh_mask(stamps, now, stale_after)
    idx = np.flatnonzero(ok)
    d = r[idx] * 0.001
    x, y = d * _COS[idx], d * _SIN[idx]
    if now is not None and (speed or rate):
        age = now - stamps[idx]
        x = x - speed * age
        turn = -rate * age
        c, s = np.cos(turn), np.sin(turn)
        x, y = c * x - s * y, s * x + c * y
    return np.vstack((x, y))
