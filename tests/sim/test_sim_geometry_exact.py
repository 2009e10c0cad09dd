"""RayCaster and Footprint give, bit for bit, what the plain formulas they implement give.

A simulated run must not change when the caster is made faster: ``oracle``
is the formula written plainly, one numpy expression per quantity (each
product and difference in the order the caster uses), and every distance
must be the same float, not merely close. The random rays include the awkward ones: rays
exactly parallel to the plant lines (heading 0, angle 0), origins on a
line, inside a plant, at the range limit, and a ray batch from one origin.
Footprint's clearance (and what is nearest) must equal a brute force over
every object, poses in contact included.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.sim.field import FIELDS_DIR, load_field
from rowpilot.sim.geometry import Footprint, RayCaster


def oracle(segs: np.ndarray, circ: np.ndarray, max_range: float, ox, oy, angle) -> np.ndarray:
    """The distances as the plain formula gives them (inf: nothing within max_range)."""
    ox, oy, angle = (np.asarray(v, dtype=float).reshape(-1, 1) for v in (ox, oy, angle))
    dx, dy = np.cos(angle), np.sin(angle)
    k = max(len(ox), len(angle))
    ox, oy = np.broadcast_to(ox, (k, 1)), np.broadcast_to(oy, (k, 1))  # one origin for many angles
    best = np.full(k, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        if len(segs):
            ax, ay = segs[:, 0][None, :], segs[:, 1][None, :]
            ex, ey = (segs[:, 2] - segs[:, 0])[None, :], (segs[:, 3] - segs[:, 1])[None, :]
            axe = ax * ey - ay * ex
            den = dx * ey - dy * ex
            t = axe - (ox * ey - oy * ex)
            u = (ax * dy - ay * dx) - (ox * dy - oy * dx)
            parallel = den == 0.0
            den = np.where(parallel, 1.0, den)
            t, u = t / den, u / den
            t[parallel | (t < 0.0) | (u < 0.0) | (u > 1.0)] = np.inf
            best = np.minimum(best, t.min(axis=1))
        if len(circ):
            fx, fy = circ[:, 0][None, :] - ox, circ[:, 1][None, :] - oy
            b = fx * dx + fy * dy
            c = fx * fx + fy * fy - (circ[:, 2] ** 2)[None, :]
            disc = b * b - c
            miss = disc < 0.0
            disc[miss] = 0.0
            t = b - np.sqrt(disc)
            inside = c < 0.0
            t[inside] = 0.0
            miss = (miss | (t < 0.0)) & ~inside
            t[miss] = np.inf
            best = np.minimum(best, t.min(axis=1))
    best[best > max_range] = np.inf
    return best


def same_floats(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal as floats, inf where inf (a zero's sign does not reach a measurement: noise is added to it)."""
    return a.shape == b.shape and bool(np.all((a == b) | (np.isinf(a) & np.isinf(b))))


def batches(field, rng: np.random.Generator, n: int):
    xmin, ymin, xmax, ymax = field.bounds
    lines = field.segments
    for i in range(n):
        k = int(rng.integers(1, 14))
        x0, y0 = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
        h0 = float(rng.uniform(-math.pi, math.pi))
        if i % 7 == 0:
            h0 = 0.0  # the start heading: angle 0 runs exactly parallel to the plant lines
        if i % 11 == 0 and len(lines):
            x0, y0 = float(lines[i % len(lines), 0]) + 0.5, float(lines[i % len(lines), 1])  # on a line
        if i % 13 == 0 and len(field.circles):
            cx, cy, r = field.circles[i % len(field.circles)]
            x0, y0 = cx + 0.5 * r, cy  # inside a plant
        step = rng.uniform(0, 0.004)
        ox = x0 + step * np.arange(k)
        oy = y0 + 0.3 * step * np.arange(k)
        angle = h0 + np.radians(np.arange(int(rng.integers(0, 360)), 400)[:k] % 360)
        if i % 5 == 0:
            yield np.array([x0]), np.array([y0]), angle  # one origin, many angles
        else:
            yield ox, oy, angle


@pytest.mark.parametrize("name", ["default.yaml", "plants.yaml", "variants/home_crate_headland.yaml"])
def test_caster_is_bit_identical_to_the_plain_formula(name: str) -> None:
    field = load_field(FIELDS_DIR / name)
    rng = np.random.default_rng(11)
    caster = RayCaster(field.segments, field.circles, field.lidar.range)
    checked = 0
    for ox, oy, angle in batches(field, rng, 1500):
        caster.follow(float(ox[0]), float(oy[0]))
        # The oracle sees the same culled objects the caster does.
        segs, circ = caster.culled()
        want = oracle(segs, circ, field.lidar.range, ox, oy, angle)
        got = caster.cast(ox, oy, angle)
        assert same_floats(got, want), (ox, oy, angle, got, want)
        checked += len(got)
    assert checked > 5000


