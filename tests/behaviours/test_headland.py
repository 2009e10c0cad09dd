"""The opt-in headland leaves: table windows, line following on the one finder, the arc and the phase timer."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.core import keys
from rowpilot.behaviours.headland import ArcGoals, FollowLines, PhaseTimer, TableBeyond
from rowpilot.estimation.scan import window_median
from rowpilot.behaviours.testing import LeafHarness, Status

MAX = 3000


def aisle_table(x: float = 5.0, y: float = 0.0, heading_deg: float = 0.0, length: float = 10.0,
                half: float = 0.45) -> np.ndarray:
    """The table a robot at (x, y) sees between plant lines y = +-half running from x = 0 to length."""
    table = np.full(360, MAX, dtype=np.int32)
    for a in range(360):
        phi = math.radians(heading_deg + a)
        s, c = math.sin(phi), math.cos(phi)
        best = MAX / 1000.0
        for line in (half, -half):
            if abs(s) < 1e-9:
                continue
            t = (line - y) / s
            if 0 < t < best and 0.0 <= x + t * c <= length:
                best = t
        table[a] = min(MAX, int(best * 1000))
    return table


# -- window_median ------------------------------------------------------------------

def test_a_window_median_ignores_one_no_return_and_wraps() -> None:
    table = np.full(360, 450, dtype=np.int32)
    table[92] = MAX  # one dropout in the window 88..92
    assert window_median(table, 90, 2) == 450
    table[0:3] = 700
    table[357:360] = 700
    assert window_median(table, 0, 2) == 700  # 358..2 wraps


# -- TableBeyond --------------------------------------------------------------------

def tick_beyond(table: np.ndarray, **kwargs) -> Status:
    return LeafHarness(TableBeyond(**kwargs), {keys.LIDAR_TABLE: table}).tick()


def test_the_row_does_not_end_ahead_in_the_middle_of_the_aisle() -> None:
    assert tick_beyond(aisle_table(x=5.0)) == Status.FAILURE


def test_the_row_ends_ahead_near_the_bed_end() -> None:
    # The 25 deg rays meet the plant lines 0.97 m ahead: past the bed end from x = 9.04 on.
    assert tick_beyond(aisle_table(x=8.9)) == Status.FAILURE
    assert tick_beyond(aisle_table(x=9.3)) == Status.SUCCESS


def test_one_dropout_in_each_window_is_not_a_row_end() -> None:
    table = aisle_table(x=5.0)
    table[25] = table[335] = MAX
    assert tick_beyond(table) == Status.FAILURE


def test_all_or_any_side_window() -> None:
    table = aisle_table(x=5.0)
    table[85:96] = MAX  # the left line is gone beside the robot
    assert tick_beyond(table, angles=[90, 270], spread=2, beyond=1000, require="all") == Status.FAILURE
    assert tick_beyond(table, angles=[90, 270], spread=2, beyond=1000, require="any") == Status.SUCCESS


def test_side_windows_run_off_at_the_bed_end() -> None:
    kwargs = dict(angles=[90, 270], spread=2, beyond=1000, require="any")
    assert tick_beyond(aisle_table(x=9.9), **kwargs) == Status.FAILURE
    assert tick_beyond(aisle_table(x=10.05), **kwargs) == Status.SUCCESS


def test_table_beyond_registers_its_windows_for_lidar_in_to_judge() -> None:
    h = LeafHarness(TableBeyond(angles=[25, 335], spread=5), {keys.LIDAR_WINDOWS: ((88, 89, 90, 91, 92),)})
    assert h.get(keys.LIDAR_WINDOWS) == ((88, 89, 90, 91, 92), tuple(range(20, 31)), tuple(range(330, 341)))
    LeafHarness(TableBeyond(angles=[0], spread=1))  # the first to register
    assert h.get(keys.LIDAR_WINDOWS) == ((359, 0, 1),)


def test_the_headland_mission_judges_every_window_its_leaves_read() -> None:
    from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
    from rowpilot.behaviours.lidar import LidarIn
    from rowpilot.app.runner import Runner
    from rowpilot.trees import TREES_DIR

    runner = Runner(TREES_DIR / "mission_headland.yaml", {"lidar": BufferSource(), "flags": StaticFlags(), "motors": RecordingSink(), "clock": lambda: 0.0})
    runner.tick()
    lidar = next(n for n in runner.root.iterate() if isinstance(n, LidarIn))
    centres = sorted({w[len(w) // 2] for w in lidar._judged.windows})
    # The nine feelers, FOLLOW's 25/335 and RUNOUT's and ENTER's 90/130/230/270.
    assert centres == sorted({130, 90, 35, 12, 0, 348, 325, 270, 230, 25, 335})
    assert len(lidar._judged.windows) == 9 + 2  # 90/130/230/270 at spread 2 are the feelers' own windows


def test_table_beyond_rejects_bad_angles() -> None:
    with pytest.raises(ValueError):
        TableBeyond(angles=[400])
    with pytest.raises(ValueError):
        TableBeyond(angles=[])


# -- FollowLines ------------------------------------------------------------------------

def turning_of(table: np.ndarray, **kwargs) -> float:
    h = LeafHarness(FollowLines(**kwargs), {keys.LIDAR_TABLE: table})
    assert h.tick() == Status.SUCCESS
    return h.get(keys.GOALS).turning


def test_follow_lines_holds_a_centred_aligned_robot_straight() -> None:
    assert turning_of(aisle_table()) == pytest.approx(0.0, abs=0.02)


@pytest.mark.parametrize("y,heading,sign", [(-0.1, 0.0, 1), (0.1, 0.0, -1), (0.0, -10.0, 1), (0.0, 10.0, -1)])
def test_follow_lines_steers_back_to_the_middle(y: float, heading: float, sign: int) -> None:
    # Right of the middle, or pointing right: turn left (positive); and the mirror images.
    assert turning_of(aisle_table(y=y, heading_deg=heading)) * sign > 0.1


def test_follow_lines_still_steers_past_the_bed_end() -> None:
    # At x = 10.1 the lines are only behind the robot; pointing 8 deg left it must turn right.
    assert turning_of(aisle_table(x=10.1, heading_deg=8.0)) < -0.1


def test_follow_lines_with_one_line_uses_the_half_width() -> None:
    table = aisle_table(y=0.0)
    table[181:359] = MAX  # the right line unseen
    assert turning_of(table) == pytest.approx(0.0, abs=0.05)
    table = aisle_table(y=-0.1)
    table[181:359] = MAX
    assert turning_of(table) > 0.1


def test_follow_lines_goes_straight_when_no_line_is_seen() -> None:
    h = LeafHarness(FollowLines(forward=0.5), {keys.LIDAR_TABLE: np.full(360, MAX, dtype=np.int32)})
    h.tick()
    assert h.written[keys.GOALS] == (0.0, 0.5)


def test_follow_lines_rejects_a_bad_band() -> None:
    with pytest.raises(ValueError):
        FollowLines(near=0.9, far=0.8)


# -- ArcGoals -------------------------------------------------------------------------

@pytest.mark.parametrize("next_turn,turning", [(1, -0.165), (-1, 0.165)])
def test_the_arc_turns_towards_the_next_turn(next_turn: int, turning: float) -> None:
    h = LeafHarness(ArcGoals(), {keys.NEXT_TURN: next_turn})
    assert h.tick() == Status.SUCCESS
    assert h.written[keys.GOALS] == pytest.approx((turning, 1.0))


def test_arc_goals_are_checked() -> None:
    with pytest.raises(ValueError):
        ArcGoals(turning=1.5)


# -- PhaseTimer -----------------------------------------------------------------------

class FakeClock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_the_timer_counts_consecutive_ticks_only() -> None:
    clock = FakeClock()
    h = LeafHarness(PhaseTimer(seconds=0.05, max_gap=0.1), {keys.HEADLAND_ELAPSED: 0.0}, bindings={"clock": clock})
    assert h.tick() == Status.FAILURE  # the first tick of a phase starts the count
    for _ in range(4):
        clock.now += 0.01
        assert h.tick() == Status.FAILURE
    assert h.get(keys.HEADLAND_ELAPSED) == pytest.approx(0.04)
    clock.now += 5.0  # another module ran meanwhile: not counted
    assert h.tick() == Status.FAILURE
    assert h.get(keys.HEADLAND_ELAPSED) == pytest.approx(0.04)
    clock.now += 0.01
    assert h.tick() == Status.SUCCESS
    assert h.get(keys.HEADLAND_ELAPSED) == pytest.approx(0.05)


def test_the_timer_restarts_when_the_tree_resets_elapsed() -> None:
    clock = FakeClock()
    h = LeafHarness(PhaseTimer(seconds=1.0), {keys.HEADLAND_ELAPSED: 0.99}, bindings={"clock": clock})
    h.tick()
    clock.now += 0.02
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.HEADLAND_ELAPSED, 0.0)
    clock.now += 0.02
    assert h.tick() == Status.FAILURE


def test_the_timer_needs_a_clock() -> None:
    with pytest.raises(RuntimeError, match="needs a clock bound as 'clock'"):
        LeafHarness(PhaseTimer(), {keys.HEADLAND_ELAPSED: 0.0})
