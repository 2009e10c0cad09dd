"""Laying one scan on another: the motion between two places the robot scanned from, and no match when none fits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.estimation.scanmatch import match_scans, reference, subsample
from tests.support.field_points import field_lines, segment_points

LINES = field_lines(length=10.0)


@pytest.mark.parametrize("step", [0.15, 0.3])  # single plants 0.15 m and 0.3 m apart
def test_the_motion_between_two_scans_of_single_plants_is_recovered(step: float) -> None:
    ref = segment_points(LINES, 10.5, 0.0, 0.0, step=step, reach=4.0, noise=0.005, seed=1)
    # 0.12 m down the slope (-y), 0.04 m back towards the beds, turned 35 deg: the guess knows only the turn
    scan = segment_points(LINES, 10.46, -0.12, 35.0, step=step, reach=4.0, noise=0.005, seed=2)
    match = match_scans(ref, scan, (0.0, 0.0, math.radians(33.0)))
    assert match is not None
    assert match.dx == pytest.approx(-0.04, abs=0.01) and match.dy == pytest.approx(-0.12, abs=0.01)
    assert math.degrees(match.dtheta) == pytest.approx(35.0, abs=0.5)
    assert match.share > 0.5 and match.rms < 0.02 and match.observed > 0.2


def test_along_continuous_lines_only_their_ends_tell_and_the_guess_stands_where_nothing_does() -> None:
    # continuous plant lines: where a ray hits along a line says nothing of the robot's motion
    ref = reference(segment_points(LINES, 10.5, 0.0, 0.0, step=0.03, reach=4.0, noise=0.005, seed=1))
    lined = (ref.normals ** 2).sum(axis=0) > 0.5
    assert lined.mean() > 0.8 and np.abs(ref.normals[1, lined]).min() > 0.9  # across the lines (y)
    assert ref.points[0, ~lined].max() > -0.6  # the unlined: the bed ends, half a metre behind
    scan = segment_points(LINES, 10.5, -0.1, -45.0, step=0.03, reach=4.0, noise=0.005, seed=2)
    match = match_scans(ref, scan, (0.0, 0.0, math.radians(-45.0)))
    assert match is not None and match.dy == pytest.approx(-0.1, abs=0.015)
    assert abs(match.dx) < 0.02 and match.observed < 0.2  # along the lines: only the ends tell, weakly
    # no line ends in sight (the robot between long lines): along them the guess stands, whatever it is
    mid = reference(segment_points(LINES, 5.0, 0.0, 0.0, step=0.03, reach=3.0, noise=0.005, seed=1))
    scan = segment_points(LINES, 5.0, 0.0, 10.0, step=0.03, reach=3.0, noise=0.005, seed=2)
    for along in (0.0, 0.07):
        match = match_scans(mid, scan, (along, 0.0, math.radians(10.0)))
        assert match is not None and match.dx == pytest.approx(along, abs=0.01) and match.observed < 0.05


def test_a_scan_of_somewhere_else_is_no_match() -> None:
    ref = segment_points(LINES, 10.5, 0.0, 0.0, reach=4.0)
    rng = np.random.default_rng(0)
    elsewhere = rng.uniform(-4.0, 4.0, (2, 200))  # clutter nowhere near the reference's lines
    assert match_scans(ref, elsewhere, (0.0, 0.0, 0.0)) is None
    assert match_scans(ref, ref[:, :5], (0.0, 0.0, 0.0)) is None  # too few points to tell


def test_subsample_keeps_the_scan_s_ends_and_at_most_the_count() -> None:
    pts = np.vstack((np.arange(1000.0), np.zeros(1000)))
    few = subsample(pts, 300)
    assert few.shape == (2, 300) and few[0, 0] == 0.0 and few[0, -1] == 999.0
    assert subsample(pts[:, :50], 300).shape == (2, 50)
