"""The go_home_episodes metric on synthetic trails (no simulation)."""

from __future__ import annotations

import pytest

from rowpilot.sim.metrics import GoHomeEpisodes, summary_text

HOME = (-1.0, 0.0)
DT = 0.01


class Trail:
    """Feed a GoHomeEpisodes tick by tick: drive, stand, switch modules and flags."""

    def __init__(self) -> None:
        self.m = GoHomeEpisodes(HOME)
        self.t = 0.0
        self.x, self.y, self.h = 3.0, 0.0, 0.0
        self.module = "Picking"
        self.flags: frozenset[str] = frozenset()

    def run(self, seconds: float, vx: float = 0.0, vy: float = 0.0, turn: float = 0.0,
            aisle: int | None = 0, last: int | None = 0) -> None:
        for _ in range(int(round(seconds / DT))):
            self.t += DT
            self.x += vx * DT
            self.y += vy * DT
            self.h += turn * DT
            self.m.update(self.t, self.x, self.y, self.h, self.module, self.flags, aisle, last)


def test_an_episode_that_stops_at_home_and_resumes_in_its_aisle() -> None:
    tr = Trail()
    tr.run(2.0, vx=0.17)
    tr.flags, tr.module = frozenset({"basketFull"}), "GoHome"
    start = tr.t + DT
    tr.run(20.0, vx=-0.17)  # reverse out towards home: x 3.34 -> -0.06
    tr.run(5.0, vx=-0.17, aisle=None)  # on to x = -0.91 in the headland
    arrived = tr.t
    tr.run(10.0, aisle=None)  # stands 9 cm from home while the flag is raised
    tr.flags = frozenset()
    tr.run(1.0, turn=0.5, aisle=None)  # leaves (turning in place is moving)
    tr.run(4.0, vx=0.2)
    tr.module = "Picking"
    tr.run(1.0, vx=0.17)
    (e,) = tr.m.to_json()
    assert e["flag"] == "basketFull" and e["start_s"] == pytest.approx(start)
    assert e["arrived_s"] == pytest.approx(arrived, abs=0.015)
    assert e["stop_error_m"] == pytest.approx(0.09, abs=0.002)
    assert e["left_s"] == pytest.approx(arrived + 10.0 + DT, abs=0.015)
    assert e["flag_cleared_s"] == pytest.approx(arrived + 10.0 + DT, abs=0.015)
    assert e["from_aisle"] == 0 and e["resumed_aisle"] == 0 and e["resumed_in_aisle_left"]


def test_moving_when_the_flag_clears_is_never_stopped_at_home() -> None:
    tr = Trail()
    tr.flags, tr.module = frozenset({"goHomeRequest"}), "GoHome"
    tr.run(5.0, vx=-0.17)
    tr.run(0.3)  # a short pause (an obstacle, a look) is not a stop at home
    tr.run(2.0, vx=-0.17)
    tr.flags = frozenset()
    tr.run(2.0, vx=0.17)
    (e,) = tr.m.to_json()
    assert e["flag"] == "goHomeRequest" and e["arrived_s"] is None and e["stop_error_m"] is None
    assert e["left_s"] is None and e["resumed_s"] is None and e["resumed_aisle"] is None


def test_idle_inside_an_episode_does_not_end_it_and_a_wrong_aisle_shows() -> None:
    tr = Trail()
    tr.flags, tr.module = frozenset({"batteryLow"}), "GoHome"
    tr.run(3.0, vx=-0.17)
    tr.module = "Idle"  # the arm is busy for a moment
    tr.run(1.0)
    tr.module = "GoHome"
    tr.run(3.0, vx=-0.17, aisle=None)
    tr.flags = frozenset()
    tr.run(6.0, vy=-0.3, aisle=None)
    tr.module = "Picking"
    tr.run(1.0, vx=0.17, aisle=1, last=1)
    (e,) = tr.m.to_json()
    assert e["arrived_s"] is None  # it was moving when the flag cleared
    assert e["from_aisle"] == 0 and e["resumed_aisle"] == 1 and not e["resumed_in_aisle_left"]


def test_a_flag_that_never_clears_is_judged_at_the_end_and_episodes_are_separate() -> None:
    tr = Trail()
    for flag in ("basketFull", "batteryLow"):
        tr.module, tr.flags = "GoHome", frozenset({flag})
        tr.run(2.0, vx=-0.2)
        tr.run(2.0)
        if flag == "basketFull":
            tr.flags = frozenset()
            tr.run(1.0, vx=0.2)
            tr.module = "Picking"
            tr.run(1.0, vx=0.2)
    tr.m.finish(tr.t)
    first, second = tr.m.to_json()
    assert first["flag"] == "basketFull" and first["arrived_s"] is not None and first["left_s"] is not None
    assert second["flag"] == "batteryLow" and second["arrived_s"] == pytest.approx(tr.t - 2.0, abs=0.015)
    assert second["left_s"] is None and second["resumed_s"] is None


def minimal_result() -> dict:
    """A metrics result with nothing in it but what summary_text needs."""
    return {"aisle_runs": [], "aisles_completed": 0, "aisles": 6, "headland_turns": [], "headland_turns_completed": 0,
            "headland_turns_attempted": 0, "collisions": 0, "min_clearance_cm": 10.0, "min_clearance_in_aisles_cm": 10.0,
            "cross_track_cm": {"rms": None, "max": None}, "cross_track_interior_cm": {"rms": None, "max": None},
            "heading_error_deg": {"rms": None, "max": None}, "heading_error_interior_deg": {"rms": None, "max": None},
            "distance_m": 0.2, "rows_picked": 0, "module_seconds": {}, "go_home": None, "left_field": None,
            "final_pose": {"x": 2.8, "y": 0.0, "heading_deg": 0.0, "region": "aisle 0"}, "sim_time": 2.0,
            "wall_time": None}


def test_the_summary_prints_each_episode() -> None:
    tr = Trail()
    tr.module, tr.flags = "GoHome", frozenset({"basketFull"})
    tr.run(1.0, vx=-0.2)
    tr.run(1.0)
    tr.m.finish(tr.t)
    text = summary_text({**minimal_result(), "go_home_episodes": tr.m.to_json()})
    assert "go-home episode 1      basketFull at 0 s: never reached home: stood still 3.8 m from it from 1 s, still there; " \
           "not resumed" in text


def test_an_episode_that_never_left_its_spot_claims_no_resume() -> None:
    """The original's GoHome, pinned against a plant line: the basket clears and Picking runs again where the
    robot stands. No trip home and back took place, so no resume is claimed (issue 23)."""
    tr = Trail()
    tr.run(2.0, vx=0.17)
    tr.flags, tr.module = frozenset({"basketFull"}), "GoHome"
    tr.run(30.0, vx=0.001)  # pinned: 3 cm in 30 s of pushing
    tr.flags = frozenset()
    tr.run(1.0)
    tr.module = "Picking"
    ended = tr.t + DT
    tr.run(5.0)
    (e,) = tr.m.to_json()
    assert e["resumed_s"] is None and e["resumed_aisle"] is None and not e["resumed_in_aisle_left"]
    assert e["ended_s"] == pytest.approx(ended) and e["ended_by"] == "Picking" and e["farthest_m"] < 0.05
    text = summary_text({**minimal_result(), "go_home_episodes": tr.m.to_json()})
    assert "not resumed: it never got 0.5 m from where GoHome took over (at most 0.03 m); Picking ran again" in text
