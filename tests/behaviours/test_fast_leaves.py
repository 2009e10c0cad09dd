"""fastleaves' fast paths decide exactly as their plain formulations (plain_leaves.py): on generated inputs, and
tick for tick in simulated runs.

A simulated run depends only on its inputs and seed; making a leaf cheaper
must not change one byte of what a run records. Each simulated case runs
twice, once as shipped and once with the plain references patched in, and
compares the capture, the trace, the metrics (all but the wall time) and every
node's status and feedback message at every tick.
"""

from __future__ import annotations

import math
import random
from typing import Any

import numpy as np
import pytest
from hypothesis import Phase, example, given, settings
from hypothesis import strategies as st

from rowpilot.behaviours import homing, obstacles
from rowpilot.estimation import footprint
from rowpilot.core import keys
from rowpilot.core.io import BufferSource
from rowpilot.behaviours.lidar import LidarIn
from rowpilot.behaviours.testing import LeafHarness
from rowpilot.estimation.robot import RobotModel
from rowpilot.core.values import Goals
from rowpilot.sim.field import FIELDS_DIR, FlagWindow
from rowpilot.core.wire.lidar_ascii import AsciiDecoder, encode

from . import plain_leaves
from tests.support.field_points import field_lines, segment_points
from tests.support.recorded_run import simulate_field_mission as simulate
from tests.support.state import state


def compare(monkeypatch: pytest.MonkeyPatch, field_file: str, seconds: float, flags: tuple[FlagWindow, ...] | None,
            shows: str) -> None:
    fast = simulate(FIELDS_DIR / field_file, seconds, flags)
    with monkeypatch.context() as m:
        plain_leaves.patch(m)
        slow = simulate(FIELDS_DIR / field_file, seconds, flags)
    assert fast[0].count("\n") == int(seconds * 100)
    assert shows in fast[1] or any(shows in m for m in fast[4]), f"the run never shows {shows!r}: it does not test what it is for"
    assert fast[0] == slow[0], "captures differ"
    assert fast[1] == slow[1], "traces differ"
    assert fast[2] == slow[2]
    assert fast[3] == slow[3], "a node's status or feedback message differs"


# The default field with a go-home episode (the runs through headland turns, round a crate, past a post and a
# person, are tests/test_compiled.py's long runs: the shipped build against every plain reference at once).
CASES = [
    ("default.yaml", 45.0, (FlagWindow("armBusy", 3.0, 4.0), FlagWindow("basketFull", 25.0, None)), '"module": "GoHome"'),
]


@pytest.mark.parametrize("field_file,seconds,flags,shows", CASES, ids=["default.yaml-45s"])
def test_a_field_mission_run_records_the_same_bytes_on_the_plain_leaves(monkeypatch: pytest.MonkeyPatch,
                                                                         field_file: str, seconds: float,
                                                                         flags: tuple[FlagWindow, ...] | None,
                                                                         shows: str) -> None:
    compare(monkeypatch, field_file, seconds, flags, shows)


def test_a_curve_straightened_round_a_crate_is_the_same_on_the_plain_leaves(monkeypatch: pytest.MonkeyPatch) -> None:
    # The field mission's runs no longer straighten a curve on the shipped fields (the headland's lane is
    # planned round what stands beside it: estimation/headland.plan_lane), so the straightening branch is
    # held to its plain formulation here, on tests/behaviours/test_obstacles.py's case: the turn swinging
    # back too soon past a crate on its right, then a post straight ahead as well.
    a = np.linspace(0, 2 * math.pi, 24, endpoint=False)
    crate = np.vstack((0.15 + 0.02 * np.cos(a), -0.36 + 0.02 * np.sin(a)))
    ahead = np.vstack((0.6 + 0.05 * np.cos(a), 0.05 * np.sin(a)))

    def ticks() -> list[tuple[Goals, bool, str]]:
        h = LeafHarness(obstacles.ObstacleStop(), {keys.GOALS: Goals(-0.35, 0.8), keys.SCAN_POINTS: crate})
        out = []
        for points in (crate, np.hstack((crate, ahead)), crate):
            h.set_key(keys.GOALS, Goals(-0.35, 0.8))
            h.set_key(keys.SCAN_POINTS, points)
            h.tick()
            out.append((h.get(keys.GOALS), h.get(keys.OBSTACLE_BLOCKED), h.leaf.feedback_message))
        return out

    fast = ticks()
    assert "straightened to turning" in fast[0][2] and fast[1][1]  # the branch, then a stop
    plain_leaves.patch(monkeypatch)
    assert ticks() == fast


# --- ObstacleStop: the ring before the sweep --------------------------------------------------------------

