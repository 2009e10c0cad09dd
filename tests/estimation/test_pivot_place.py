"""Where to pivot into the next aisle: the place nearest the lane whose sweep is clear (estimation/pivot_place.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.estimation.headland import HeadlandPose
from rowpilot.estimation.pivot_place import pivot_place, place_clear
from tests.support.field_points import seen_in_headland

FRONT, HALF_WIDTH, MARGIN = 0.3, 0.25, 0.04  # the original tank's footprint, ObstacleStop's margin
TARGET, SIDE = 1.0, 1  # the next aisle's middle 1 m on along the lane, to the left (+c)


def field(crate_s: float | None, crate_c: tuple[float, float] = (TARGET - 0.35, TARGET + 0.02)) -> np.ndarray:
    """(s, c) points of the headland frame: the bed ends either side of the next aisle (0.9 m wide, beds
    0.6 m, plant lines on the beds' edges, ending at s = 0) and a crate's inner face at ``crate_s``."""
    pts = []
    for c in (TARGET - 1.05, TARGET - 0.45, TARGET + 0.45, TARGET + 1.05):
        pts += [(s, c) for s in np.arange(-1.5, 0.001, 0.05)]
    for c in np.arange(TARGET - 1.05, TARGET - 0.44, 0.05):  # the beds' end faces
        pts += [(0.0, c), (0.0, c + 1.5)]
    if crate_s is not None:
        pts += [(crate_s, c) for c in np.arange(crate_c[0], crate_c[1] + 1e-9, 0.02)]
    return np.array(pts).T


def robot_frame(pose: HeadlandPose, sc: np.ndarray) -> np.ndarray:
    """The headland frame's points as the robot at ``pose`` sees them (x ahead, y left)."""
    return seen_in_headland(sc[0], sc[1], *pose)


def sweep_touches(sc: np.ndarray, place: float) -> bool:
    """Brute force, independent of the module: the footprint grown by the margin, at (place, TARGET),
    turned from facing along the lane (+c) to facing into the aisle (-s) in 0.5 degree steps."""
    for psi in np.radians(np.arange(90.0, 180.01, 0.5)):
        ds, dc = sc[0] - place, sc[1] - TARGET
        u = math.cos(psi) * ds + math.sin(psi) * dc
        v = -math.sin(psi) * ds + math.cos(psi) * dc
        if np.any((np.abs(u) <= FRONT + MARGIN) & (np.abs(v) <= HALF_WIDTH + MARGIN)):
            return True
    return False


POSE = HeadlandPose(0.5, 0.0, math.pi / 2)  # on the lane, facing along it towards the next aisle


def place(sc: np.ndarray, lane: float = 0.5, current: float | None = None) -> float | None:
    return pivot_place(POSE, SIDE, TARGET, robot_frame(POSE, sc), lane, current, FRONT, HALF_WIDTH, MARGIN)


def test_a_clear_headland_pivots_on_the_lane() -> None:
    sc = field(None)
    assert not sweep_touches(sc, 0.5)
    assert place(sc) == 0.5


def test_a_crate_beyond_the_aisle_s_mouth_moves_the_pivot_nearer_the_bed_ends_where_it_has_room() -> None:
    sc = field(0.9)  # 0.4 m beyond the lane's middle: the pivot's corner sweeps 0.43 m
    assert sweep_touches(sc, 0.5)  # on the lane, the pivot would touch the crate
    p = place(sc)
    assert p is not None and 0.35 <= p < 0.5
    assert not sweep_touches(sc, p)  # the place chosen has room, by brute force
    assert not sweep_touches(sc, p - 0.01) and not sweep_touches(sc, p + 0.01)  # and a centimetre either side
    # The nearest such place to the lane: none between it and the lane has room a centimetre either side.
    nearer = np.arange(p + 0.01, 0.5 + 1e-9, 0.01)
    assert all(any(sweep_touches(sc, q + d) for d in (-0.01, 0.0, 0.01)) for q in nearer)


def test_no_place_is_given_where_the_crate_leaves_no_room_to_turn() -> None:
    sc = field(0.62)
    assert place(sc) is None
    assert all(sweep_touches(sc, p) for p in np.arange(0.3, 0.66, 0.01))


def test_a_place_is_kept_while_it_stays_clear() -> None:
    sc = field(0.9)
    p = place(sc)
    assert p is not None
    assert place(sc, current=p - 0.03) == pytest.approx(p - 0.03)  # still clear: kept (no flapping scan by scan)
    assert place(sc, current=0.52) == p  # the kept one touches: planned afresh


def test_a_place_the_robot_could_not_drive_to_is_refused() -> None:
    # A ragged bed end reaching out into the lane 0.2 m beyond the aisle's middle: the pivot itself would
    # be clear, but ObstacleStop stops a drive 0.3 m short of a touch, so the robot would stand short.
    sc = np.hstack((field(None), np.array([[0.3, 0.35, 0.4], [TARGET + 0.55] * 3])))
    assert not sweep_touches(sc, 0.5)
    assert place_clear(sc[0], sc[1], 0.5, TARGET, SIDE, FRONT, HALF_WIDTH, MARGIN, stop_gap=0.0)
    assert not place_clear(sc[0], sc[1], 0.5, TARGET, SIDE, FRONT, HALF_WIDTH, MARGIN, stop_gap=0.3)
    far = np.hstack((field(None), np.array([[0.5], [TARGET + 0.95]])))  # 0.65 m beyond the front: drivable
    assert place_clear(far[0], far[1], 0.5, TARGET, SIDE, FRONT, HALF_WIDTH, MARGIN, stop_gap=0.3)
    near = np.hstack((field(None), np.array([[0.5], [TARGET + 0.55]])))  # 0.25 m beyond the front: not
    assert not place_clear(near[0], near[1], 0.5, TARGET, SIDE, FRONT, HALF_WIDTH, MARGIN, stop_gap=0.3)