def test_parallel_rays_and_the_range_limit() -> None:
    segs = np.array([[0.0, 0.45, 10.0, 0.45], [3.0, -1.0, 3.0, 1.0], [0.0, 0.0, 5.0, 0.0]])
    circ = np.array([[1.0, -0.5, 0.2]])
    caster = RayCaster(segs, circ, 3.0)
    angle = np.radians(np.array([0.0, 90.0, 180.0, 270.0, 45.0, -21.8]))
    for x, y in ((0.0, 0.0), (2.5, 0.0), (0.0, 0.45), (1.1, -0.5), (0.0, 0.2)):
        got = caster.cast(np.array([x]), np.array([y]), angle)
        assert same_floats(got, oracle(segs, circ, 3.0, [x], [y], angle))
    # exactly at the range: a wall 3 m ahead is seen, one just beyond is not
    far = RayCaster(np.array([[3.0, -1.0, 3.0, 1.0]]), np.zeros((0, 3)), 3.0)
    assert far.cast(np.array([0.0]), np.array([0.0]), np.array([0.0]))[0] == 3.0
    assert math.isinf(far.cast(np.array([-1e-9]), np.array([0.0]), np.array([0.0]))[0])


def plain_clearance(field, x: float, y: float, heading: float) -> tuple[float, str | None]:
    """Footprint.clearance by brute force: every object, the box-to-segment distance written plainly."""

    def point_segment(px, py, ax, ay, bx, by):
        ex, ey = bx - ax, by - ay
        den = ex * ex + ey * ey
        u = ((px - ax) * ex + (py - ay) * ey) / den if den > 0 else 0.0
        u = min(max(u, 0.0), 1.0) if u == u else u
        return math.hypot(ax + u * ex - px, ay + u * ey - py)

    def box_segment(hx, hy, px, py, qx, qy):
        ex, ey = qx - px, qy - py
        if (min(px, qx) <= hx and max(px, qx) >= -hx and min(py, qy) <= hy and max(py, qy) >= -hy
                and abs(px * ey - py * ex) <= hx * abs(ey) + hy * abs(ex)):
            return 0.0
        d = min(math.hypot(max(abs(px) - hx, 0.0), max(abs(py) - hy, 0.0)),
                math.hypot(max(abs(qx) - hx, 0.0), max(abs(qy) - hy, 0.0)))
        for cx, cy in ((hx, hy), (hx, -hy), (-hx, hy), (-hx, -hy)):
            d = min(d, point_segment(cx, cy, px, py, qx, qy))
        return d

    hx, hy = field.robot.length / 2, field.robot.width / 2
    ch, sh = math.cos(heading), math.sin(heading)
    best, what = math.inf, None
    for (ax, ay, bx, by), kind in zip(field.segments.tolist(), field.segment_kinds):
        ax, ay, bx, by = ax - x, ay - y, bx - x, by - y
        e = box_segment(hx, hy, ax * ch + ay * sh, -ax * sh + ay * ch, bx * ch + by * sh, -bx * sh + by * ch)
        if e < best:
            best, what = e, kind
    for (cx, cy, r), kind in zip(field.circles.tolist(), field.circle_kinds):
        cx, cy = cx - x, cy - y
        e = math.hypot(max(abs(cx * ch + cy * sh) - hx, 0.0), max(abs(-cx * sh + cy * ch) - hy, 0.0)) - r
        if e < best:
            best, what = e, kind
    return max(best, 0.0), what


@pytest.mark.parametrize("name", ["default.yaml", "plants.yaml", "variants/home_crate_headland.yaml"])
def test_footprint_clearance_is_the_brute_force_one(name: str) -> None:
    field = load_field(FIELDS_DIR / name)
    footprint = Footprint(field)
    rng = np.random.default_rng(5)
    xmin, ymin, xmax, ymax = field.bounds
    contacts = 0
    for i in range(2000):
        if i % 4 == 0:  # along an aisle, near a plant line: the poses the metrics ask about
            x, y = rng.uniform(-0.5, field.bed_length + 0.5), -field.pitch * int(rng.integers(0, field.bed_count - 1))
            y += rng.uniform(-0.3, 0.3)
        else:
            x, y = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
        heading = 0.0 if i % 9 == 0 else float(rng.uniform(-math.pi, math.pi))
        got = footprint.clearance(x, y, heading)
        assert got == plain_clearance(field, x, y, heading), (x, y, heading)
        contacts += got[0] == 0.0
    assert contacts > 50
