"""Exact 2-D geometry of a field: LIDAR rays against plant lines and plants, and the robot's footprint.

Everything is vectorised with numpy over (rays x objects) and reuses its
buffers: the simulator casts about ten rays a tick, each from its own pose,
and a fresh set of large temporaries per call would cost more in allocation
than in arithmetic. Objects more than ``reach`` from the last cull centre are
left out of the arrays until the robot has moved ``slack`` metres.
"""

from __future__ import annotations

import heapq
import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from rowpilot.sim.field import Field

_EPS = 1e-12
# cast_few keeps every object within a millimetre of its rays' bounding box (rounding is ~1e-15 m here).
_CULL_MARGIN = 1e-3
# Up to this many circles cast_few culls in a Python loop; beyond it, numpy's one pass is cheaper.
_FEW_CIRCLES = 24
# Footprint.at_least's allowance for rounding (distances here are good to ~1e-15 m).
_BOUND_MARGIN = 1e-9


def _segment_point_distance(seg: np.ndarray, x: float, y: float) -> np.ndarray:
    ax, ay, bx, by = seg[:, 0], seg[:, 1], seg[:, 2], seg[:, 3]
    ex, ey = bx - ax, by - ay
    den = ex * ex + ey * ey
    u = np.clip(((x - ax) * ex + (y - ay) * ey) / np.where(den > 0, den, 1.0), 0.0, 1.0)
    return np.hypot(ax + u * ex - x, ay + u * ey - y)


class _Buffers:
    """Scratch arrays of shape (rows, cols), grown when a call needs more; the views per row count kept."""

    def __init__(self, names: tuple[str, ...]) -> None:
        self.names = names
        self.shape = (0, 0)
        self.arrays: dict[str, np.ndarray] = {}
        self._views: dict[int, dict[str, np.ndarray]] = {}

    def get(self, rows: int, cols: int) -> dict[str, np.ndarray]:
        if rows > self.shape[0] or cols != self.shape[1]:
            r = max(rows, self.shape[0] if cols == self.shape[1] else 0, 16)
            self.shape = (r, cols)
            self.arrays = {n: np.empty((r, cols)) for n in self.names}
            self._views = {}
        views = self._views.get(rows)
        if views is None:
            views = self._views[rows] = {n: a[:rows] for n, a in self.arrays.items()}
        return views


