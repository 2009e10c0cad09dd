"""The one freshness rule: fresh angles, fresh windows (a strict majority), a fresh full turn."""

from __future__ import annotations

import numpy as np
import pytest

from rowpilot.core.freshness import FreshTurn, WindowSet, fresh_mask, needed_angles, window, window_needs


def test_an_angle_is_fresh_within_stale_after_and_everything_is_fresh_without_a_clock() -> None:
    stamps = np.array([float("-inf"), 0.0, 0.5, 1.0])
    assert fresh_mask(stamps, 1.0, 0.5).tolist() == [False, False, True, True]
    assert fresh_mask(stamps, None).all()


def test_turn_coverage_rounds_up_exactly_once() -> None:
    # 0.55 * 360 is 198.00000000000003 in floating point: still 198 angles, not 199.
    assert [needed_angles(c) for c in (0.55, 0.9, 1.0, 1 / 360)] == [198, 324, 360, 1]
    with pytest.raises(ValueError, match="turn_coverage"):
        needed_angles(0.0)


def test_windows_wrap_and_need_a_strict_majority() -> None:
    assert window(0, 2) == (358, 359, 0, 1, 2)
    assert [window_needs(n) for n in (1, 2, 5, 11)] == [1, 2, 3, 6]


def test_a_window_is_stale_when_its_fresh_angles_are_no_majority() -> None:
    stamps = np.full(360, 10.0)
    ws = WindowSet([window(90, 2), window(270, 5)])
    assert ws.stale(stamps, 10.2, 0.5) == []
    stamps[[89, 91]] = 9.0  # two of five old: still fresh
    assert ws.stale(stamps, 10.2, 0.5) == []
    stamps[90] = 9.0  # three of five: stale
    assert ws.stale(stamps, 10.2, 0.5) == [0]
    stamps[265:270] = 9.0  # five of eleven old: still fresh
    assert ws.stale(stamps, 10.2, 0.5) == [0]
    stamps[270] = 9.0  # six of eleven: stale
    assert ws.stale(stamps, 10.2, 0.5) == [0, 1]
    assert ws.stale(stamps, 10.6, 0.5) == [0, 1]


def test_a_window_set_adds_each_window_once() -> None:
    ws = WindowSet([window(25, 5)])
    ws.add([window(25, 5), window(335, 5)])
    assert len(ws.windows) == 2


def test_a_fresh_turn_counts_only_angles_refreshed_since_the_fault_and_fresh_now() -> None:
    turn = FreshTurn(coverage=0.5, stale_after=0.5)
    stamps = np.full(360, 1.0)
    turn.restart(1.0)  # the fault was raised at 1.0: the data of that moment does not count
    assert turn.count(stamps, 1.1) == 0
    stamps[:179] = 1.2
    assert not turn.complete(stamps, 1.3)
    stamps[179] = 1.25
    assert turn.complete(stamps, 1.3)
    assert not turn.complete(stamps, 1.71)  # no longer fresh


def test_fresh_until_is_the_last_moment_every_window_is_fresh() -> None:
    rng = np.random.default_rng(1)
    ws = WindowSet([window(a, 2) for a in (0, 35, 90)] + [window(25, 5)])
    for _ in range(50):
        stamps = rng.uniform(0.0, 1.0, 360)
        until = ws.fresh_until(stamps, 0.5)
        assert ws.stale(stamps, until, 0.5) == []
        assert ws.stale(stamps, until + 1e-9, 0.5) != []  # and not a nanosecond more


def _numpy_judgement(windows: list[tuple[int, ...]], stamps: np.ndarray, now: float, stale_after: float
                     ) -> tuple[list[int], float]:
    """The numpy formulation WindowSet's typed loops replaced: per window size, counts and np.partition."""
    stale: list[int] = []
    until = float("inf")
    for n in sorted({len(w) for w in windows}):
        at = np.array([i for i, w in enumerate(windows) if len(w) == n], dtype=np.intp)
        idx = np.array([windows[i] for i in at], dtype=np.intp)
        need = window_needs(n)
        stale += at[np.count_nonzero((now - stamps[idx]) <= stale_after, axis=1) < need].tolist()
        kth = np.partition(stamps[idx], n - need, axis=1)[:, n - need]
        until = min(until, float(kth.min()) + stale_after)
    return sorted(stale), float(np.nextafter(until, -np.inf))


def test_the_judgement_is_the_numpy_formulation_bit_for_bit() -> None:
    rng = np.random.default_rng(7)
    windows = [window(a, 2) for a in (0, 35, 90, 200)] + [window(25, 5), window(300, 1)]
    ws = WindowSet(windows)
    for _ in range(300):
        stamps = rng.uniform(0.0, 1.0, 360)
        stamps[rng.integers(0, 360, 40)] = -np.inf  # never seen, or voided by a stall
        now = float(rng.uniform(0.4, 1.6))
        stale, until = _numpy_judgement(ws.windows, stamps, now, 0.5)
        assert ws.stale(stamps, now, 0.5) == stale
        assert ws.fresh_until(stamps, 0.5) == until
    assert WindowSet().fresh_until(np.zeros(360), 0.5) == _numpy_judgement([], np.zeros(360), 0.0, 0.5)[1]
