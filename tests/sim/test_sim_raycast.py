"""Ray casts against known geometry, exact to the millimetre, and against an independent reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.sim.field import DEFAULT_FIELD, FIELDS_DIR, load_field
from rowpilot.sim.geometry import Footprint, RayCaster, reference_distance


def mm(caster: RayCaster, x: float, y: float, degrees: float) -> float:
    d = caster.cast(np.array([x]), np.array([y]), np.array([math.radians(degrees)]))[0]
    return d if math.isinf(d) else round(d * 1000)


def test_a_wall_ahead() -> None:
    wall = RayCaster(np.array([[1.0, -5.0, 1.0, 5.0]]), np.zeros((0, 3)), max_range=3.0)
    assert mm(wall, 0, 0, 0) == 1000
    assert mm(wall, 0, 0, 30) == 1155  # 1000 / cos 30 = 1154.70
    assert mm(wall, 0, 0, -60) == 2000
    assert mm(wall, 0.25, 0.1, 0) == 750
    assert mm(wall, 0, 0, 180) == math.inf  # behind
    assert mm(wall, 0, 0, 90) == math.inf  # parallel
    assert mm(wall, 0, 0, 71) == math.inf  # 1000 / cos 71 = 3071.6: beyond 3 m
    assert mm(wall, 0, 0, 70) == 2924


def test_segment_ends_are_exact() -> None:
    seg = RayCaster(np.array([[1.0, 0.0, 1.0, 1.0]]), np.zeros((0, 3)), max_range=3.0)
    assert mm(seg, 0, 0, 45) == 1414  # the corner (1, 1): sqrt 2
    assert mm(seg, 0, 0, 45.5) == math.inf  # just past it
    assert mm(seg, 0, 0, 0) == 1000  # the other end, (1, 0)
    assert mm(seg, 0, 0, -0.5) == math.inf


def test_circles() -> None:
    post = RayCaster(np.zeros((0, 4)), np.array([[2.0, 0.0, 0.5]]), max_range=3.0)
    assert mm(post, 0, 0, 0) == 1500
    # tangent at asin(0.5 / 2) = 14.4775 deg: inside hits, outside misses
    assert mm(post, 0, 0, 14.4) != math.inf and mm(post, 0, 0, 14.6) == math.inf
    # at 10 deg: t = 2 cos10 - sqrt(0.25 - 4 sin^2 10) = 1.96962 - 0.41248
    assert mm(post, 0, 0, 10) == round((2 * math.cos(math.radians(10)) - math.sqrt(0.25 - 4 * math.sin(math.radians(10)) ** 2)) * 1000)
    assert mm(post, 2.0, 0.1, 0) == 0  # inside the circle: distance 0 (the sensor reports no return)


def test_nearest_of_several() -> None:
    c = RayCaster(np.array([[3.0, -1, 3.0, 1], [1.5, -1, 1.5, 1]]), np.array([[1.0, 0.0, 0.2], [0.5, 2.0, 0.1]]), 3.0)
    assert mm(c, 0, 0, 0) == 800  # the circle before both walls
    # at 20 deg the ray passes the circle (1 sin 20 = 0.342 > 0.2) and meets the nearer wall
    assert mm(c, 0, 0, 20) == round(1.5 / math.cos(math.radians(20)) * 1000)
    assert mm(c, 0, 0, 180) == math.inf


@pytest.mark.parametrize("name", ["default.yaml", "plants.yaml"])
def test_vectorised_matches_the_reference_to_the_millimetre(name: str) -> None:
    field = load_field(FIELDS_DIR / name)
    caster = RayCaster(field.segments, field.circles, field.lidar.range)
    rng = np.random.default_rng(7)
    segs, circ = field.segments.tolist(), field.circles.tolist()
    for _ in range(40):
        # a pose in an aisle or a headland, a whole scan from it
        x = float(rng.uniform(-1.5, 11.5))
        y = -float(rng.integers(0, field.bed_count - 1)) * field.pitch + float(rng.uniform(-0.3, 0.3))
        h = float(rng.uniform(-math.pi, math.pi))
        angles = h + np.radians(np.arange(360))
        caster.follow(x, y)
        got = caster.cast(np.full(360, x), np.full(360, y), angles)
        want = np.array([reference_distance(segs, circ, field.lidar.range, x, y, a) for a in angles.tolist()])
        assert np.array_equal(np.isinf(got), np.isinf(want))
        finite = np.isfinite(want)
        assert np.abs(got[finite] - want[finite]).max(initial=0) < 1e-9
        assert np.array_equal(np.rint(got[finite] * 1000), np.rint(want[finite] * 1000))


def test_rays_from_different_origins_in_one_call() -> None:
    field = load_field(DEFAULT_FIELD)
    caster = RayCaster(field.segments, field.circles, field.lidar.range)
    caster.follow(2.0, 0.0)
    xs = np.array([2.0, 2.1, 2.2])
    got = caster.cast(xs, np.array([0.0, 0.1, -0.1]), np.radians([90.0, 90.0, 270.0]))
    assert np.rint(got * 1000).tolist() == [450, 350, 350]


def test_the_default_field_is_tuned_like_the_original() -> None:
    # In the middle of an aisle the original's fuzzy goals are what the feelers read:
    # side 450, side-front 784 (= 450 / sin 35), side-back 587 (= 450 / sin 130).
    field = load_field(DEFAULT_FIELD)
    caster = RayCaster(field.segments, field.circles, field.lidar.range)
    caster.follow(5.0, -field.pitch)
    got = caster.cast(np.array([5.0]), np.array([-field.pitch]), np.radians([90.0, 35.0, 130.0, 270.0, 325.0, 230.0]))
    assert np.rint(got * 1000).tolist() == [450, 785, 587, 450, 785, 587]
    assert field.aisle_width / 2 == 0.45 and field.bed_length == 10.0 and field.headland == 2.0
    assert len(field.aisles) >= 6


def test_footprint_clearance() -> None:
    field = load_field(DEFAULT_FIELD)
    fp = Footprint(field)
    # centred in aisle 0, along it: 0.45 - 0.25 to either plant line
    assert fp.clearance(5.0, 0.0, 0.0)[0] == pytest.approx(0.20)
    assert fp.clearance(5.0, 0.15, 0.0) == (pytest.approx(0.05), "plant line (bed 0 lower)")
    # turned across the aisle: 0.45 less half the 0.60 m length
    assert fp.clearance(5.0, 0.0, math.pi / 2)[0] == pytest.approx(0.15)
    # at 45 deg the corner reaches 0.25 cos45 + 0.30 sin45 = 0.389 of 0.45
    assert fp.clearance(5.0, 0.0, math.pi / 4)[0] == pytest.approx(0.45 - 0.55 / math.sqrt(2))
    # touching and overlapping are 0
    assert fp.clearance(5.0, 0.20, 0.0)[0] == 0.0
    assert fp.clearance(5.0, 0.45, 0.0)[0] == 0.0
    # beyond the bed end the nearest thing is a plant line's end point
    assert fp.clearance(10.8, 0.0, 0.0)[0] == pytest.approx(math.hypot(0.5, 0.45 - 0.25))