class RayCaster:
    """Distances along rays to the nearest plant line, plant or obstacle.

    ``cast(ox, oy, angle)`` takes arrays of ray origins and world angles
    (radians, CCW from +x) and returns the distance in metres to the first
    hit, ``inf`` where nothing lies within ``max_range``.
    """

    def __init__(self, segments: np.ndarray, circles: np.ndarray, max_range: float, slack: float = 0.5) -> None:
        self.all_segments = np.asarray(segments, dtype=float).reshape(-1, 4)
        self.all_circles = np.asarray(circles, dtype=float).reshape(-1, 3)
        self.max_range = float(max_range)
        self.slack = slack
        self.reach = max_range + slack
        self._centre: tuple[float, float] | None = None
        self._sbuf = _Buffers(("den", "t", "u", "tmp"))
        self._cbuf = _Buffers(("fx", "fy", "b", "c", "tmp"))
        self.set_cull(None)

    def set_cull(self, centre: tuple[float, float] | None) -> None:
        """Keep only objects within ``reach`` of ``centre`` (None: keep all)."""
        segs, circ = self.all_segments, self.all_circles
        if centre is not None:
            x, y = centre
            if len(segs):
                segs = segs[_segment_point_distance(segs, x, y) <= self.reach]
            if len(circ):
                circ = circ[np.hypot(circ[:, 0] - x, circ[:, 1] - y) - circ[:, 2] <= self.reach]
        self._centre = centre
        self._culled = (segs, circ)
        # Per segment, as (1, n) rows for broadcasting: start a, direction e, and a x e.
        ax, ay = segs[:, 0], segs[:, 1]
        ex, ey = segs[:, 2] - ax, segs[:, 3] - ay
        self.sax, self.say = ax[None, :].copy(), ay[None, :].copy()
        self.sex, self.sey = ex[None, :].copy(), ey[None, :].copy()
        self.saxe = (ax * ey - ay * ex)[None, :].copy()
        self.ccx = circ[:, 0][None, :].copy()
        self.ccy = circ[:, 1][None, :].copy()
        self.cr2 = (circ[:, 2] ** 2)[None, :].copy()
        self.n_segments = len(segs)
        self.n_circles = len(circ)
        # cast_few's rows, as Python floats taken from the arrays above (the same values, bit for bit):
        # per segment its bounding box and terms, per circle its bounding box and terms. Typed, so the
        # compiled build tests the boxes and does the rays' arithmetic on C doubles (the same IEEE
        # operations in the same order) instead of on Python objects.
        sx0, sy0, sx1, sy1 = (segs[:, i] for i in range(4))
        self._seg_rows: list[tuple[float, float, float, float, tuple[float, float, float, float, float]]] = [
            (x_lo, x_hi, y_lo, y_hi, (ax_, ay_, ex_, ey_, axe_)) for x_lo, x_hi, y_lo, y_hi, ax_, ay_, ex_, ey_, axe_ in zip(
                np.minimum(sx0, sx1).tolist(), np.maximum(sx0, sx1).tolist(),
                np.minimum(sy0, sy1).tolist(), np.maximum(sy0, sy1).tolist(),
                self.sax[0].tolist(), self.say[0].tolist(), self.sex[0].tolist(),
                self.sey[0].tolist(), self.saxe[0].tolist())]
        cr = circ[:, 2]
        self._circ_lo_x, self._circ_hi_x = self.ccx[0] - cr, self.ccx[0] + cr
        self._circ_lo_y, self._circ_hi_y = self.ccy[0] - cr, self.ccy[0] + cr
        self._circ_rows: list[tuple[float, float, float, float, tuple[float, float, float, float]]] = [
            (x_lo, x_hi, y_lo, y_hi, (cx_, cy_, r2_, reach_)) for x_lo, x_hi, y_lo, y_hi, cx_, cy_, r2_, reach_ in zip(
                self._circ_lo_x.tolist(), self._circ_hi_x.tolist(), self._circ_lo_y.tolist(),
                self._circ_hi_y.tolist(), self.ccx[0].tolist(), self.ccy[0].tolist(),
                self.cr2[0].tolist(), (cr + _CULL_MARGIN).tolist())]

    @property
    def culled_around(self) -> tuple[float, float] | None:
        """The centre the objects were last culled around (None: not culled)."""
        return self._centre

    def culled(self) -> tuple[np.ndarray, np.ndarray]:
        """The segments and circles the caster tests now (after culling)."""
        return self._culled

    def follow(self, x: float, y: float) -> None:
        """Re-cull around (x, y) once it is ``slack`` from the last centre; rays must start within slack of it."""
        c = self._centre
        if c is None or (x - c[0]) ** 2 + (y - c[1]) ** 2 > self.slack * self.slack:
            self.set_cull((x, y))

    def cast(self, ox: np.ndarray, oy: np.ndarray, angle: np.ndarray) -> np.ndarray:
        ox = np.asarray(ox, dtype=float).reshape(-1, 1)
        oy = np.asarray(oy, dtype=float).reshape(-1, 1)
        angle = np.asarray(angle, dtype=float).reshape(-1, 1)
        k = max(len(ox), len(angle))
        dx = np.cos(angle)
        dy = np.sin(angle)
        if self.n_segments:
            best = self._segments(ox, oy, dx, dy, k)
            if self.n_circles:
                np.minimum(best, self._circles(ox, oy, dx, dy, k), out=best)
        elif self.n_circles:
            best = self._circles(ox, oy, dx, dy, k)
        else:
            best = np.full(k, np.inf)
        best[best > self.max_range] = np.inf
        return best

    def cast_few(self, ox: list[float], oy: list[float], dx: list[float], dy: list[float]) -> list[float]:
        """:meth:`cast` for the handful of rays of one tick, in plain floats: the same distances, bit for bit.

        ``dx``/``dy`` are the rays' directions, numpy's cosines and sines of
        their angles (as :meth:`cast` takes them); ``ox``/``oy`` hold one
        origin per ray (or one for all). Numpy's cost
        per call is most of a ten-ray cast, and most objects lie nowhere near
        a tick's rays: only the objects whose bounding box meets the rays'
        (with a millimetre to spare, far beyond any rounding) are tested,
        each with the products and differences :meth:`_segments` and
        :meth:`_circles` take, in their order (IEEE arithmetic, so the same
        floats).
        """
        k = len(dx)
        if not k:
            return []
        if len(ox) != k:
            ox, oy = ox * k, oy * k
        # A box holding every ray (a segment from its origin to max_range along it): the origins' box
        # stretched by max_range times the most negative and most positive direction components.
        far = self.max_range + _CULL_MARGIN
        lo, hi = _span(dx)
        o_lo, o_hi = _span(ox)
        x0 = o_lo + far * (lo if lo < 0.0 else 0.0) - _CULL_MARGIN
        x1 = o_hi + far * (hi if hi > 0.0 else 0.0) + _CULL_MARGIN
        lo, hi = _span(dy)
        o_lo, o_hi = _span(oy)
        y0 = o_lo + far * (lo if lo < 0.0 else 0.0) - _CULL_MARGIN
        y1 = o_hi + far * (hi if hi > 0.0 else 0.0) + _CULL_MARGIN
        segs = [r[4] for r in self._seg_rows if r[0] <= x1 and r[1] >= x0 and r[2] <= y1 and r[3] >= y0]
        circ = self._circles_in(x0, x1, y0, y1) if self.n_circles else []
        inf = math.inf
        if not segs and not circ:
            return [inf] * k
        sqrt = math.sqrt
        out = []
        for o_x, o_y, d_x, d_y in zip(ox, oy, dx, dy):
            best = inf
            if segs:
                odx = o_x * d_y - o_y * d_x  # o x d
                for ax, ay, ex_, ey_, axe in segs:
                    den = d_x * ey_ - d_y * ex_  # d x e; parallel never hits
                    if den == 0.0:
                        continue
                    t = (axe - (o_x * ey_ - o_y * ex_)) / den
                    if t < 0.0 or t > best:
                        continue
                    u = ((ax * d_y - ay * d_x) - odx) / den
                    if u < 0.0 or u > 1.0:
                        continue
                    best = t
            for cx, cy, r2, reach in circ:
                fx = cx - o_x
                fy = cy - o_y
                # The ray's line passes farther than r from the centre (by a margin far beyond
                # rounding): the discriminant below is negative, and the origin is outside.
                cross = fx * d_y - fy * d_x
                if cross > reach or cross < -reach:
                    continue
                c = (fx * fx + fy * fy) - r2
                if c < 0.0:
                    t = 0.0  # the origin inside a circle sees it at distance 0
                else:
                    b = fx * d_x + fy * d_y
                    disc = b * b - c
                    if disc < 0.0:
                        continue
                    t = b - sqrt(disc)
                    if t < 0.0:
                        continue
                if t < best:
                    best = t
            out.append(inf if best > self.max_range else best)
        return out

    def _circles_in(self, x0: float, x1: float, y0: float, y1: float) -> list[tuple[float, float, float, float]]:
        """(x, y, r^2, r + margin) of the circles whose bounding box meets [x0, x1] x [y0, y1]."""
        if self.n_circles <= _FEW_CIRCLES:
            return [r[4] for r in self._circ_rows if r[0] <= x1 and r[1] >= x0 and r[2] <= y1 and r[3] >= y0]
        hit = (self._circ_lo_x <= x1) & (self._circ_hi_x >= x0) & (self._circ_lo_y <= y1) & (self._circ_hi_y >= y0)
        rows = self._circ_rows
        return [rows[i][4] for i in np.flatnonzero(hit).tolist()]

    def _segments(self, ox, oy, dx, dy, k) -> np.ndarray:
        # Ray o + t d, segment a + u e:  t = ((a - o) x e) / (d x e),  u = ((a - o) x d) / (d x e),
        # with (a - o) x e = a x e - o x e  and  (a - o) x d = a x d - o x d  (o x d per ray).
        b = self._sbuf.get(k, self.n_segments)
        den, t, u, tmp = b["den"], b["t"], b["u"], b["tmp"]
        np.multiply(dx, self.sey, out=den)
        np.multiply(dy, self.sex, out=tmp)
        np.subtract(den, tmp, out=den)  # d x e
        np.multiply(ox, self.sey, out=t)
        np.multiply(oy, self.sex, out=tmp)
        np.subtract(t, tmp, out=t)
        np.subtract(self.saxe, t, out=t)  # (a - o) x e
        np.multiply(self.sax, dy, out=u)
        np.multiply(self.say, dx, out=tmp)
        np.subtract(u, tmp, out=u)
        np.subtract(u, ox * dy - oy * dx, out=u)  # (a - o) x d
        # A ray parallel to a segment (d x e == 0) never hits it here.
        parallel = den == 0.0
        den[parallel] = 1.0
        np.divide(t, den, out=t)
        np.divide(u, den, out=u)
        miss = parallel | (t < 0.0) | (u < 0.0) | (u > 1.0)
        t[miss] = np.inf
        return t.min(axis=1)

    def _circles(self, ox, oy, dx, dy, k) -> np.ndarray:
        # |o + t d - c|^2 = r^2 with |d| = 1: t = b - sqrt(b^2 - c), b = d.(c - o), c = |c - o|^2 - r^2.
        buf = self._cbuf.get(k, self.n_circles)
        fx, fy, bb, cc, tmp = buf["fx"], buf["fy"], buf["b"], buf["c"], buf["tmp"]
        np.subtract(self.ccx, ox, out=fx)
        np.subtract(self.ccy, oy, out=fy)
        np.multiply(fx, dx, out=bb)
        np.multiply(fy, dy, out=tmp)
        np.add(bb, tmp, out=bb)
        np.multiply(fx, fx, out=cc)
        np.multiply(fy, fy, out=tmp)
        np.add(cc, tmp, out=cc)
        np.subtract(cc, self.cr2, out=cc)
        # discriminant into tmp
        np.multiply(bb, bb, out=tmp)
        np.subtract(tmp, cc, out=tmp)
        miss = tmp < 0.0
        tmp[miss] = 0.0
        np.sqrt(tmp, out=tmp)
        np.subtract(bb, tmp, out=tmp)
        # an origin inside a circle (cc < 0) sees it at distance 0
        inside = cc < 0.0
        tmp[inside] = 0.0
        miss |= (tmp < 0.0)
        miss &= ~inside
        tmp[miss] = np.inf
        return tmp.min(axis=1)


