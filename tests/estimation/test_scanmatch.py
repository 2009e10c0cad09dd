"""Laying one scan on another: the motion between two places the robot scanned from, and no match when none fits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.estimation.scanmatch import match_scans, subsample
from tests.support.field_points import field_lines, segment_points

LINES = field_lines(length=10.0)


@pytest.mark.parametrize("step", [0.03, 0.3])  # plant lines, and single plants 0.3 m apart
def test_the_motion_between_two_scans_of_the_bed_ends_is_recovered(step: float) -> None:
    ref = segment_points(LINES, 10.5, 0.0, 0.0, step=step, reach=4.0, noise=0.005, seed=1)
    # 0.12 m down the slope (-y), 0.04 m back towards the beds, turned 35 deg: the guess knows only the turn
    scan = segment_points(LINES, 10.46, -0.12, 35.0, step=step, reach=4.0, noise=0.005, seed=2)
    match = match_scans(ref, scan, (0.0, 0.0, math.radians(33.0)))
    assert match is not None
    assert match.dx == pytest.approx(-0.04, abs=0.02) and match.dy == pytest.approx(-0.12, abs=0.02)
    assert math.degrees(match.dtheta) == pytest.approx(35.0, abs=0.5)
    assert match.share > 0.5 and match.rms < 0.03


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
