"""The fast Localise, FitRows and ScanPoints paths give the floats of their plain formulations, bit for bit.

``tests/behaviours/plain_pose.py`` keeps each rewritten hot function as it
was. Here the simulator runs the field mission once as shipped and once with
the plain functions patched in, and compares every byte it records (capture,
trace, metrics, every node's status and message at every tick); and
hypothesis compares each fast function with its plain one on varied inputs,
float for float (``float.hex``, array bytes), None for None.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rowpilot.behaviours import pose, rows
from rowpilot.core import keys
from rowpilot.estimation import rowfit
from rowpilot.behaviours.pose import Localise
from rowpilot.behaviours.rows import RowFit
from rowpilot.behaviours.testing import LeafHarness
from rowpilot.core.values import MotorCommand
from rowpilot.sim.field import FIELDS_DIR, FlagWindow, load_field
from rowpilot.trees import FIELD_MISSION
from tests.behaviours import plain_pose

from tests.support.field_points import field_lines, segment_points
from tests.support.recorded_run import record_run


def same(a: Any, b: Any) -> bool:
    """Equal to the bit: floats by their hex, arrays by dtype, shape and bytes, containers element by element."""
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, (tuple, list)):
        return type(a) is type(b) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, float):
        return type(b) is float and a.hex() == b.hex()
    return type(a) is type(b) and a == b


def plain(m: pytest.MonkeyPatch) -> None:
    """Patch every plain formulation in where the leaves look their functions up."""
    m.setattr(pose, "fit_rows", plain_pose.pose_fit_rows)
    m.setattr(pose, "median", plain_pose.np_median)
    m.setattr(Localise, "_scan", plain_pose.localise_scan)
    m.setattr(Localise, "_predict", plain_pose.localise_predict)
    m.setattr(rows, "fit_rows", plain_pose.rows_fit_rows)


def simulate(field_name: str, seconds: float, flags: tuple[FlagWindow, ...]) -> tuple[str, str, dict[str, Any], str]:
    run = record_run(dataclasses.replace(load_field(FIELDS_DIR / field_name), flags=flags), FIELD_MISSION, seconds)
    return run.capture, run.trace, run.result, run.statuses


def compare_runs(monkeypatch: pytest.MonkeyPatch, field_name: str, seconds: float,
                 flags: tuple[FlagWindow, ...]) -> dict[str, Any]:
    fast = simulate(field_name, seconds, flags)
    with monkeypatch.context() as m:
        plain(m)
        slow = simulate(field_name, seconds, flags)
    assert fast[0] == slow[0], "captures differ"
    assert fast[1] == slow[1], "traces differ"
    assert fast[2] == slow[2], "metrics differ"
    assert fast[3] == slow[3], "a node's status or feedback message differs"
    return fast[2]


def test_the_field_mission_records_the_same_bytes_on_the_plain_pose_paths(monkeypatch: pytest.MonkeyPatch) -> None:
    # Picking, a headland turn, then basketFull: GoHome drives on Localise's pose.
    metrics = compare_runs(monkeypatch, "default.yaml", 45.0, (FlagWindow("basketFull", 30.0, None),))
    assert metrics["go_home_episodes"], "the run reached GoHome"


@pytest.mark.slow
@pytest.mark.parametrize("field_name,seconds", [("default.yaml", 240.0), ("plants.yaml", 120.0),
                                                ("variants/nav_crate_headland.yaml", 120.0)])
def test_longer_field_missions_record_the_same_bytes_on_the_plain_pose_paths(
        monkeypatch: pytest.MonkeyPatch, field_name: str, seconds: float) -> None:
    compare_runs(monkeypatch, field_name, seconds, (FlagWindow("basketFull", 80.0, 160.0),))


# -- rowfit.fit_rows ---------------------------------------------------------------------------
def _line_scan(lines: list[float], x0: float, y0: float, heading: float, noise: float, outliers: int,
               angles: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Ranges (m) and angles (rad) of a LIDAR at (x0, y0, heading) that sees plant lines y = c, in 3 m."""
    a = np.radians(angles.astype(float))
    s = np.sin(heading + a)
    r = np.full(len(a), np.inf)
    for c in lines:
        with np.errstate(divide="ignore", invalid="ignore"):
            d = (c - y0) / s
        r = np.where((d > 0.1) & (d < r), d, r)
    r = r + rng.normal(0.0, noise, len(r))
    if outliers:
        at = rng.choice(len(r), min(outliers, len(r)), replace=False)
        r[at] = rng.uniform(0.15, 2.9, len(at))
    ok = (r > 0.1) & (r < 2.999)
    return r[ok], a[ok]