class Footprint:
    """The robot's rectangular footprint against the field's objects: clearance and contact.

    ``clearance(x, y, heading)`` is the distance from the rectangle (centred
    on the robot's reference point, ``length`` along the heading) to the
    nearest plant line, plant or obstacle: 0 when they touch or overlap. The
    centre lies inside the rectangle, so an object ``d`` from the centre is
    between ``d - reach`` and ``d`` from the rectangle (``reach`` is the half
    diagonal); only objects that could be nearest get the exact test.
    """

    def __init__(self, field: "Field", slack: float = 0.5) -> None:
        self.hx = field.robot.length / 2
        self.hy = field.robot.width / 2
        self.rmax = math.hypot(self.hx, self.hy)
        self.all_segments = field.segments
        self.all_circles = field.circles
        self.segment_kinds = field.segment_kinds
        self.circle_kinds = field.circle_kinds
        self.slack = slack
        self.reach = self.rmax + 2 * slack + 1.0
        self._centre: tuple[float, float] | None = None
        # Clearances up to this do not depend on where the objects were last culled around: an object
        # left out lies more than reach - slack from the pose, and cannot be nearer than the one kept that
        # gives such a clearance (see at_least, which may therefore skip calls of clearance).
        self.cull_free = self.reach - slack - 2 * self.rmax - _BOUND_MARGIN
        self._watch_centre: tuple[float, float] | None = None
        self._watch_floor = -math.inf

    def _near(self, x: float, y: float) -> tuple[np.ndarray, np.ndarray]:
        """Indices of the segments and circles within ``reach`` of (x, y)."""
        segs, circ = self.all_segments, self.all_circles
        si = np.nonzero(_segment_point_distance(segs, x, y) <= self.reach)[0] if len(segs) else np.zeros(0, int)
        ci = (
            np.nonzero(np.hypot(circ[:, 0] - x, circ[:, 1] - y) - circ[:, 2] <= self.reach)[0]
            if len(circ)
            else np.zeros(0, int)
        )
        return si, ci

    def _cull(self, x: float, y: float) -> None:
        segs, circ = self.all_segments, self.all_circles
        si, ci = self._near(x, y)
        self._segs = [(tuple(segs[i].tolist()), self.segment_kinds[i]) for i in si.tolist()]
        # _point_segment's per-segment terms, worked out once per cull: (ax, ay, ex, ey, |e|^2, (seg, kind))
        self._seg_terms = [(ax, ay, bx - ax, by - ay, (bx - ax) * (bx - ax) + (by - ay) * (by - ay), (seg, kind))
                           for seg, kind in self._segs for ax, ay, bx, by in (seg,)]
        self._circ = circ[ci]
        self._circ_list = self._circ.tolist()
        self._circ_kinds = [self.circle_kinds[i] for i in ci.tolist()]
        self._centre = (x, y)

    def clearance(self, x: float, y: float, heading: float) -> tuple[float, str | None]:
        """(clearance in m, what is nearest) at this pose; ``inf, None`` with nothing in reach."""
        c = self._centre
        if c is None or (x - c[0]) ** 2 + (y - c[1]) ** 2 > self.slack * self.slack:
            self._cull(x, y)
        rmax = self.rmax
        # Centre distances: an upper bound on the clearance, and the candidates.
        near: list[tuple[float, int, Any]] = []
        upper = math.inf
        hypot = math.hypot
        for ax, ay, ex, ey, den, obj in self._seg_terms:  # _point_segment(x, y, *seg), inlined
            u = ((x - ax) * ex + (y - ay) * ey) / den if den > 0 else 0.0
            u = 0.0 if u < 0.0 else 1.0 if u > 1.0 else u
            d = hypot(ax + u * ex - x, ay + u * ey - y)
            near.append((d, 0, obj))
            if d < upper:
                upper = d
        circ = self._circ
        if len(circ):
            dc = np.hypot(circ[:, 0] - x, circ[:, 1] - y) - circ[:, 2]
            dcl = dc.tolist()
            i = int(np.argmin(dc))
            if dcl[i] < upper:
                upper = dcl[i]
            for j in np.nonzero(dc - rmax <= upper)[0].tolist():
                near.append((dcl[j], 1, j))
        ch, sh = math.cos(heading), math.sin(heading)
        hx, hy = self.hx, self.hy
        best, what = math.inf, None
        for d, kind, what_ in near:
            if d - rmax > upper or d - rmax >= best:
                continue
            if kind == 0:
                (ax, ay, bx, by), label = what_
                ax, ay, bx, by = ax - x, ay - y, bx - x, by - y
                e = _rect_segment(hx, hy, ax * ch + ay * sh, -ax * sh + ay * ch, bx * ch + by * sh, -bx * sh + by * ch)
            else:
                cx, cy, r = self._circ_list[what_]
                label = self._circ_kinds[what_]
                cx, cy = cx - x, cy - y
                lx = abs(cx * ch + cy * sh) - hx
                ly = abs(-cx * sh + cy * ch) - hy
                e = hypot(0.0 if lx < 0.0 else lx, 0.0 if ly < 0.0 else ly) - r  # max(l, 0.0), written out
            if e < best:
                best, what = e, label
        return max(best, 0.0), what


    def at_least(self, x: float, y: float, heading: float, travel: float, floor: float) -> bool:
        """True if ``clearance(x, y, heading)[0] >= floor`` is shown without computing it; False: not shown.

        ``travel`` is the tank's travel counter, a bound on how far any
        footprint point has moved since an earlier call's. Each object nearby
        keeps its last exact distance; it is due again once the travel since
        could have brought it under the floor (a heap ordered by that travel),
        so a tick costs the objects that are near the floor, not all of them.
        A robot that holds its line beside a plant line keeps its clearance
        within millimetres of the run's minimum, where the tank's own bound
        says nothing. The distances are :meth:`clearance`'s, object for
        object. Floors from ``cull_free`` up are never shown (what is
        nearest beyond it depends on where clearance last culled).
        """
        if not floor < self.cull_free:
            return False
        c = self._watch_centre
        if c is None or (x - c[0]) ** 2 + (y - c[1]) ** 2 > self.slack * self.slack or floor > self._watch_floor:
            self._watch(x, y)
        self._watch_floor = floor
        heap = self._watch_heap
        items = self._watch_items
        target = floor + _BOUND_MARGIN
        ch = sh = 0.0
        trig = False
        hx, hy = self.hx, self.hy
        done: list[tuple[float, int]] = []  # (due, i) of the objects tested now, back on the heap after the loop
        while heap[0][0] <= travel:
            i: int = heapq.heappop(heap)[1]
            if not trig:
                ch, sh, trig = math.cos(heading), math.sin(heading), True
            kind, a, b, c_, d = items[i]
            if kind == 0:  # as in clearance
                ax, ay, bx, by = a - x, b - y, c_ - x, d - y
                e = _rect_segment(hx, hy, ax * ch + ay * sh, -ax * sh + ay * ch, bx * ch + by * sh, -bx * sh + by * ch)
            else:
                cx, cy = a - x, b - y
                lx = abs(cx * ch + cy * sh) - hx
                ly = abs(-cx * sh + cy * ch) - hy
                e = math.hypot(0.0 if lx < 0.0 else lx, 0.0 if ly < 0.0 else ly) - c_
            if e < floor:  # clearance <= e: under the floor
                done.append((-math.inf, i))  # due at once next time
                for item in done:
                    heapq.heappush(heap, item)
                return False
            # Due when the travel since could take it under the floor (with the rounding allowance):
            # at once next time if it is that close already.
            done.append((travel + (e - target), i))
        for item in done:
            heapq.heappush(heap, item)
        return True

    def _watch(self, x: float, y: float) -> None:
        """at_least's objects: those within reach of (x, y), each due at once."""
        si, ci = self._near(x, y)
        segs, circ = self.all_segments, self.all_circles
        # Typed, so the compiled build's tests run on C doubles (the same IEEE operations as on Python floats).
        items: list[tuple[int, float, float, float, float]] = []
        for i in si.tolist():
            ax, ay, bx, by = segs[i].tolist()
            items.append((0, ax, ay, bx, by))
        for j in ci.tolist():
            cx, cy, r = circ[j].tolist()
            items.append((1, cx, cy, r, 0.0))
        self._watch_items = items
        # One sentinel never due, so the heap is never empty.
        heap: list[tuple[float, int]] = [(-math.inf, i) for i in range(len(items))]
        heap.append((math.inf, -1))
        self._watch_heap = heap
        self._watch_centre = (x, y)


