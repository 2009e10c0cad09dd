"""StuckTimer: how long the robot has been stopped by an obstacle without getting on."""

from __future__ import annotations

import math

import pytest

import numpy as np

from rowpilot.estimation.recovery import StuckTimer, squeeze_target

HERE = (5.0, 0.0)


def test_not_stopped_is_not_stuck() -> None:
    t = StuckTimer()
    assert [t.update(s, False, HERE, False, math.inf) for s in (0.0, 1.0, 2.0)] == [0.0, 0.0, 0.0]


def test_an_episode_lasts_from_the_first_stop_through_the_recovery_s_own_manoeuvres() -> None:
    t = StuckTimer(progress=1.0, free_s=10.0)
    assert t.update(10.0, True, HERE, False, 0.1) == 0.0
    assert t.update(15.0, True, HERE, False, 0.1) == 5.0
    # backing off 0.3 m, not stopped for 3 s: still the same episode
    assert t.update(18.0, False, (4.7, 0.0), False, 0.4) == 8.0
    assert t.update(20.0, True, HERE, False, 0.1) == 10.0


def test_getting_on_ends_it_far_enough_from_where_it_stopped_or_free_long_enough() -> None:
    t = StuckTimer(progress=1.0, free_s=10.0)
    t.update(0.0, True, HERE, False, 0.1)
    assert t.update(2.0, False, (6.1, 0.0), False, 3.0) == 0.0  # got past: 1.1 m on
    t.update(3.0, True, HERE, False, 0.1)
    assert t.update(12.0, False, HERE, False, 0.1) == 9.0
    assert t.update(13.5, False, HERE, False, 0.1) == 0.0  # not stopped for 10.5 s


def test_a_call_standing_keeps_it_until_answered_or_the_path_ahead_is_clear_again() -> None:
    t = StuckTimer(clear=1.0)
    t.update(0.0, True, HERE, False, 0.1)
    assert t.update(45.0, False, HERE, True, 0.1) == 45.0
    assert t.update(100.0, False, HERE, True, 0.1) == 100.0  # standing, motors stopped: never "free"
    assert t.update(101.0, False, HERE, True, 2.0) == 101.0  # what stood ahead is gone ...
    assert t.update(101.5, False, HERE, True, 2.0) == 101.5
    assert t.update(102.0, False, HERE, True, 2.0) == 0.0  # ... and stayed gone for clear_s (1 s)
    t.update(200.0, True, HERE, False, 0.1)
    t.update(250.0, False, HERE, True, 0.1)
    assert t.update(251.0, False, HERE, False, 0.1) == 0.0  # the call answered: afresh


def test_one_clear_scan_while_a_call_stands_is_not_the_cause_gone() -> None:
    """Seed 130: a canopy grazing the footprint's margin, left out of one noisy scan in ten; each such scan
    ended the call, the robot drove 5 cm, was stopped again and called again 45 s later, eight times."""
    t = StuckTimer(clear=1.0, clear_s=1.0)
    t.update(0.0, True, HERE, False, 0.05)
    t.update(45.0, False, HERE, True, 0.05)
    now = 45.0
    for k in range(200):  # 20 s of scans, every tenth clear
        now = round(now + 0.1, 6)
        assert t.update(now, False, HERE, True, math.inf if k % 10 == 0 else 0.05) == pytest.approx(now)
    for k in range(10):
        now = round(now + 0.1, 6)
        assert t.update(now, False, HERE, True, math.inf) > 0.0  # clear for 0.1 s to 0.9 s: still standing
    assert t.update(round(now + 0.1, 6), False, HERE, True, math.inf) == 0.0  # clear for 1 s on end: gone


def test_it_needs_positive_limits() -> None:
    with pytest.raises(ValueError):
        StuckTimer(progress=0.0)


def test_stuck_says_an_episode_is_under_way_and_none_means_update_changes_nothing_unblocked() -> None:
    """Stuck skips its reads while neither blocked nor stuck: then update() must return 0 and keep no state."""
    t = StuckTimer(progress=1.0, free_s=10.0)
    assert not t.stuck
    assert t.update(0.0, False, (0.0, 0.0), True, 0.1) == 0.0 and not t.stuck  # whatever the rest says
    assert t.update(1.0, True, (0.0, 0.0), False, 0.5) == 0.0 and t.stuck
    assert t.update(3.0, False, (0.0, 0.0), False, 0.5) == 2.0 and t.stuck  # unblocked, still stuck
    assert t.update(14.0, False, (0.0, 0.0), False, 0.5) == 0.0 and not t.stuck  # free for 10 s: got on


def _aisle_with(*clumps: tuple[float, float]) -> np.ndarray:
    """Plant lines at y = +-0.45 from x = -1 to 3 (every 5 cm), and clump points at (x, y)."""
    xs = np.arange(-1.0, 3.0, 0.05)
    pts = [(x, 0.45) for x in xs] + [(x, -0.45) for x in xs] + list(clumps)
    return np.array(pts).T


def test_squeezing_past_canopy_from_one_side_keeps_the_margin_from_it() -> None:
    # canopy 0.6 m ahead reaching to y 0.28 from the left line: the centre at most 0.28 - 0.25 - 0.05
    got = squeeze_target(_aisle_with((0.6, 0.30), (0.62, 0.28)), 0.45, -0.45, 0.0, 0.3, 0.25)
    assert got is not None
    target, far = got
    assert target == pytest.approx(-0.02) and far == pytest.approx(0.62)
    right = squeeze_target(_aisle_with((0.6, -0.26)), 0.45, -0.45, 0.0, 0.3, 0.25)
    assert right is not None and right[0] == pytest.approx(0.04)  # from the right: move left


def test_no_room_in_the_middle_or_from_both_sides_and_nothing_to_pass_with_the_aisle_clear() -> None:
    assert squeeze_target(_aisle_with((0.6, 0.05), (0.6, -0.05)), 0.45, -0.45, 0.0, 0.3, 0.25) is None  # a person
    assert squeeze_target(_aisle_with((0.6, 0.2), (0.7, -0.2)), 0.45, -0.45, 0.0, 0.3, 0.25) is None
    # too wide a robot for the aisle itself
    assert squeeze_target(_aisle_with((0.6, 0.30)), 0.45, -0.45, 0.0, 0.3, 0.42) is None
    # nothing inside the corridor ahead: only the lines (and canopy level with them, within the noise)
    assert squeeze_target(_aisle_with((0.6, 0.43)), 0.45, -0.45, 0.0, 0.3, 0.25) is None


def test_what_stands_past_the_bed_ends_is_the_headland_turn_s_to_pass() -> None:
    # the lines end 0.5 m ahead; a crate 0.7 m ahead, in the headland lane beside the aisle's mouth
    pts = _aisle_with((0.7, 0.3), (0.75, 0.28))
    assert squeeze_target(pts, 0.45, -0.45, 0.0, 0.3, 0.25) is not None
    assert squeeze_target(pts, 0.45, -0.45, 0.0, 0.3, 0.25, ends=0.5) is None