AISLE = segment_points(field_lines(), 5.0, 0.0, 0.0, noise=0.005)


def _same(a: float, b: float) -> bool:
    return a == b or (math.isinf(a) and math.isinf(b))


@st.composite
def arc_cases(draw: st.DrawFn) -> tuple[np.ndarray, float, float, float, float, float]:
    """Points of an aisle seen from a random pose, plus points on and next to the footprint's edges at poses
    along the arc (where a pruning mistake would show), and a curvature from nearly straight to a pivot-like turn."""
    sign = draw(st.sampled_from((-1.0, 1.0)))
    curvature = sign * draw(st.one_of(st.floats(0.01, 0.05), st.floats(0.05, 2.0), st.floats(2.0, 40.0)))
    front = draw(st.floats(0.1, 0.6))
    half_width = draw(st.floats(0.1, 0.4))
    margin = draw(st.floats(0.0, 0.1))
    look = draw(st.floats(0.05, 1.5))
    x, y, heading = draw(st.floats(0.5, 9.5)), draw(st.floats(-0.3, 0.3)), draw(st.floats(-40.0, 40.0))
    pts = [segment_points(field_lines(), x, y, heading, step=draw(st.sampled_from((0.03, 0.1))), reach=2.0)]
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    grown = half_width + margin
    for _ in range(draw(st.integers(0, 6))):
        d = draw(st.floats(0.0, look + 0.1))
        th = curvature * d
        u = draw(st.sampled_from((front, -front))) * draw(st.sampled_from((1.0, 1.0 - 1e-12, 1.0 + 1e-12, 0.99, 1.01)))
        v = draw(st.floats(-grown * 1.05, grown * 1.05))
        if draw(st.booleans()):
            u, v = draw(st.floats(-front * 1.05, front * 1.05)), draw(st.sampled_from((grown, -grown, half_width, -half_width)))
        px, py = math.sin(th) / curvature, (1.0 - math.cos(th)) / curvature
        c, s = math.cos(th), math.sin(th)
        pts.append(np.array([[px + c * u - s * v], [py + s * u + c * v]]) + rng.normal(0.0, 1e-9, (2, 1)))
    return np.hstack(pts), curvature, front, half_width, margin, look


@settings(max_examples=400, deadline=None)
@given(arc_cases())
def test_arc_distance_is_the_plain_sweep(case: tuple[np.ndarray, float, float, float, float, float]) -> None:
    points, curvature, front, half_width, margin, look = case
    fast = obstacles.arc_distance(points, curvature, front, half_width, margin, look)
    assert _same(fast, plain_leaves.arc_distance(points, curvature, front, half_width, margin, look))
    mirrored = points * np.array([[-1.0], [1.0]])  # as ObstacleStop reverses
    assert _same(obstacles.arc_distance(mirrored, curvature, front, half_width, margin, look),
                 plain_leaves.arc_distance(mirrored, curvature, front, half_width, margin, look))


@settings(max_examples=200, deadline=None)
@given(st.floats(0.01, 40.0), st.sampled_from((-1.0, 1.0)), st.floats(0.0, 2 * math.pi), st.floats(0.0, 1.0))
def test_the_ring_holds_every_point_of_the_footprint_at_every_pose(k: float, sign: float, th_frac: float,
                                                                    where: float) -> None:
    """The ring's claim itself: a point inside the grown footprint at any pose on the arc is in the ring."""
    curvature, front, grown = sign * k, 0.3, 0.29
    th = th_frac * sign
    u = np.linspace(-front, front, 7)
    v = np.linspace(-grown, grown, 7)
    uu, vv = (a.ravel() for a in np.meshgrid(u, v))
    px, py = math.sin(th) / curvature, (1.0 - math.cos(th)) / curvature
    c, s = math.cos(th), math.sin(th)
    x, y = px + c * uu - s * vv, py + s * uu + c * vv
    assert footprint._ring(x, y, curvature, front, grown).all()


def test_an_arc_whose_ring_is_empty_touches_nothing_and_one_that_hits_is_measured() -> None:
    # In the aisle the plant lines within reach lie outside the ring of a gentle arc: nothing to sweep.
    near = AISLE[:, np.hypot(AISLE[0], AISLE[1]) <= 0.43 + math.hypot(0.3, 0.29)]
    assert near.shape[1] > 20 and not footprint._ring(near[0], near[1], 0.2, 0.3, 0.29).any()
    assert math.isinf(obstacles.arc_distance(AISLE, 0.2, 0.3, 0.25, 0.04, 0.43))
    # A post on the arc is inside it, and measured as the plain sweep measures it.
    a = np.linspace(0, 2 * math.pi, 24, endpoint=False)
    post = np.vstack((0.6 + 0.05 * np.cos(a), 0.05 + 0.05 * np.sin(a)))
    pts = np.hstack((AISLE, post))
    got = obstacles.arc_distance(pts, 0.2, 0.3, 0.25, 0.04, 0.43)
    assert got == plain_leaves.arc_distance(pts, 0.2, 0.3, 0.25, 0.04, 0.43) and 0.1 < got < 0.43