scan_cases = st.fixed_dictionaries({
    "aisle": st.floats(0.5, 1.5), "bed": st.floats(0.3, 1.2), "y": st.floats(-0.5, 0.5),
    "heading": st.floats(-0.5, 0.5), "noise": st.sampled_from([0.0, 0.005, 0.02]),
    "outliers": st.integers(0, 60), "drop": st.floats(0.0, 0.8), "smear": st.sampled_from([0.0, 1e-3, 0.03]),
    "pose": st.tuples(st.floats(-30.0, 30.0), st.floats(-30.0, 30.0), st.floats(-3.2, 3.2)),
    "search": st.sampled_from([(25.0, 2.0), (12.5, 2.0), (1.0, 0.5), (6.25, 2.0)]),
    "seed": st.integers(0, 2**32 - 1),
})


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scan_cases)
def test_localise_fit_rows_gives_the_plain_floats(case: dict[str, Any]) -> None:
    rng = np.random.default_rng(case["seed"])
    pitch = case["aisle"] + case["bed"]
    lines = [k * pitch + s * case["aisle"] / 2 for k in range(-3, 4) for s in (1.0, -1.0)]
    angles = np.flatnonzero(rng.random(360) >= case["drop"])
    r, a = _line_scan(lines, 0.0, case["y"], case["heading"], case["noise"], case["outliers"], angles, rng)
    x, y, h = case["pose"]
    n = len(r)
    # The pose each point was taken from: a little smeared, as a moving robot's dead reckoning is.
    px, py = x + rng.normal(0.0, case["smear"], n), y + rng.normal(0.0, case["smear"], n)
    ph = h + rng.normal(0.0, case["smear"], n)
    search, step = math.radians(case["search"][0]), math.radians(case["search"][1])
    for args in ((r, a, px, py, ph, x, y, search, step),
                 (r, a, np.full(n, x), np.full(n, y), np.full(n, h), x, y, search, step)):
        assert same(rowfit.fit_rows(*args), plain_pose.pose_fit_rows(*args))


def test_localise_fit_rows_on_too_few_points_and_no_lines() -> None:
    rng = np.random.default_rng(5)
    for n in (0, 5, 15, 16, 40, 360):
        r, a = rng.uniform(0.2, 2.9, n), np.sort(rng.uniform(0, 2 * math.pi, n))
        z = np.zeros(n)
        args = (r, a, z, z, z, 0.0, 0.0, math.radians(25.0), math.radians(2.0))
        assert same(rowfit.fit_rows(*args), plain_pose.pose_fit_rows(*args))


@given(st.lists(st.one_of(st.floats(allow_nan=True), st.sampled_from([0.0, -0.0, 1.0, -1.0])), min_size=1, max_size=12))
def test_median_is_numpys(values: list[float]) -> None:
    fast, slow = rowfit.median(values), plain_pose.np_median(values)
    assert same(fast, slow) or (math.isnan(fast) and math.isnan(slow))


