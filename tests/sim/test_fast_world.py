"""The simulator's fast paths give exactly what their plain formulations (tests/sim/plain_world.py) give.

A simulated run depends only on its inputs and seed: making the world
cheaper must not change one byte of what a run records. Each run is made
twice, as shipped and with the plain references patched in, and the
capture, the trace, the metrics, the per-tick timeline and every node's
status and message at every tick are compared. The property tests vary the
geometry, the distances and the motion where the shape of inputs matters.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rowpilot.sim.field import FIELDS_DIR, load_field
from rowpilot.sim.geometry import Footprint, RayCaster
from rowpilot.sim.lidar import LidarByteSource, SpinningLidar
from rowpilot.sim.robot import Tank
from rowpilot.trees import FIELD_MISSION, MISSION
from tests.sim import plain_world
from tests.sim.test_sim_geometry_exact import same_floats
from tests.support.recorded_run import record_run


def simulate(tree, field_name: str, seconds: float) -> tuple:
    """Everything a run records: capture, trace, metrics (not the wall time), timeline, node statuses."""
    run = record_run(load_field(FIELDS_DIR / field_name), tree, seconds)
    return run.capture, run.trace, run.result, run.timeline, run.statuses


@pytest.mark.parametrize("tree,field_name,seconds", [
    # The longer runs are in the slow set; plants and the person keep the fast set's check. The default field's
    # field mission: tests/test_compiled.py's long runs, against every plain reference at once.
    pytest.param(MISSION, "default.yaml", 60.0, marks=pytest.mark.slow),  # into the bed end, pinned: the still path
    (FIELD_MISSION, "plants.yaml", 30.0),
    (FIELD_MISSION, "variants/home_person_lane.yaml", 30.0),  # a timed obstacle
    pytest.param(FIELD_MISSION, "variants/nav_tank_worst.yaml", 30.0, marks=pytest.mark.slow),  # accel, slip, skid
], ids=["mission-pinned", "plants", "person", "tank_worst"])
def test_a_run_records_the_same_bytes_on_the_plain_paths(monkeypatch: pytest.MonkeyPatch, tree, field_name: str,
                                                         seconds: float) -> None:
    fast = simulate(tree, field_name, seconds)
    with monkeypatch.context() as m:
        plain_world.patch(m)
        slow = simulate(tree, field_name, seconds)
    assert fast[0].count("\n") == int(seconds * 100)
    for what, a, b in zip(("capture", "trace", "metrics", "timeline", "node statuses"), fast, slow):
        assert a == b, f"{what} differ"


coord = st.floats(-6.0, 6.0, allow_nan=False)
segment = st.tuples(coord, coord, coord, coord)
circle = st.tuples(coord, coord, st.floats(0.01, 1.0))
# Round numbers too: parallel rays, axis-aligned lines, origins on a line or an end.
grid = st.integers(-12, 12).map(lambda i: i * 0.5)
segment_on_grid = st.tuples(grid, grid, grid, grid)


@settings(max_examples=400, deadline=None)
@given(segs=st.lists(st.one_of(segment, segment_on_grid), max_size=12), circ=st.lists(circle, max_size=40),
       x=st.one_of(coord, grid), y=st.one_of(coord, grid), heading=st.one_of(st.floats(-7.0, 7.0), st.just(0.0)),
       first=st.integers(0, 359), k=st.integers(1, 14), step=st.floats(0.0, 0.01), one_origin=st.booleans())
def test_cast_few_is_bit_identical_to_cast(segs, circ, x, y, heading, first, k, step, one_origin) -> None:
    caster = RayCaster(np.array(segs, dtype=float).reshape(-1, 4), np.array(circ, dtype=float).reshape(-1, 3), 3.0)
    angle = heading + np.radians((first + np.arange(k)) % 360)
    if one_origin:
        ox, oy = [x], [y]
    else:
        ox = [x + step * i for i in range(k)]
        oy = [y - 0.5 * step * i for i in range(k)]
    caster.follow(x, y)
    want = caster.cast(np.array(ox), np.array(oy), angle)
    got = np.array(caster.cast_few(ox, oy, np.cos(angle).tolist(), np.sin(angle).tolist()))
    assert same_floats(got, want), (got, want)


def test_cast_few_on_the_shipped_fields_is_bit_identical_to_cast() -> None:
    for name in ("default.yaml", "plants.yaml", "variants/nav_crate_headland.yaml"):
        field = load_field(FIELDS_DIR / name)
        caster = RayCaster(field.segments, field.circles, field.lidar.range)
        rng = np.random.default_rng(7)
        xmin, ymin, xmax, ymax = field.bounds
        hits = 0
        for i in range(2000):
            x, y = float(rng.uniform(xmin, xmax)), float(rng.uniform(ymin, ymax))
            angle = (0.0 if i % 3 == 0 else float(rng.uniform(-4, 4))) + np.radians((i + np.arange(10)) % 360)
            ox = [x + 0.0018 * j for j in range(10)]
            caster.follow(x, y)
            want = caster.cast(np.array(ox), np.full(10, y), angle)
            got = np.array(caster.cast_few(ox, [y] * 10, np.cos(angle).tolist(), np.sin(angle).tolist()))
            assert same_floats(got, want), (name, x, y, angle)
            hits += int(np.isfinite(got).sum())
        assert hits > 5000, name  # the rays do hit things


@settings(max_examples=200, deadline=None)
@given(dist=st.lists(st.one_of(st.floats(0.0, 4.0), st.just(math.inf), st.just(0.0995), st.just(0.1005),
                               st.just(2.9995), st.just(3.0005), st.sampled_from([0.1, 3.0, 1.2345])),
                     min_size=1, max_size=30),
       seed=st.integers(0, 50), min_range=st.sampled_from([0.0, 0.1]), first=st.integers(0, 2000))
def test_packets_are_bit_identical_to_the_array_form(dist, seed, min_range, first) -> None:
    import dataclasses

    spec = dataclasses.replace(load_field().lidar, dropout=0.2, missed=0.2, min_range=min_range)
    fast, plain = SpinningLidar(spec, seed), SpinningLidar(spec, seed)
    for i in range(3):  # the draws go on across calls alike
        slots = range(first + i * len(dist), first + (i + 1) * len(dist))
        packets, sent = fast.packets(slots, dist)
        want_mm, want_sent = plain_world.measure(plain, dist)
        angles = plain.angles(slots)
        assert packets == list(zip(angles[want_sent].tolist(), want_mm[want_sent].tolist()))
        assert sent is None if want_sent.all() else sent == want_sent.tolist()
        assert all(type(a) is int and type(mm) is int for a, mm in packets)


@settings(max_examples=300, deadline=None)
@given(left=st.integers(0, 180), right=st.integers(0, 180), heading=st.floats(-7.0, 7.0),
       times=st.lists(st.floats(0.0, 0.02), max_size=20), h=st.floats(0.0, 0.02))
def test_sweep_is_bit_identical_to_the_array_form(left, right, heading, times, h) -> None:
    spec = load_field().robot
    fast, plain = Tank(spec, 1.0, -0.5, heading), Tank(spec, 1.0, -0.5, heading)
    for tank in (fast, plain):
        tank.command(left, right)
    got = fast.sweep(sorted(times), h)
    want = plain_world.sweep(plain, sorted(times), h)
    assert [list(g) for g in got] == [w.tolist() for w in want]
    assert (fast.state, fast.travel) == (plain.state, plain.travel)


def test_push_sends_the_bytes_the_encoder_gives() -> None:
    field = load_field()
    fast, plain = (LidarByteSource(field.lidar, lambda: 1.0) for _ in range(2))
    rng = np.random.default_rng(1)
    for _ in range(50):
        n = int(rng.integers(0, 12))
        meas = list(zip(rng.integers(0, 360, n).tolist(), rng.integers(-50, 12000, n).tolist()))
        times = sorted(rng.uniform(0, 1, n - int(rng.integers(0, 2)) if n else 0).tolist())
        fast.push(meas, times)
        plain_world.push(plain, meas, times)
    assert fast._bytes == plain._bytes and fast._times == plain._times
    assert fast.read() == plain.read()
    with pytest.raises(ValueError):
        fast.push([(360, 500)], [2.0])  # no such angle, as encode says


@settings(max_examples=200, deadline=None)
@given(segs=st.lists(st.one_of(segment, segment_on_grid), max_size=8), circ=st.lists(circle, max_size=20),
       moves=st.lists(st.tuples(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05), st.floats(-0.2, 0.2),
                                st.booleans()), min_size=1, max_size=60),
       floor=st.floats(0.0, 1.5), shrink=st.floats(0.0, 0.01))
def test_at_least_never_claims_a_clearance_it_does_not_have(segs, circ, moves, floor, shrink) -> None:
    import dataclasses

    field = load_field()
    field = dataclasses.replace(field, segments=np.array(segs, dtype=float).reshape(-1, 4),
                                circles=np.array(circ, dtype=float).reshape(-1, 3),
                                segment_kinds=tuple("s" for _ in segs), circle_kinds=tuple("c" for _ in circ))
    fp, exact = Footprint(field), Footprint(field)
    x, y, heading, travel = 0.0, 0.0, 0.3, 0.0
    shown = 0
    for dx, dy, dh, still in moves:
        if not still:  # a pose held still (pinned, at rest) is asked again with the same travel
            x, y, heading = x + dx, y + dy, heading + dh
            travel += math.hypot(dx, dy) + abs(dh) * fp.rmax  # a bound on any footprint point's motion
        if fp.at_least(x, y, heading, travel, floor):
            shown += 1
            assert exact.clearance(x, y, heading)[0] >= floor
        floor = max(0.0, floor - shrink)  # the floor only falls, as a run's minimum does
    if floor >= fp.cull_free:
        assert shown == 0