def _obstacle_run(steps: list[tuple[np.ndarray, Goals]]) -> list[tuple[Any, ...]]:
    leaf = obstacles.ObstacleStop()
    h = LeafHarness(leaf, {keys.GOALS: steps[0][1], keys.SCAN_POINTS: steps[0][0]})
    out = []
    for points, goals in steps:
        h.set_key(keys.GOALS, goals)
        h.set_key(keys.SCAN_POINTS, points)
        h.tick()
        out.append((h.get(keys.GOALS), h.get(keys.OBSTACLE_AHEAD), h.get(keys.OBSTACLE_BLOCKED), leaf.feedback_message))
    return out


@st.composite
def obstacle_steps(draw: st.DrawFn) -> list[tuple[np.ndarray, Goals]]:
    """Ticks of an aisle with a post coming and going, the same points object kept for a few ticks as
    ScanPoints keeps it, and goals that drive, curve, reverse, pivot and stand."""
    goals = st.builds(Goals, st.sampled_from((0.0, 0.1, -0.1, 0.4, -0.4, 1.0, -1.0, 0.03)),
                      st.sampled_from((0.0, 0.1, 0.19, 0.5, 1.0, -0.5, -1.0)))
    steps = []
    points = AISLE
    for _ in range(draw(st.integers(1, 25))):
        if draw(st.booleans()):
            a = np.linspace(0, 2 * math.pi, 24, endpoint=False)
            px, py = draw(st.floats(-1.0, 1.2)), draw(st.floats(-0.5, 0.5))
            points = np.hstack((AISLE, np.vstack((px + 0.05 * np.cos(a), py + 0.05 * np.sin(a)))))
        steps.append((points, draw(goals)))
    return steps


@settings(max_examples=150, deadline=None)
@given(obstacle_steps())
def test_obstacle_stop_decides_and_says_what_the_plain_leaf_does(steps: list[tuple[np.ndarray, Goals]]) -> None:
    fast = _obstacle_run(steps)
    with pytest.MonkeyPatch.context() as m:
        plain_leaves.patch(m)
        assert _obstacle_run(steps) == fast


# --- LidarIn: a believed scan's steady run in one pass ------------------------------------------------------

@st.composite
def lidar_ticks(draw: st.DrawFn) -> list[tuple[bytes, float, bool]]:
    """Ticks of ASCII bytes (a turn either way round with missed, repeated and jumping angles, garbage,
    no-returns, out-of-range angles, cut anywhere), the clock at each (gaps past a turn's limit too), and
    the runner's stall flag. The stream is long enough to prove turns, so it is drawn from a seeded
    generator with drawn odds rather than packet by packet."""
    rng = random.Random(draw(st.integers(0, 2**32 - 1)))
    odd = draw(st.sampled_from((0.0, 0.002, 0.02, 0.2)))  # odds of each kind of trouble
    late = draw(st.sampled_from((0.0, 0.01, 0.05)))
    direction = draw(st.sampled_from((1, -1)))
    angle = rng.randrange(360)
    stream = b""
    for _ in range(draw(st.integers(0, 2500))):
        kind = "step" if rng.random() >= 6 * odd else rng.choice(("skip", "repeat", "jump", "garbage", "far", "zero"))
        if kind == "garbage":
            stream += rng.choice((b"A,12", b"xyz", b"A,999,0100,Z", b"A,05,1000,Z", b"Z,A"))
            continue
        if kind == "jump":
            angle = rng.randrange(360)
        else:
            angle = (angle + direction * {"step": 1, "skip": rng.randint(2, 7), "repeat": 0}.get(kind, 1)) % 360
        mm = {"far": 4000, "zero": 0}.get(kind, 1000 + (angle * 7) % 900)
        stream += encode(angle, mm)
    ticks, i, now = [], 0, 0.0
    while i < len(stream):
        n = rng.randint(0, draw(st.sampled_from((30, 130, 400))))
        now += 0.01 if rng.random() >= 4 * odd else rng.choice((0.0, 0.02, 0.3, 1.2))
        ticks.append((stream[i:i + n], now, rng.random() < late))
        i += n
    return ticks