# -- rows.fit_rows ---------------------------------------------------------------------------
row_cases = st.fixed_dictionaries({
    "x": st.floats(-1.0, 11.0), "y": st.floats(-0.4, 0.4), "heading": st.floats(-30.0, 30.0),
    "aisle": st.floats(0.6, 1.4), "noise": st.sampled_from([0.0, 0.005, 0.02, 0.05]),
    "gap": st.sampled_from([None, (3.0, 6.0), (4.0, 4.8)]), "gap_line": st.integers(0, 13),
    "outliers": st.integers(0, 40), "shuffle": st.booleans(), "seed": st.integers(0, 2**32 - 1),
    "prior": st.sampled_from(["none", "own", "left", "right", "noslope", "far"]),
    "near": st.sampled_from([0.2, 0.0, 0.35]), "min_points": st.sampled_from([6, 2, 30]),
})


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(row_cases)
def test_fitrows_fit_rows_gives_the_plain_floats(case: dict[str, Any]) -> None:
    rng = np.random.default_rng(case["seed"])
    gaps = {case["gap_line"]: [case["gap"]]} if case["gap"] else None
    pts = segment_points(field_lines(aisle=case["aisle"], gaps=gaps), case["x"], case["y"], case["heading"],
                         noise=case["noise"], seed=case["seed"] % 1000)
    if case["outliers"]:
        pts = np.hstack((pts, rng.uniform(-3.0, 3.0, (2, case["outliers"]))))
    if case["shuffle"]:  # not in the table's angle order: the sides interleave
        pts = pts[:, rng.permutation(pts.shape[1])]
    own = plain_pose.rows_fit_rows(pts, 0.9)
    prior = {"none": None, "own": own, "noslope": own._replace(slope=None),
             "left": own._replace(right=None), "right": own._replace(left=None),
             "far": RowFit(0.05, 0.6, -0.2, None, None, 0, 0.9)}[case["prior"]]
    if prior is not None and prior.slope is None and case["prior"] != "noslope":
        prior = None
    kw = dict(near=case["near"], min_points=case["min_points"], prior=prior)
    assert same(rows.fit_rows(pts, 0.9, **kw), plain_pose.rows_fit_rows(pts, 0.9, **kw))
    # The refits: a tolerance that keeps every point, and more iterations.
    kw.update(tolerance=1.0, iterations=3)
    assert same(rows.fit_rows(pts, 0.9, **kw), plain_pose.rows_fit_rows(pts, 0.9, **kw))


def test_fitrows_fit_once_is_the_plain_fit() -> None:
    rng = np.random.default_rng(2)
    for n in (2, 7, 50, 300):
        x, y = rng.uniform(-1.5, 1.5, n), rng.uniform(-0.8, 0.8, n)
        for side in ((y < 0).astype(np.intp), np.zeros(n, np.intp), np.ones(n, np.intp)):
            for span in (0.0, 0.6, 5.0):
                assert same(rows._fit_once(x, y, side, span), plain_pose.rows_fit_once(x, y, side, span))


# -- Localise's history -----------------------------------------------------------------------
class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from(["tick", "tick", "tick", "scan", "reset", "skip"]), min_size=1, max_size=250))
def test_the_history_array_is_always_the_history(steps: list[str]) -> None:
    """The rows converted at one fix are reused at the next: never a stale or a missing row, after a reset too."""
    clock = Clock()
    table = np.full(360, 1500, dtype=np.int32)
    h = LeafHarness(Localise(), {keys.LIDAR_TABLE: table, keys.LIDAR_STAMPS: np.zeros(360),
                                 keys.MOTORS: MotorCommand(70, 80)}, bindings={"clock": clock})
    leaf = h.leaf
    for step in steps:
        clock.t += 0.01
        if step == "tick":
            h.tick()
        elif step == "reset":
            leaf.reset()
        elif step == "skip":
            clock.t += 0.3  # a tick the tree did not reach
        arr = leaf._history_array()
        assert same(arr, np.array(leaf._history, dtype=float).reshape(-1, 4).T.copy())
        assert arr.flags.c_contiguous
        assert same(leaf._history_array(), arr)  # twice at one fix: the same


# -- the heading search's bins --------------------------------------------------------------
def plain_bins(r, a, py, ph, y, bin_m, shifts, nb):
    """The plain formulation's bins (pose_fit_rows' first lines)."""
    v = py[None, :] + r[None, :] * np.sin(ph[None, :] + shifts[:, None] + a[None, :]) - y
    return np.clip(((v + 4.0) / bin_m).astype(np.int64), 0, nb - 1)


bin_cases = st.fixed_dictionaries({
    "n": st.integers(1, 400), "seed": st.integers(0, 2**32 - 1),
    "y": st.one_of(st.floats(-1e3, 1e3), st.sampled_from([0.0, -0.0, 999.9, -1e3])),
    "spread": st.sampled_from([0.01, 0.5, 1.0, 30.0, 900.0]), "r_max": st.sampled_from([0.5, 1.0, 3.0, 100.0]),
    "ph": st.sampled_from([0.0, 3.2, 19.0]), "bin_m": st.sampled_from([0.03, 0.01, 0.1, 0.5]),
    "search": st.sampled_from([(25.0, 2.0), (1.0, 0.5), (60.0, 1.0)]),
    "edge": st.sampled_from([None, 0.0, 1e-13, -1e-13, 1e-10, -1e-10, 1e-8, -1e-8, 3e-7, -3e-7]),
})


