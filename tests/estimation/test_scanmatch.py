"""Laying one scan on another: the motion between two places the robot scanned from, and no match when none fits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pathlib import Path

from rowpilot.estimation import scanmatch
from rowpilot.estimation.scanmatch import (MATCH_REFERENCE, MAX_POINTS, Match, Matching, Reference, match_scans,
                                           reference, reference_steps, subsample)
from tests.support.field_points import field_lines, segment_points

LINES = field_lines(length=10.0)
#: 20 of the scans PivotTo matched in the 2D world (default field and nav_single_plants, seed 0): the 5 that
#: took the most iterations on each and 5 spread through each run (reference points, scan, guess; float32).
RECORDED = Path(__file__).resolve().parents[1] / "data" / "scanmatch" / "pivot_scans.npz"


def _full_form(ref: Reference, points: np.ndarray, guess: tuple[float, float, float], gate: float = 0.2,
               iterations: int = 20, prior: float = 0.005) -> Match | None:
    """The unbounded formulation (main before the bound): every point against every reference point, one
    Jacobian row a lined pair and two a lone point's, numpy's solve and eigh; what the bounded form must give."""
    pts, rp, rn = points, ref.points, ref.normals
    g = np.array(guess, dtype=float)
    x, keep, res, observed, weak = g.copy(), np.zeros(0, dtype=bool), np.zeros(0), 0.0, (1.0, 0.0)
    for _ in range(iterations):
        c, s = math.cos(x[2]), math.sin(x[2])
        turned = np.vstack((c * pts[0] - s * pts[1], s * pts[0] + c * pts[1]))
        moved = turned + x[:2, None]
        d2 = ((moved[:, :, None] - rp[:, None, :]) ** 2).sum(axis=0)
        nearest = d2.argmin(axis=1)
        dist = np.sqrt(d2[np.arange(len(nearest)), nearest])
        keep = (dist < gate) & (dist <= 3.0 * max(float(np.median(dist)), 0.01))
        if keep.sum() < 10:
            return None
        p, q, n, arm = moved[:, keep], rp[:, nearest[keep]], rn[:, nearest[keep]], turned[:, keep]
        lined = (n ** 2).sum(axis=0) > 0.5
        lone = ~lined
        rows = [(n[0, lined], n[1, lined], arm[:, lined], (p - q)[:, lined]),
                (np.ones(lone.sum()), np.zeros(lone.sum()), arm[:, lone], (p - q)[:, lone]),
                (np.zeros(lone.sum()), np.ones(lone.sum()), arm[:, lone], (p - q)[:, lone])]
        nx, ny = np.concatenate([r[0] for r in rows]), np.concatenate([r[1] for r in rows])
        ax, ay = np.concatenate([r[2][0] for r in rows]), np.concatenate([r[2][1] for r in rows])
        ex, ey = np.concatenate([r[3][0] for r in rows]), np.concatenate([r[3][1] for r in rows])
        res = nx * ex + ny * ey
        jac = np.vstack((nx, ny, -nx * ay + ny * ax)).T
        info = jac.T @ jac
        w = prior * len(res)
        step = np.linalg.solve(info + np.diag([w, w, 0.0]), -(jac.T @ res) - np.array([w * (x[0] - g[0]), w * (x[1] - g[1]), 0.0]))
        x = x + step
        tt = info[:2, :2] - np.outer(info[:2, 2], info[2, :2]) / max(info[2, 2], 1e-12)
        values, vectors = np.linalg.eigh(tt)
        observed, weak = float(min(1.0, values[0] / (0.5 * len(res)))), (float(vectors[0, 0]), float(vectors[1, 0]))
        if math.hypot(step[0], step[1]) < 1e-4 and abs(step[2]) < 1e-5:
            break
    pairs = int(keep.sum())
    if pairs < 10 or pairs / pts.shape[1] < 1.0 / 3.0:
        return None
    return Match(float(x[0]), float(x[1]), float(x[2]), pairs, pairs / pts.shape[1], float(np.sqrt(np.mean(res ** 2))),
                 observed, weak)


def _recorded() -> list[tuple[np.ndarray, np.ndarray, tuple[float, float, float]]]:
    data = np.load(RECORDED)
    count = sum(1 for k in data.files if k.startswith("scan_"))
    assert count == 20
    return [(data[f"reference_{k}"].astype(float), data[f"scan_{k}"].astype(float), tuple(data[f"guess_{k}"]))
            for k in range(count)]


def _same(a: Match | None, b: Match | None, along: bool = True, tol: float = 1e-9) -> None:
    assert (a is None) == (b is None)
    if a is None or b is None:
        return
    if along:
        assert a.dx == pytest.approx(b.dx, abs=tol)
    assert a.dy == pytest.approx(b.dy, abs=tol) and a.dtheta == pytest.approx(b.dtheta, abs=tol)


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


def test_on_the_pivots_recorded_scans_the_bounded_match_gives_the_full_form_s_answer() -> None:
    for ref_points, scan, guess in _recorded():
        ref = reference(ref_points)
        bounded, full = match_scans(ref, scan, guess), _full_form(ref, scan, guess)
        assert bounded is not None and full is not None
        _same(bounded, full)
        assert bounded.pairs == full.pairs and bounded.rms == pytest.approx(full.rms, abs=1e-9)
        assert bounded.observed == pytest.approx(full.observed, abs=1e-9)
        assert abs(bounded.weak[0] * full.weak[1] - bounded.weak[1] * full.weak[0]) < 1e-6  # the same direction


def test_a_match_advanced_a_step_at_a_time_gives_the_same_answer_as_at_once() -> None:
    for ref_points, scan, guess in _recorded()[:10]:
        ref = reference(ref_points)
        whole = match_scans(ref, scan, guess)
        matching, steps = Matching(ref, scan, guess), 0
        while not matching.advance(1):
            steps += 1
        assert matching.result == whole  # bit for bit: a step depends on the scans and the guess alone
        assert steps < 20 and matching.iterations <= 20
        stepping = Matching(ref, scan, guess)
        stepped, calls = stepping.steps(), 0
        try:
            while True:
                calls += 1
                next(stepped)
        except StopIteration as end:
            assert end.value == whole and calls == stepping.iterations  # a step an iteration, none idle


def test_a_dense_scan_is_matched_on_a_bounded_share_of_its_points_with_the_full_answer() -> None:
    # a LIDAR far denser than the simulated one: 2-3 points a cm of plant line, 1,400-2,000 points a scan
    ref_points = segment_points(LINES, 10.5, 0.0, 0.0, step=0.01, reach=4.0, noise=0.005, seed=1)
    scan = segment_points(LINES, 10.46, -0.08, 30.0, step=0.01, reach=4.0, noise=0.005, seed=2)
    assert ref_points.shape[1] > 3 * MATCH_REFERENCE and scan.shape[1] > 3 * MAX_POINTS
    ref = reference(ref_points)
    matching = Matching(ref, scan, (0.0, 0.0, math.radians(28.0)))
    assert matching.pts.shape[1] == MAX_POINTS and matching.ref.shape[1] == MATCH_REFERENCE  # each step's bound
    matching.advance(20)
    full = _full_form(ref, scan, (0.0, 0.0, math.radians(28.0)))
    bounded = matching.result
    assert bounded is not None and full is not None
    # across the lines and the turn within 5 mm and 0.2 deg of the full form; along them neither sees much
    assert bounded.dy == pytest.approx(full.dy, abs=0.005) and bounded.dy == pytest.approx(-0.08, abs=0.01)
    assert math.degrees(bounded.dtheta - full.dtheta) == pytest.approx(0.0, abs=0.2)
    assert bounded.observed < 0.2 and full.observed < 0.2


def test_single_plants_on_a_dense_scan_are_matched_both_ways_like_the_full_form() -> None:
    # plants 0.3 m apart, each a 3 cm clump hit by some 24 rays: seen both ways, the bounded form on a
    # sixth of the scan's points within 5 mm of the full form (all of them) and within 1 cm of the truth
    def clump(x: float, y: float, h: float = 0.015) -> list[tuple[float, float, float, float]]:
        return [(x - h, y - h, x + h, y - h), (x + h, y - h, x + h, y + h), (x + h, y + h, x - h, y + h),
                (x - h, y + h, x - h, y - h)]
    plants = [side for x0, y, _, _ in LINES for x in np.arange(x0 + 0.05, 10.0, 0.3) for side in clump(x, y)]
    ref_points = segment_points(plants, 10.5, 0.0, 0.0, step=0.005, reach=4.0, noise=0.003, seed=1)
    scan = segment_points(plants, 10.45, -0.1, 25.0, step=0.005, reach=4.0, noise=0.003, seed=2)
    assert ref_points.shape[1] > 3 * MATCH_REFERENCE and scan.shape[1] > 3 * MAX_POINTS
    ref = reference(ref_points)
    guess = (0.0, 0.0, math.radians(23.0))
    bounded, full = match_scans(ref, scan, guess), _full_form(ref, scan, guess)
    assert bounded is not None and full is not None and bounded.observed > 0.2 and full.observed > 0.2
    _same(bounded, full, tol=0.005)
    assert bounded.dx == pytest.approx(-0.05, abs=0.01) and bounded.dy == pytest.approx(-0.1, abs=0.01)
    assert math.degrees(bounded.dtheta) == pytest.approx(25.0, abs=0.3)


def test_a_reference_built_in_steps_has_the_normals_of_one_built_whole(monkeypatch: pytest.MonkeyPatch) -> None:
    points = segment_points(LINES, 10.5, 0.0, 0.0, step=0.02, reach=4.0, noise=0.005, seed=1)
    steps = reference_steps(points)
    count = 0
    try:
        while True:
            next(steps)
            count += 1
    except StopIteration as end:
        stepped = end.value
    m = stepped.points.shape[1]
    # a step a block of rows; the last returns the reference rather than yield
    assert count + 1 == math.ceil(m / max(8, scanmatch.REFERENCE_DISTANCES // m)) and count > 1
    monkeypatch.setattr(scanmatch, "REFERENCE_DISTANCES", 10 ** 9)  # one step: every row at once
    whole = reference(points)
    np.testing.assert_array_equal(whole.points, stepped.points)
    np.testing.assert_allclose(np.abs(whole.normals), np.abs(stepped.normals), atol=1e-9)


def test_a_reference_with_points_seen_twice_still_finds_its_lines() -> None:
    # the same point twice (two rays on one spot, or a scan stitched from two turns): ties at the k-th nearest
    points = segment_points(LINES, 10.5, 0.0, 0.0, step=0.05, reach=3.0, noise=0.0, seed=1)
    ref = reference(np.repeat(points, 2, axis=1))
    lined = (ref.normals ** 2).sum(axis=0) > 0.5
    assert lined.mean() > 0.6 and np.abs(ref.normals[1, lined]).min() > 0.9  # across the lines (y)