def _lidar_run(ticks: list[tuple[bytes, float, bool]], windows: tuple = ()) -> list[tuple[Any, ...]]:
    src, clock = BufferSource(), [0.0]
    leaf = LidarIn()
    h = LeafHarness(leaf, {keys.TICK_LATE: False, keys.LIDAR_WINDOWS: windows},
                    bindings={"lidar": src, "clock": lambda: clock[0]})
    out = []
    for data, now, late in ticks:
        src.push(data)
        clock[0] = now
        h.set_key(keys.TICK_LATE, late)
        h.tick()
        proof = leaf.decoder.proof
        out.append((tuple(h.get(keys.LIDAR_TABLE)), tuple(h.get(keys.LIDAR_STAMPS)), h.get(keys.READINGS),
                    h.get(keys.LIDAR_STALE), h.get(keys.LIDAR_ACCEPTED), h.get(keys.LIDAR_DROPPED),
                    h.get(keys.LIDAR_BYTES_DROPPED), h.get(keys.LIDAR_LAST_PACKET), leaf.feedback_message,
                    sorted(h.written), state(proof)))
    return out


def clean_ticks(turns: int = 3, per_tick: int = 115) -> list[tuple[bytes, float, bool]]:
    """A clean stream: ``turns`` whole turns, one packet an angle, cut into ticks of ``per_tick`` bytes, 10 ms
    apart (about the 960 samples/s the LIDAR sends at a 100 Hz tick), never late."""
    stream = b"".join(encode(a % 360, 1000 + (a * 7) % 900) for a in range(360 * turns))
    return [(stream[i:i + per_tick], 0.01 * (k + 1), False) for k, i in enumerate(range(0, len(stream), per_tick))]


def test_lidar_in_writes_and_stamps_what_the_plain_leaf_does() -> None:
    locked: list[bool] = []  # whether a stream was ever believed and fresh: else it tests little

    # Shrinking a failure of these long generated streams takes minutes and says little: the seed reproduces it.
    # The explicit clean stream makes sure the believed, fresh path is compared on every run: 120 generated
    # examples started small can all miss it (CI's run with --randomly-seed=2796089279 did).
    @settings(max_examples=120, deadline=None, phases=(Phase.explicit, Phase.reuse, Phase.generate))
    @given(lidar_ticks(), st.sampled_from(((), ((88, 89, 90, 91, 92, 93, 94),), ((10,), (200, 201, 202)))))
    @example(clean_ticks(), ())
    @example(clean_ticks(), ((88, 89, 90, 91, 92, 93, 94),))
    def same(ticks: list[tuple[bytes, float, bool]], windows: tuple) -> None:
        fast = _lidar_run(ticks, windows)
        with pytest.MonkeyPatch.context() as m:
            plain_leaves.patch(m)
            slow = _lidar_run(ticks, windows)
        for tick, (a, b) in enumerate(zip(fast, slow)):
            assert a == b, f"tick {tick}"
        locked.append(any(not row[3] for row in fast))

    same()
    assert any(locked), "no generated stream was ever believed and fresh"


@settings(max_examples=200, deadline=None, phases=(Phase.explicit, Phase.reuse, Phase.generate))
@given(lidar_ticks())
def test_feed_proven_believes_what_every_sample_through_the_proof_does(ticks: list[tuple[bytes, float, bool]]) -> None:
    fast, slow = AsciiDecoder(), AsciiDecoder()
    for data, now, _ in ticks:
        out, believed = fast.feed_proven(data, now)
        assert (out, believed) == plain_leaves.ascii_feed_proven(slow, data, now)
        assert state(fast.proof) == state(slow.proof)


@pytest.mark.parametrize("direction", [1, -1])
def test_a_believed_scan_is_taken_as_its_steady_run(direction: int) -> None:
    d = AsciiDecoder()
    d.feed_proven(b"".join(encode(direction * a % 360, 1000) for a in range(400)), 1.0)
    assert d.proof.locked
    out, steady, rest = d.feed_steady(b"".join(encode(direction * a % 360, 1000) for a in range(400, 410)), 1.01)
    assert len(out) == 10 and steady == 10 and rest == []
    out, steady, rest = d.feed_steady(b"".join(encode(direction * a % 360, 1000) for a in (410, 412, 412, 413)), 1.02)
    assert steady == 2 and rest == [(412 * direction % 360, 1.02), (413 * direction % 360, 1.02)]  # a repeat: sample()
    out, steady, rest = d.feed_steady(b"".join(encode(direction * a % 360, 1000) for a in (414, 415, 450, 451)), 1.03)
    # a jump breaks the belief
    assert steady == 2 and rest == [] and not d.proof.locked and d.proof.breaks == 1