@settings(max_examples=600, deadline=None)
@given(bin_cases)
def test_the_search_bins_by_one_sine_a_point_are_the_plain_bins_or_none(case: dict[str, Any]) -> None:
    """Where the angle-sum formula answers, its bins are the plain formula's, next to bin edges too."""
    rng = np.random.default_rng(case["seed"])
    n, bin_m = case["n"], case["bin_m"]
    nb = int(math.ceil(8.0 / bin_m))
    shifts, offsets, trig = rowfit._shift_table(math.radians(case["search"][0]), math.radians(case["search"][1]), nb)
    r = rng.uniform(0.0, case["r_max"], n)
    a = np.radians(rng.integers(0, 360, n).astype(float))
    ph = rng.uniform(-case["ph"], case["ph"], n)
    y = case["y"]
    py = y + rng.uniform(-case["spread"], case["spread"], n) if case["spread"] < 900 else rng.uniform(-1e3, 1e3, n)
    if case["edge"] is not None:
        # Move every point next to a bin edge at one shift: the plain value there is an integer + edge.
        k = int(rng.integers(0, len(shifts)))
        s = np.sin(ph + shifts[k] + a)
        target = (np.floor(rng.uniform(1, nb - 1, n)) + case["edge"]) * bin_m - 4.0
        py = target - r * s + y
        if np.abs(py).max() > 1e3:
            return  # out of bounds: the other test's case
    got = rowfit._search_bins(r, a, py, ph, y, bin_m, trig, nb)
    if got is not None:
        assert same(got, plain_bins(r, a, py, ph, y, bin_m, shifts, nb) + offsets)
    if case["edge"] == 0.0:
        assert got is None  # every value on an edge: only the plain rounding decides


def test_the_search_bins_leave_out_of_bounds_inputs_to_the_plain_formula() -> None:
    rng = np.random.default_rng(9)
    shifts, _, trig = rowfit._shift_table(math.radians(25.0), math.radians(2.0), 267)
    r, a = rng.uniform(0.2, 2.9, 200), np.radians(np.arange(200.0))
    ph, py = np.zeros(200), np.zeros(200)
    assert rowfit._search_bins(r, a, py, ph, 0.0, 0.03, trig, 267) is not None
    for args in ((r * 50, a, py, ph, 0.0, 0.03), (r, a, py + 2e3, ph, 2e3, 0.03), (r, a + 30.0, py, ph, 0.0, 0.03),
                 (r, a, py, ph - 25.0, 0.0, 0.03), (r, a, py, ph, 0.0, 0.005), (r, a, py, ph, 1e4, 0.03),
                 (np.where(r > 1.0, np.nan, r), a, py, ph, 0.0, 0.03)):
        assert rowfit._search_bins(*args, trig, 267) is None
    # Far from the start (a large field), a search of more than a turn: the same fit as the plain one.
    for y, search, step in ((1e3 - 1.0, 0.44, 0.035), (5e3, 0.44, 0.035), (0.0, 7.0, 1.0), (0.0, -0.4, -0.03)):
        args = (r, a, np.zeros(200), np.zeros(200) + y, np.zeros(200), 0.0, y, search, step)
        assert same(rowfit.fit_rows(*args), plain_pose.pose_fit_rows(*args))
    args = (r, a, np.zeros(200), np.zeros(200), np.zeros(200), 0.0, 0.0, 0.4, -0.03)  # no shift at all
    for fit in (rowfit.fit_rows, plain_pose.pose_fit_rows):
        with pytest.raises(ValueError):
            fit(*args)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([(95, 95), (70, 70), (70, 80), (119, 89), (92, 93)]),
                          st.sampled_from([None, 1.0, 0.8, 0.55]), st.sampled_from([None, 0.3, 0.45])),
                min_size=1, max_size=60))
def test_dead_reckoning_follows_every_change_of_command_and_turn_ratio(steps: list[tuple]) -> None:
    """(v, w) kept from the last command are never used for another command, turn ratio or track."""
    fast, slow = Localise(), Localise()
    for cmd, scale, track in steps:
        for leaf in (fast, slow):
            if scale is not None:
                leaf.turn_scale = scale
            if track is not None:
                leaf.track_width = track
        fast._predict(0.01, MotorCommand(*cmd))
        plain_pose.localise_predict(slow, 0.01, MotorCommand(*cmd))
        assert same((fast.x, fast.y, fast.heading, fast._odo), (slow.x, slow.y, slow.heading, slow._odo))