def _span(values: list[float]) -> tuple[float, float]:
    """``(min(values), max(values))`` in one typed pass: the builtins' comparisons in their order (the first
    of equal values kept), without their generic calls (about 1,500 instructions each, compiled, on ten rays)."""
    lo = hi = values[0]
    for v in values:
        if v < lo:
            lo = v
        if v > hi:
            hi = v
    return lo, hi


def _point_segment(x: float, y: float, ax: float, ay: float, bx: float, by: float) -> float:
    ex, ey = bx - ax, by - ay
    den = ex * ex + ey * ey
    u = ((x - ax) * ex + (y - ay) * ey) / den if den > 0 else 0.0
    u = 0.0 if u < 0.0 else 1.0 if u > 1.0 else u
    return math.hypot(ax + u * ex - x, ay + u * ey - y)


def _rect_segment(hx: float, hy: float, px: float, py: float, qx: float, qy: float) -> float:
    """Distance from the box [-hx, hx] x [-hy, hy] to the segment p-q (0 if they meet)."""
    # (min and max written out as comparisons: the same results, without the builtins' calls)
    ex, ey = qx - px, qy - py
    # Separating axes of a box and a segment: the box's two axes and the segment's normal.
    if ((px <= hx or qx <= hx) and (px >= -hx or qx >= -hx) and (py <= hy or qy <= hy) and (py >= -hy or qy >= -hy)
            and abs(px * ey - py * ex) <= hx * abs(ey) + hy * abs(ex)):
        return 0.0
    # Apart: the nearest pair is a segment end to the box or a box corner to the segment.
    hypot = math.hypot
    a, b = abs(px) - hx, abs(py) - hy
    d = hypot(0.0 if a < 0.0 else a, 0.0 if b < 0.0 else b)
    a, b = abs(qx) - hx, abs(qy) - hy
    e = hypot(0.0 if a < 0.0 else a, 0.0 if b < 0.0 else b)
    if e < d:
        d = e
    den = ex * ex + ey * ey
    # The four corners, in this order, each _point_segment(cx, cy, p, q) (a typed call: no tuple of corners
    # to box and iterate, compiled).
    e = _corner_segment(hx, hy, px, py, ex, ey, den)
    if e < d:
        d = e
    e = _corner_segment(hx, -hy, px, py, ex, ey, den)
    if e < d:
        d = e
    e = _corner_segment(-hx, hy, px, py, ex, ey, den)
    if e < d:
        d = e
    e = _corner_segment(-hx, -hy, px, py, ex, ey, den)
    if e < d:
        d = e
    return d