# --- FollowRoute: only the angles whose distance could be in the way --------------------------------------

@st.composite
def route_tables(draw: st.DrawFn) -> tuple[dict[str, float], np.ndarray, np.ndarray, float, int]:
    """A footprint, a table with distances on and about the edges of the region in the way (the box ahead
    or behind, the pivot circle) and anywhere else, stamps fresh, stale and never, the clock, a direction."""
    params = {"length": draw(st.floats(0.3, 0.9)), "width": draw(st.floats(0.3, 0.7)),
              "stop_distance": draw(st.floats(0.05, 0.5))}
    hl, hw, stop = params["length"] / 2, params["width"] / 2, params["stop_distance"]
    direction = draw(st.sampled_from((-1, 0, 1)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    table = rng.integers(0, 3001, 360) if draw(st.booleans()) else rng.integers(1500, 3001, 360)  # or nothing near
    edges = []  # (angle, distance) where a ray enters or leaves the region in the way
    for k in range(360):
        c, s = direction * math.cos(math.radians(k)), abs(math.sin(math.radians(k)))
        if direction == 0:
            edges.append((k, math.hypot(hl, hw) + 0.03))
        elif c > 1e-9:
            r_in, r_out = (hl - 0.05) / c, (hl + stop) / c
            if s > 1e-9:
                r_out = min(r_out, (hw + 0.03) / s)
            if r_in < r_out:
                edges += [(k, r_in), (k, r_out)]
    for _ in range(draw(st.sampled_from((0, 1, 3, 60)))):
        k, r = edges[int(rng.integers(len(edges)))]
        table[k] = max(0, math.floor(1000 * r) + int(rng.integers(-1, 3)))  # the mm either side of the edge
    if not draw(st.integers(0, 3)):
        table[rng.random(360) < 0.5] = rng.integers(150, 700)  # a crowd near the robot
    now = draw(st.floats(0.0, 100.0))
    stamps = now - rng.choice([0.0, 0.1, 0.49, 0.5, 0.51, 2.0, math.inf], 360, p=[0.5] + [0.5 / 6] * 6)
    return params, table.astype(np.int32), stamps, now, direction


def test_follow_route_is_blocked_when_the_plain_test_says_so() -> None:
    seen: list[bool] = []  # the answers given: both must come up often, or the test tests little

    @settings(max_examples=500, deadline=None)
    @given(route_tables())
    def same(case: tuple[dict[str, float], np.ndarray, np.ndarray, float, int]) -> None:
        params, table, stamps, now, direction = case
        leaf = homing.FollowRoute(stop_distance=params["stop_distance"],
                                  robot=RobotModel(length=params["length"], width=params["width"]))
        LeafHarness(leaf, {keys.LIDAR_TABLE: table, keys.LIDAR_STAMPS: stamps}, bindings={"clock": lambda: now})
        got = leaf._blocked(now, direction)
        assert got == plain_leaves.table_way_blocked(leaf.way, table, stamps, now, direction)
        seen.append(got)

    same()
    assert 10 < sum(seen) < len(seen) - 10, f"blocked {sum(seen)} of {len(seen)}"


def test_lidar_in_set_up_again_after_running_writes_what_the_plain_leaf_does() -> None:
    """The array the steady path writes only on a change is new at every setup, the table list is kept: a
    leaf set up again takes the general path (and writes every packet into the new array, as it always did)."""
    stream = [b"".join(encode((a + 10 * k) % 360, 900 + a) for a in range(10)) for k in range(120)]

    def run() -> list[tuple[Any, ...]]:
        src, clock = BufferSource(), [0.0]
        leaf = LidarIn()
        bindings = {"lidar": src, "clock": lambda: clock[0]}
        h = LeafHarness(leaf, {keys.TICK_LATE: False, keys.LIDAR_WINDOWS: ()}, bindings=bindings)
        out = []
        for k, data in enumerate(stream):
            if k == 60:
                leaf.setup(**bindings)
            src.push(data)
            clock[0] = 0.01 * k
            h.tick()
            out.append((tuple(h.get(keys.LIDAR_TABLE)), tuple(h.get(keys.LIDAR_STAMPS)), h.get(keys.READINGS),
                        h.get(keys.LIDAR_STALE), leaf.feedback_message))
        return out

    fast = run()
    assert not fast[59][3] and 0 in fast[60][0]  # fresh before; the new array is zeros where no packet came yet
    with pytest.MonkeyPatch.context() as m:
        plain_leaves.patch(m)
        assert run() == fast
