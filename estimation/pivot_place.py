"""Where along the lane to pivot into the next aisle: the place nearest the lane whose whole sweep is clear.

The headland turn drives its lane to the next aisle's middle and pivots
there to face into it. A crate just beyond the aisle's mouth can hold that
pivot though there is room a few centimetres nearer the bed ends: the
footprint's corners sweep into the aisle's mouth between the beds, not into
them, and the crate's side keeps clear (real fields 22, 25 and 39 stood
held 1 to 4 cm from a crate until the call for help). So, from the scan,
the place across the lane (``s``, m out of the bed ends) at the next
aisle's middle where the pivot from facing along the lane to facing into
the aisle touches nothing, the footprint grown by ObstacleStop's margin,
and where driving up to it along the lane touches nothing either, nor
comes within ObstacleStop's stopping gap of anything ahead. Plain
Python on the headland frame (``estimation/headland.py``); the leaf
``PassObstacle`` (behaviours/turning.py) drives the lane to it.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from rowpilot.estimation.footprint import pivot_distance
from rowpilot.estimation.headland import HeadlandPose, to_frame
from rowpilot.estimation.masks import any_set

__all__ = ["pivot_place", "place_clear"]


def place_clear(s: np.ndarray, c: np.ndarray, place: float, target: float, side: int, front: float,
                half_width: float, margin: float, stop_gap: float = 0.3, approach: float = 0.5,
                slack: float = 0.1) -> bool:
    """Whether a pivot at (``place``, ``target``) from facing along the lane (towards ``side``) to facing
    into the aisle touches none of the points (``s``, ``c``: the headland frame, m), and the robot can
    drive there: the footprint on the last ``approach`` m of the lane up to it touches none, nor does
    it ``stop_gap`` m on (ObstacleStop stops a drive that near a touch: the robot would stand short of
    the place, facing a ragged bed end). ``slack`` rad is added to the quarter turn (the robot arrives a
    few degrees off the lane's heading)."""
    # Each point in the frame of the robot standing there, facing along the lane: x ahead, y left.
    x = side * (c - target)
    y = -side * (s - place)
    if any_set((np.abs(y) <= half_width + margin) & (x >= -(front + approach)) & (x <= front + stop_gap)):
        return False  # in the way there, on the last stretch of the lane, or too near ahead to drive there
    return math.isinf(pivot_distance(np.vstack((x, y)), side, front, half_width, margin, math.pi / 2 + slack))


def pivot_place(pose: HeadlandPose, side: int, target: float, points: np.ndarray | None, lane: float,
                current: float | None, front: float, half_width: float, margin: float, stop_gap: float = 0.3,
                span: float = 0.15, step: float = 0.01, min_place: float = 0.3) -> float | None:
    """The place (m from the bed ends) to pivot into the next aisle at: ``current`` while it stays clear, else
    the clear place nearest ``lane`` within ``span`` (no nearer the bed ends than ``min_place``), one with a
    clear place ``step`` either side of it (the lane is reached a centimetre or two off); ``lane`` itself when
    its place is clear or nothing of the scan is within the sweep's reach, and None when no place is clear
    (the lane stays: ObstacleStop holds the pivot, the recovery calls)."""
    if points is None or points.size == 0:
        return lane
    s, c = to_frame(pose, points)
    reach = math.hypot(front + margin, half_width + margin) + span + step
    near = (np.abs(c - target) <= reach + 0.5 + stop_gap) & (np.abs(s - lane) <= reach)
    if not any_set(near):
        return lane
    s, c = s[near], c[near]

    def clear(p: float) -> bool:
        return place_clear(s, c, p, target, side, front, half_width, margin, stop_gap)

    if current is not None and clear(current):
        return current

    @functools.cache
    def clear_at(k: int) -> bool:  # (each place is asked up to three times: itself and as a neighbour)
        return clear(lane + k * step)

    if clear_at(0):
        return lane
    n = int(round(span / step))
    for k in sorted(range(-n, n + 1), key=lambda k: (abs(k), -k)):  # nearest first; outwards first on a tie
        p = lane + k * step
        if k == 0 or p < min_place:
            continue
        if clear_at(k) and clear_at(k - 1) and clear_at(k + 1):
            return p
    return None
