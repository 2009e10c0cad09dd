"""HeadlandTurn: closed loop on the plant lines, into the next aisle's middle, whatever the tank does."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.core import keys
from rowpilot.behaviours.rows import fit_rows
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.behaviours.turning import HeadlandTurn, find_lines
from rowpilot.core.values import Goals

from tests.support.field_points import field_lines, segment_points


class Clock:
    t = 0.0

    def __call__(self) -> float:
        return self.t


def drive_turn(next_turn: int = 1, aisle: float = 0.9, bed_width: float = 0.8, beds: int = 7, start_aisle: int = 0,
               skid: float = 1.0, slip: float = 0.0, seconds: float = 90.0, aisles: int = 0, done: int = 0):
    """Run the turn from 0.5 m past the far bed end of ``start_aisle`` on an ideal unicycle that turns
    ``1/skid`` and drives ``1 - slip`` of what the goals ask. (status, x, y, heading deg, phases seen)."""
    lines = field_lines(beds=beds, bed_width=bed_width, aisle=aisle)
    pitch = aisle + bed_width
    x, y, h = 10.5, -start_aisle * pitch, 0.0
    clock = Clock()
    pts = segment_points(lines, x, y, 0.0, noise=0.005)
    fit = fit_rows(pts, aisle)._replace(width=aisle)
    harness = LeafHarness(HeadlandTurn(), {
        keys.SCAN_POINTS: pts, keys.SCAN_TIME: 0.0, keys.ROW_FIT: fit, keys.NEXT_TURN: next_turn,
        keys.TURN_PHASE: "START", keys.GOALS: Goals(0.0, 0.0), keys.FIELD_AISLES: aisles,
        keys.AISLES_DONE: done, keys.FIELD_HEADLAND: 1.5, keys.OBSTACLE_AHEAD: math.inf}, bindings={"clock": clock})
    phases = []
    dt = 0.01
    status = Status.RUNNING
    for i in range(int(seconds / dt)):
        status = harness.tick()
        phase = harness.get(keys.TURN_PHASE)
        if not phases or phases[-1] != phase:
            phases.append(phase)
        if status != Status.RUNNING:
            break
        g = harness.get(keys.GOALS)
        v, w = g.forward * 0.175 * (1 - slip), g.turning * 1.25 / skid
        x += v * dt * math.cos(h)
        y += v * dt * math.sin(h)
        h += w * dt
        clock.t += dt
        if i % 10 == 9:
            harness.set_key(keys.SCAN_POINTS, segment_points(lines, x, y, math.degrees(h), noise=0.005, seed=i))
            harness.set_key(keys.SCAN_TIME, clock.t)
    return status, x, y, math.degrees(h), phases


@pytest.mark.parametrize("aisle", [0.75, 1.10])
@pytest.mark.parametrize("skid,slip", [(1.0, 0.0), (1.5, 0.1)])
def test_it_enters_the_next_aisle_in_its_middle(aisle: float, skid: float, slip: float) -> None:
    status, x, y, heading, phases = drive_turn(aisle=aisle, skid=skid, slip=slip)
    assert status == Status.SUCCESS
    assert phases == ["PIVOT_OUT", "CROSS", "PIVOT_IN", "ENTER", "DONE"]
    assert x < 10.0  # inside the bed ends
    assert y == pytest.approx(-(aisle + 0.8), abs=0.04)  # the next aisle's middle: the pitch was measured
    assert abs(abs(heading) - 180.0) < 5.0


def test_a_left_turn_goes_up_the_field() -> None:
    status, x, y, heading, _ = drive_turn(next_turn=-1, start_aisle=2)
    assert status == Status.SUCCESS and y == pytest.approx(-1.7, abs=0.04)


def test_after_the_last_aisle_it_reports_the_fields_end_and_stays_near_the_bed_ends() -> None:
    status, x, y, _, phases = drive_turn(start_aisle=5)  # 7 beds: aisle 5 is the last; beyond it the outer bed
    assert status == Status.FAILURE and phases[-1] == "END"
    assert 10.0 < x < 11.2 and y > -5 * 1.7 - 0.9  # stopped in the headland before the outer bed's far line


def test_a_given_number_of_aisles_ends_the_field_without_turning() -> None:
    status, x, y, _, phases = drive_turn(aisles=3, done=3)
    assert status == Status.FAILURE and phases == ["END"] and (x, y) == (10.5, 0.0)


def test_find_lines_separates_plant_lines() -> None:
    rng = np.random.default_rng(0)
    c = np.concatenate([rng.normal(m, 0.01, 40) for m in (-1.25, -0.45, 0.45, 1.25)])
    assert find_lines(c) == pytest.approx([-1.25, -0.45, 0.45, 1.25], abs=0.01)


def entering(pose_c_error: float, blocked: bool = False, heading_deg: float = 180.0):
    """A HeadlandTurn in ENTER at aisle 1's mouth (far headland, 0.25 m out, on its middle, facing it), whose
    pose puts it ``pose_c_error`` m off across; the row fit from the true pose. (leaf, harness)."""
    lines = field_lines()
    x, y = 10.25, -1.7
    pts = segment_points(lines, x, y, heading_deg, noise=0.003)
    leaf = HeadlandTurn()
    harness = LeafHarness(leaf, {
        keys.SCAN_POINTS: pts, keys.SCAN_TIME: 0.0, keys.ROW_FIT: fit_rows(pts, 0.9), keys.NEXT_TURN: 1,
        keys.TURN_PHASE: "ENTER", keys.GOALS: Goals(0.0, 0.0), keys.FIELD_AISLES: 0, keys.AISLES_DONE: 1,
        keys.FIELD_HEADLAND: 1.5, keys.OBSTACLE_AHEAD: math.inf, keys.OBSTACLE_BLOCKED: blocked},
        bindings={"clock": Clock()})
    # The headland frame of the turn from aisle 0 (s out of the bed ends, c left of aisle 0's middle).
    leaf.side, leaf.target, leaf.width = -1, -1.7, 0.9
    leaf.s, leaf.c, leaf.psi = 0.25, -1.7 + pose_c_error, math.radians(heading_deg) - 2 * math.pi
    leaf._scan_t = 0.0  # this scan is corrected for already
    return leaf, harness


def test_at_the_aisle_mouth_it_steers_on_the_plant_lines_not_on_a_pose_that_is_off() -> None:
    _, h = entering(pose_c_error=0.15)
    h.tick()
    g = h.get(keys.GOALS)
    # The pose alone asks a hard turn (5.6 rad/s per m: 0.84 rad/s); the lines say it is on the middle, facing it.
    assert g.forward > 0 and abs(g.turning) < 0.1


def test_stopped_at_the_mouth_it_faces_the_aisle_then_backs_off_and_tries_again() -> None:
    leaf, h = entering(pose_c_error=0.0, blocked=True, heading_deg=172.0)  # askew; ObstacleStop stopped the way in
    h.tick()
    g = h.get(keys.GOALS)
    assert leaf._enter_mode == "face" and g.forward == 0.0 and g.turning > 0  # 8 degrees short of 180: turns left
    h.tick()  # the turn on the spot was stopped too
    assert leaf._enter_mode == "back" and h.get(keys.GOALS).forward < 0
    leaf.s = leaf.lane  # backed out to the lane
    h.set_key(keys.OBSTACLE_BLOCKED, False)
    h.tick()
    assert leaf._enter_mode == "face" and h.get(keys.GOALS).forward == 0.0


@pytest.mark.parametrize("crate", [False, True])
def test_the_next_aisle_is_the_first_corridor_wide_enough_for_one(crate: bool) -> None:
    # The map across the headland, turning right (c < 0) out of an aisle 0.9 m wide between beds 0.8 m
    # wide: own lines +-0.45, the next aisle between -1.25 and -2.15, the bed beyond to -2.95.
    leaf = HeadlandTurn()
    leaf.side, leaf.width = -1, 0.9
    leaf.map = [-2.95, -2.15, -1.25, -0.45, 0.45]
    if crate:
        # nav_crate_headland, seed 1: a crate by the next bed's end shows two sides 0.3 m apart
        # (and hides the bed's edge); the next aisle is still the corridor beyond them, not half a
        # width past the crate's near side (-1.22), where the turn once stood for good.
        leaf.map = [-2.94, -2.13, -1.07, -0.77, -0.46, 0.42]
    assert leaf._plan(judge_end=False) is None
    assert leaf.target == pytest.approx(-1.6 if crate else -1.7, abs=0.01)