def _corner_segment(cx: float, cy: float, px: float, py: float, ex: float, ey: float, den: float) -> float:
    """Distance from the point (cx, cy) to the segment from p along e (den = |e|^2): _point_segment's steps."""
    u = ((cx - px) * ex + (cy - py) * ey) / den if den > 0 else 0.0
    u = 0.0 if u < 0.0 else 1.0 if u > 1.0 else u
    return math.hypot(px + u * ex - cx, py + u * ey - cy)


def reference_distance(segments, circles, max_range: float, x: float, y: float, angle: float) -> float:
    """One ray in plain Python, written independently of :class:`RayCaster`, to check it against.

    ``segments`` as (x0, y0, x1, y1) and ``circles`` as (x, y, r) rows;
    the distance to the first hit in metres, ``inf`` beyond ``max_range``.
    """
    dx, dy = math.cos(angle), math.sin(angle)
    best = math.inf
    for ax, ay, bx, by in segments:
        ex, ey = bx - ax, by - ay
        den = dx * ey - dy * ex
        if den == 0:
            continue
        t = ((ax - x) * ey - (ay - y) * ex) / den
        u = ((ax - x) * dy - (ay - y) * dx) / den
        if t >= 0 and 0 <= u <= 1:
            best = min(best, t)
    for cx, cy, r in circles:
        # |p + t d - c| = r
        fx, fy = x - cx, y - cy
        b = fx * dx + fy * dy
        disc = b * b - (fx * fx + fy * fy - r * r)
        if disc >= 0:
            t = -b - math.sqrt(disc)
            if t >= 0:
                best = min(best, t)
    return best if best <= max_range else math.inf
