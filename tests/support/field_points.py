"""Scan points of plant lines, for the field mission's leaf tests: segments sampled, seen from a pose."""

from __future__ import annotations

import math

import numpy as np


def segment_points(segments: list[tuple[float, float, float, float]], x: float, y: float, heading_deg: float,
                   step: float = 0.03, reach: float = 3.0, noise: float = 0.0, seed: int = 0) -> np.ndarray:
    """Points every ``step`` m along field-frame ``segments`` (x0, y0, x1, y1) within ``reach`` of the
    robot at (x, y, heading), in the robot frame ((2, n), m). No occlusion."""
    rng = np.random.default_rng(seed)
    pts = []
    for x0, y0, x1, y1 in segments:
        n = max(2, int(math.hypot(x1 - x0, y1 - y0) / step) + 1)
        t = np.linspace(0.0, 1.0, n)
        pts.append(np.vstack((x0 + t * (x1 - x0), y0 + t * (y1 - y0))))
    p = np.hstack(pts) - np.array([[x], [y]])
    p = p[:, np.hypot(p[0], p[1]) <= reach]
    h = math.radians(heading_deg)
    c, s = math.cos(h), math.sin(h)
    robot = np.vstack((c * p[0] + s * p[1], -s * p[0] + c * p[1]))
    if noise:
        robot = robot + rng.normal(0.0, noise, robot.shape)
    return robot


def field_lines(beds: int = 7, bed_width: float = 0.8, aisle: float = 0.9, length: float = 10.0,
                gaps: dict[int, list[tuple[float, float]]] | None = None) -> list[tuple[float, float, float, float]]:
    """The plant lines of a field laid out as sim/field.py does: aisle k centred on y = -k * pitch.

    Line i counts from the top (0: bed 0's lower line, the top of aisle 0); ``gaps`` maps a line index
    to (from, to) spans of x with no plants."""
    pitch = aisle + bed_width
    lines = []
    tops = [aisle / 2 - k * pitch for k in range(beds - 1)]  # the upper line of each aisle
    bottoms = [-aisle / 2 - k * pitch for k in range(beds - 1)]
    all_y = sorted([tops[0] + bed_width] + tops + bottoms + [bottoms[-1] - bed_width], reverse=True)
    for i, ly in enumerate(all_y):
        spans = [(0.0, length)]
        for a, b in (gaps or {}).get(i, []):
            spans = [s for s0, s1 in spans for s in ((s0, min(s1, a)), (max(s0, b), s1)) if s[1] - s[0] > 1e-9]
        lines += [(s0, ly, s1, ly) for s0, s1 in spans]
    return lines


def seen_in_headland(s: np.ndarray, c: np.ndarray, s0: float, c0: float, psi: float) -> np.ndarray:
    """Headland-frame points (``s``, ``c``, m) as the robot at (``s0``, ``c0``, heading ``psi``) sees them,
    robot frame ((2, n): x ahead, y left): the inverse of ``estimation/headland.py``'s ``to_frame``."""
    ds, dc = np.asarray(s) - s0, np.asarray(c) - c0
    cp, sp = math.cos(psi), math.sin(psi)
    return np.vstack((cp * ds + sp * dc, -sp * ds + cp * dc))
