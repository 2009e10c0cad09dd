"""The headland turn (trees/field_turn.yaml over behaviours/turning.py): into the next aisle's middle, whatever the tank does."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import py_trees
import pytest

from rowpilot.core import keys
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.behaviours.turning import (DriveLane, EnterAisle, LastAisle, OffNextAisle, OuterStart, PassObstacle, PivotTo,
                                         TrackHeadland,
                                         TurnBack)
from rowpilot.core.values import Goals, Help
from rowpilot.estimation.headland import HeadlandMap, HeadlandPose
from rowpilot.estimation.plantlines import AisleFit, Line, PlantLines, aisle, find_lines
from rowpilot.trees import TREES_DIR, load_tree

from tests.support.blackboard import write_initial
from tests.support.field_points import field_lines, seen_in_headland, segment_points

STORAGE = py_trees.blackboard.Blackboard.storage


class Clock:
    t = 0.0

    def __call__(self) -> float:
        return self.t


def turn_tree(tmp_path: Path, aisles: int, done: int, next_turn: int, turned_back: bool = False) -> py_trees.trees.BehaviourTree:
    """FitRows (the one finder) and the field mission's headland turn, started at a row end."""
    p = tmp_path / "turn.yaml"
    p.write_text(textwrap.dedent(f"""
        initial: {{next_turn: {next_turn}, field/aisles: {aisles}, field/aisles_done: {done},
                   field/headland: 1.5, field/lane: 0.5, obstacle/ahead: 9.0, obstacle/blocked: false,
                   field/turned_back: {str(turned_back).lower()}}}
        tree:
          sequence: Turn
          children: [{{leaf: FitRows}}, {{subtree: {TREES_DIR / 'field_turn.yaml'}}}]
        """))
    loaded = load_tree(p)
    write_initial(loaded)
    STORAGE[keys.TURN_PHASE] = "START"  # (the turn file's own initial value is DONE: no turn yet)
    return loaded.behaviour_tree()


def drive_turn(tmp_path: Path, next_turn: int = 1, aisle_width: float = 0.9, bed_width: float = 0.8, beds: int = 7,
               start_aisle: int = 0, skid: float = 1.0, slip: float = 0.0, seconds: float = 90.0, aisles: int = 0,
               done: int = 0, turned_back: bool = False, localiser: tuple | None = None,
               gaps: dict[int, list[tuple[float, float]]] | None = None):
    """Run the turn from 0.5 m past the far bed end of ``start_aisle`` on an ideal unicycle that turns
    ``1/skid`` and drives ``1 - slip`` of what the goals ask; ``localiser`` (pose, lattice) is what the
    localiser says throughout (absent: nothing); ``gaps`` as field_lines'. (phase, x, y, heading deg, phases seen)."""
    lines = field_lines(beds=beds, bed_width=bed_width, aisle=aisle_width, gaps=gaps)
    pitch = aisle_width + bed_width
    x, y, h = 10.5, -start_aisle * pitch, 0.0
    clock = Clock()
    tree = turn_tree(tmp_path, aisles, done, next_turn, turned_back)
    STORAGE[keys.SCAN_POINTS] = segment_points(lines, x, y, 0.0, noise=0.005)
    STORAGE[keys.SCAN_TIME] = 0.0
    STORAGE[keys.GOALS] = Goals(0.0, 0.0)
    if localiser is not None:
        STORAGE[keys.POSE], STORAGE[keys.POSE_LATTICE] = localiser
    tree.setup(clock=clock)
    # The row fit at the row end, as FitRows found it over the aisle just driven.
    pts = STORAGE[keys.SCAN_POINTS]
    STORAGE[keys.ROW_FIT] = aisle(find_lines(pts, 0.0), pts, aisle_width)._replace(width=aisle_width)
    phases = []
    dt = 0.01
    for i in range(int(seconds / dt)):
        tree.tick()
        phase = STORAGE[keys.TURN_PHASE]
        if not phases or phases[-1] != phase:
            phases.append(phase)
        if phase in ("DONE", "END"):
            break
        g = STORAGE[keys.GOALS]
        v, w = g.forward * 0.175 * (1 - slip), g.turning * 1.25 / skid
        x += v * dt * math.cos(h)
        y += v * dt * math.sin(h)
        h += w * dt
        clock.t += dt
        if i % 10 == 9:
            STORAGE[keys.SCAN_POINTS] = segment_points(lines, x, y, math.degrees(h), noise=0.005, seed=i)
            STORAGE[keys.SCAN_TIME] = clock.t
    return phases[-1], x, y, math.degrees(h), phases


@pytest.mark.parametrize("aisle_width", [0.75, 1.10])
@pytest.mark.parametrize("skid,slip", [(1.0, 0.0), (1.5, 0.1)])
def test_it_enters_the_next_aisle_in_its_middle(tmp_path: Path, aisle_width: float, skid: float, slip: float) -> None:
    phase, x, y, heading, phases = drive_turn(tmp_path, aisle_width=aisle_width, skid=skid, slip=slip)
    assert phases == ["PIVOT_OUT", "CROSS", "PIVOT_IN", "ENTER", "DONE"]  # (START is over after the first tick)
    assert x < 10.0  # inside the bed ends
    assert y == pytest.approx(-(aisle_width + 0.8), abs=0.04)  # the next aisle's middle: the pitch was measured
    assert abs(abs(heading) - 180.0) < 5.0


def test_a_left_turn_goes_up_the_field(tmp_path: Path) -> None:
    phase, x, y, heading, _ = drive_turn(tmp_path, next_turn=-1, start_aisle=2)
    assert phase == "DONE" and y == pytest.approx(-1.7, abs=0.04)


def test_after_the_last_aisle_it_reports_the_fields_end_and_stays_near_the_bed_ends(tmp_path: Path) -> None:
    # 7 beds: aisle 5 is the last; beyond it the outer bed. Turned back before: the field is done.
    phase, x, y, _, phases = drive_turn(tmp_path, start_aisle=5, turned_back=True)
    assert phase == "END" and phases[-2] == "CROSS"
    assert 10.0 < x < 11.2 and y > -5 * 1.7 - 0.9  # stopped in the headland before the outer bed's far line


def test_a_field_s_end_it_is_not_sure_of_is_a_call_for_help_never_the_end(tmp_path: Path) -> None:
    from rowpilot.estimation.localiser import Lattice, Pose

    # As above, but the localiser puts the robot 1.5 m out of the bed ends (the turn's frame: 0.5 m), and the
    # bed ends are ragged (every line ends 0.2 m from its neighbours: no three ends agree, so no scan measures
    # them): the lane may not be where the turn thinks, the next aisle's lines may lie beyond its sight.
    localiser = (Pose(11.5, -5 * 1.7, 0.0), Lattice(0.9, 1.7, 0.0, 10.0))
    ragged = {i: [(10.0 - 0.2 * (i % 5), 10.0)] for i in range(14) if i % 5}
    phase, x, y, _, phases = drive_turn(tmp_path, start_aisle=5, turned_back=True, localiser=localiser, seconds=40.0,
                                        gaps=ragged)
    assert phase == "CROSS" and "END" not in phases
    call = STORAGE[keys.HELP]
    assert call is not None and call.reason.startswith("field's end unclear") and STORAGE[keys.TURN_UNCLEAR] is True
    assert STORAGE[keys.GOALS] == Goals(0.0, 0.0)


def test_bed_ends_the_scans_measured_outweigh_a_localiser_that_is_lost(tmp_path: Path) -> None:
    from rowpilot.estimation.localiser import Lattice, Pose

    # The localiser as above (1.5 m out; a curved field's rows carried seed 8's 3.3 m off), but the bed ends are
    # straight: scan after scan the lines' ends agree at the frame's bed ends. The field's end, no call.
    localiser = (Pose(11.5, -5 * 1.7, 0.0), Lattice(0.9, 1.7, 0.0, 10.0))
    phase, *_ = drive_turn(tmp_path, start_aisle=5, turned_back=True, localiser=localiser, seconds=40.0)
    assert phase == "END" and STORAGE.get(keys.HELP) is None


@pytest.mark.parametrize("done,aisle", [(1, 4), (3, 2)])
def test_at_the_field_s_end_on_the_first_side_it_turns_back_past_the_aisles_done(tmp_path: Path, done: int,
                                                                                  aisle: int) -> None:
    # Started in aisle 5 - done + 1, it picked up to aisle 5 (the last): the next is beyond the start aisle.
    phase, x, y, heading, phases = drive_turn(tmp_path, start_aisle=5, done=done, seconds=150.0)
    assert phases == ["PIVOT_OUT", "CROSS", "PIVOT_OUT", "CROSS", "PIVOT_IN", "ENTER", "DONE"]
    assert x < 10.0 and y == pytest.approx(-aisle * 1.7, abs=0.05) and abs(abs(heading) - 180.0) < 5.0
    assert STORAGE[keys.TURNED_BACK] is True and STORAGE[keys.NEXT_TURN] == -1  # the sweep goes the other way


def test_the_first_turn_from_an_outer_aisle_says_there_is_nothing_to_turn_back_for(tmp_path: Path) -> None:
    drive_turn(tmp_path, start_aisle=0, done=1)  # aisle 0: the outer bed only beyond it the other way
    assert STORAGE[keys.TURNED_BACK] is True
    drive_turn(tmp_path, start_aisle=2, done=1)  # aisle 2: beds the other way
    assert STORAGE[keys.TURNED_BACK] is False


def test_an_outer_start_takes_the_outer_bed_seen_and_open_ground_beyond_it_never_nothing_seen() -> None:
    # The first turn, to the right (-c): the start aisle's own lines at +-0.45, the far side is +c.
    seen = turn_map()._replace(lines=(-1.25, -0.45, 0.45, 1.25), open_behind=12)
    h = LeafHarness(OuterStart(), {keys.TURN_MAP: seen, keys.AISLES_DONE: 1})
    assert h.tick() == Status.SUCCESS  # the outer bed's far line, open ground beyond it scan after scan
    h.set_key(keys.TURN_MAP, seen._replace(open_behind=3))
    assert h.tick() == Status.FAILURE  # too few looks: no evidence, it turns back at the field's end
    h.set_key(keys.TURN_MAP, seen._replace(lines=(-1.25, -0.45, 0.45), open_behind=0))
    assert h.tick() == Status.FAILURE  # nothing seen the other way is no evidence (seeds 7 and 18 stopped so)
    h.set_key(keys.TURN_MAP, seen._replace(lines=(-1.25, -0.45, 0.45, 1.1, 1.48)))
    assert h.tick() == Status.FAILURE  # two lines beyond: more than the outer bed
    h.set_key(keys.TURN_MAP, seen)
    h.set_key(keys.AISLES_DONE, 2)
    assert h.tick() == Status.FAILURE  # only the first turn judges it


def test_at_the_end_turn_back_says_why_the_mission_ends() -> None:
    h = LeafHarness(TurnBack(), {keys.AISLES_DONE: 4, keys.TURNED_BACK: False, keys.NEXT_TURN: 1})
    assert h.tick() == Status.SUCCESS and h.get(keys.TURN_BACK) == 3 and h.get(keys.NEXT_TURN) == -1
    assert h.tick() == Status.FAILURE  # back at the end with no aisle done since: the trip back found none
    assert h.get(keys.FIELD_END).startswith("the trip back found no aisle beyond the start aisle")
    h.set_key(keys.AISLES_DONE, 7)
    assert h.tick() == Status.FAILURE and h.get(keys.FIELD_END) == "the field's end on both sides, 7 aisles"
    outer = LeafHarness(TurnBack(), {keys.AISLES_DONE: 6, keys.TURNED_BACK: True, keys.NEXT_TURN: 1})
    assert outer.tick() == Status.FAILURE  # OuterStart set turned_back: the start aisle an outer one
    assert "the start aisle an outer one" in outer.get(keys.FIELD_END)


def test_a_skip_kept_at_a_put_back_is_the_next_turn_s_once() -> None:
    fit = AisleFit(0.0, 0.45, -0.45, -0.3, -0.3, 40, 0.9)  # both lines ended behind the robot
    h = LeafHarness(TrackHeadland(), {keys.TURN_PHASE: "START", keys.ROW_FIT: fit, keys.NEXT_TURN: -1,
                                      keys.TURN_SKIP: 3}, bindings={"clock": Clock()})
    assert h.tick() == Status.SUCCESS
    assert h.get(keys.TURN_MAP).skip == 3 and h.get(keys.TURN_SKIP) is None  # applied, and cleared
    h.tick()  # the next turn's start: nothing kept, nothing passed over
    assert h.get(keys.TURN_MAP).skip == 0


def test_after_the_field_s_end_called_for_aisles_left_the_row_end_of_the_last_is_the_field_s_end(tmp_path: Path) -> None:
    # Real field 100: put in the aisle left at the field's end, it turned at that aisle's end into the
    # aisles done and picked two again before its time ran out.
    from rowpilot.estimation.across import Across
    from rowpilot.estimation.localiser import Lattice

    def first_phase(visited: frozenset[int]) -> str:
        tree = turn_tree(tmp_path, 0, 5, 1)
        lines = tuple(v / 1.7 for k in range(3) for v in (-k * 1.7 + 0.45, -k * 1.7 - 0.45))
        STORAGE.update({keys.FIELD_END_CHECKED: True, keys.FIELD_ACROSS: Across(lines, visited),
                        keys.POSE_LATTICE: Lattice(0.9, 1.7, 0.0, 10.0), keys.SCAN_POINTS: np.zeros((2, 0)),
                        keys.SCAN_TIME: 0.0, keys.GOALS: Goals(0.0, 0.0), keys.ROW_FIT: None})
        tree.setup(clock=Clock())
        tree.tick()
        return STORAGE[keys.TURN_PHASE]

    assert first_phase(frozenset({0, 1, 2})) == "END"
    assert STORAGE[keys.FIELD_END] == "every aisle seen picked, the ones left after the call too"
    assert first_phase(frozenset({0, 2})) == "PIVOT_OUT"  # aisle 1 still left: on


def test_a_given_number_of_aisles_ends_the_field_without_turning(tmp_path: Path) -> None:
    phase, x, y, _, phases = drive_turn(tmp_path, aisles=3, done=3)
    assert phases == ["END"] and (x, y) == (10.5, 0.0)


# --- the phases' leaves, one at a time -------------------------------------------------------------

def turn_map(target: float | None = -1.7, side: int = -1, started: float = 0.0) -> HeadlandMap:
    return HeadlandMap(side, 0.9, (-2.15, -1.25, -0.45, 0.45), target, True, -2.15, started)


def _scan(t: float) -> PlantLines:
    """A scan's lines, found at clock time ``t`` (what the pivot reads of them is the time)."""
    return PlantLines(0.0, (Line(0.45, 40, -2.0, 0.0),), t, True)


def test_a_pivot_faces_along_the_headland_once_a_scan_confirms_it_and_creeps_on_when_blocked_with_room() -> None:
    clock = Clock()
    bb = {keys.TURN_POSE: HeadlandPose(0.5, 0.0, 0.0), keys.TURN_MAP: turn_map(), keys.OBSTACLE_BLOCKED: False,
          keys.OBSTACLE_AHEAD: math.inf, keys.ROW_LINES: _scan(0.0), keys.HELP: None}
    h = LeafHarness(PivotTo(to="along", creep=0.5), bb, bindings={"clock": clock})
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS).turning < 0 and h.get(keys.GOALS).forward == 0.0  # right
    h.set_key(keys.OBSTACLE_BLOCKED, True)
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS) == Goals(0.0, 0.5)
    h.set_key(keys.TURN_POSE, HeadlandPose(0.8, 0.0, -0.5))  # crept 0.3 m on: its place now
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS) == Goals(0.0, 0.5)
    h.set_key(keys.OBSTACLE_BLOCKED, False)
    clock.t = 3.0
    h.set_key(keys.TURN_POSE, HeadlandPose(0.8, 0.0, -math.pi / 2 + 0.01))
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS) == Goals(0.0, 0.0)  # faced by dead reckoning
    clock.t = 3.4
    h.set_key(keys.ROW_LINES, _scan(3.3))  # a scan made after it stood confirms it
    assert h.tick() == Status.SUCCESS and h.get(keys.GOALS) == Goals(0.0, 0.0)
    into = LeafHarness(PivotTo(to="into"), {**bb, keys.TURN_POSE: HeadlandPose(0.5, -1.7, -math.pi / 2)},
                       bindings={"clock": clock})
    assert into.tick() == Status.RUNNING and into.get(keys.GOALS).turning < 0  # on to -pi: right again


def test_a_blocked_pivot_facing_the_beds_backs_out_into_the_headland() -> None:
    # Real field 176: a turn back pivots from facing along the lane one way to the other, through facing
    # the beds; held by ragged bed ends 0.57 m from the lane, it crept on, nearer them, and stood there.
    clock = Clock()
    bb = {keys.TURN_POSE: HeadlandPose(0.57, -0.3, math.radians(-106.0)), keys.TURN_MAP: turn_map(side=1),
          keys.OBSTACLE_BLOCKED: True, keys.OBSTACLE_AHEAD: math.inf, keys.ROW_LINES: _scan(0.0), keys.HELP: None}
    h = LeafHarness(PivotTo(to="along", creep=0.5), bb, bindings={"clock": clock})
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS) == Goals(0.0, -0.5)
    assert h.leaf.feedback_message == "blocked: backing out"
    h.set_key(keys.OBSTACLE_AHEAD, 0.2)  # (what lies ahead does not matter: it backs)
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS) == Goals(0.0, -0.5)
    h.set_key(keys.TURN_POSE, HeadlandPose(0.57, -0.3, math.radians(-60.0)))  # facing out, no room ahead
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS).forward == 0.0  # waits for the pivot's way
    h.set_key(keys.OBSTACLE_BLOCKED, False)
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS).turning > 0 and h.get(keys.GOALS).forward == 0.0


def test_a_blocked_pivot_creeps_on_for_creep_s_before_it_is_tried_again() -> None:
    # Real field 83: tried again every other tick, the pivot's one turning tick left the treads' speeds
    # apart and the ramps never evened them out between a stop and a creep: the straight creep turned the
    # robot 40 degrees into the crate beside the aisle's mouth.
    clock = Clock()
    bb = {keys.TURN_POSE: HeadlandPose(0.5, 0.0, 0.0), keys.TURN_MAP: turn_map(), keys.OBSTACLE_BLOCKED: True,
          keys.OBSTACLE_AHEAD: math.inf, keys.ROW_LINES: _scan(0.0), keys.HELP: None}
    h = LeafHarness(PivotTo(to="along", creep=0.5, creep_s=1.0), bb, bindings={"clock": clock})
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS) == Goals(0.0, 0.5)
    h.set_key(keys.OBSTACLE_BLOCKED, False)  # the creep itself is clear
    for t in (0.01, 0.5, 0.99):
        clock.t = t
        assert h.tick() == Status.RUNNING and h.get(keys.GOALS) == Goals(0.0, 0.5), t
    clock.t = 1.01
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS).turning < 0 and h.get(keys.GOALS).forward == 0.0
    h.set_key(keys.OBSTACLE_BLOCKED, True)  # held again: another creep_s
    clock.t = 1.02
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS) == Goals(0.0, 0.5)
    h.set_key(keys.OBSTACLE_BLOCKED, False)
    h.set_key(keys.OBSTACLE_AHEAD, 0.2)  # no room ahead now: the creep ends, the pivot is tried
    clock.t = 1.5
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS).turning < 0


def test_a_pivot_not_ticked_while_another_module_held_the_robot_starts_afresh_not_slid() -> None:
    # Real field 21: the recovery's call for help (a crate in the pivot's sweep) held the robot 60 s; the
    # pivot, ticked again once the crate was taken away, counted those 60 s against its patience and
    # called "slid" on the spot.
    clock = Clock()
    bb = {keys.TURN_POSE: HeadlandPose(0.33, -1.7, math.radians(-158.0)), keys.TURN_MAP: turn_map(),
          keys.OBSTACLE_BLOCKED: False, keys.OBSTACLE_AHEAD: math.inf, keys.ROW_LINES: _scan(0.0), keys.HELP: None}
    h = LeafHarness(PivotTo(to="into"), bb, bindings={"clock": clock})
    for k in range(5):
        clock.t = 0.1 * k
        assert h.tick() == Status.RUNNING
    clock.t = 60.0  # the recovery's call, answered: ticked again
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS).turning != 0.0
    # Counting the gap (resume_after longer than it), the same ticks end in "slid".
    clock2 = Clock()
    h2 = LeafHarness(PivotTo(to="into", resume_after=100.0), dict(bb), bindings={"clock": clock2})
    for k in range(5):
        clock2.t = 0.1 * k
        assert h2.tick() == Status.RUNNING
    clock2.t = 60.0
    assert h2.tick() == Status.FAILURE and h2.leaf.feedback_message.startswith("slid")


def _points(s: float, c: float, psi: float, seed: int = 0) -> np.ndarray:
    """What the LIDAR sees of plants 0.15 m apart from (s, c, psi) in the headland frame (the bed ends at x = 10)."""
    return segment_points(field_lines(), 10.0 + s, c, math.degrees(psi), step=0.15, reach=4.0, noise=0.005, seed=seed)


def test_a_pivot_that_slides_from_its_place_fails_until_the_call_is_answered() -> None:
    clock = Clock()
    bb = {keys.TURN_POSE: HeadlandPose(0.5, 0.0, 0.0), keys.TURN_MAP: turn_map(), keys.OBSTACLE_BLOCKED: False,
          keys.OBSTACLE_AHEAD: math.inf, keys.ROW_LINES: _scan(0.0), keys.HELP: None,
          keys.SCAN_POINTS: _points(0.5, 0.0, 0.0), keys.SCAN_TIME: 0.0}
    h = LeafHarness(PivotTo(to="along", slide=0.3), bb, bindings={"clock": clock})
    assert h.tick() == Status.RUNNING
    # The headland pose jumps 0.2 m (a re-fit of the lines): the scans show no motion, it turns on.
    h.set_key(keys.TURN_POSE, HeadlandPose(0.3, 0.0, -0.1))
    for k in range(5):
        clock.t = 0.1 * (k + 1)
        h.set_key(keys.SCAN_POINTS, _points(0.5, 0.0, -0.1, seed=k))
        h.set_key(keys.SCAN_TIME, clock.t)
        assert h.tick() == Status.RUNNING and h.get(keys.GOALS).turning < 0 and h.get(keys.GOALS).forward == 0.0

    def slide_to(c: float, psi: float, t: float) -> Status:
        """Scans, 0.1 s apart, of the robot sliding down (-c) to ``c``, turning to ``psi``, ticked at 50 Hz (a
        scan every 5 ticks: its match is spread over them, PivotTo's match_steps); the status it ends on."""
        status = Status.INVALID
        for k in range(5):
            h.set_key(keys.TURN_POSE, HeadlandPose(0.5, c, psi))
            h.set_key(keys.SCAN_POINTS, _points(0.5, c * (k + 1) / 5 + last[0] * (4 - k) / 5, psi, seed=k))
            h.set_key(keys.SCAN_TIME, t + 0.1 * k)
            for j in range(5):
                clock.t = t + 0.1 * k + 0.02 * j
                status = h.tick()
                if status != Status.RUNNING:
                    last[0] = c
                    return status
        last[0] = c
        return status

    last = [0.0]
    assert slide_to(-0.06, -0.7, 2.0) == Status.RUNNING
    assert slide_to(-0.12, -0.7, 2.5) == Status.RUNNING and h.get(keys.GOALS).forward < 0  # backing up the slope
    for i, c in enumerate((-0.18, -0.24, -0.3)):
        assert slide_to(c, -0.9, 3.0 + 0.5 * i) == Status.RUNNING
    assert slide_to(-0.36, -0.9, 4.5) == Status.FAILURE and h.get(keys.GOALS) == Goals(0.0, 0.0)
    assert h.leaf.feedback_message.startswith("slid 0.3")  # the drift the scans measured
    h.set_key(keys.HELP, Help("the pivot slid", 0.0, 0.0, 0, 4.0))  # the tree's call
    clock.t = 10.0
    assert h.tick() == Status.FAILURE  # stays failed while the call stands
    h.set_key(keys.HELP, None)  # answered: the robot put back, it pivots afresh from where it is
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS).turning < 0


def test_the_lane_is_driven_to_the_next_aisle_s_middle() -> None:
    h = LeafHarness(DriveLane(), {keys.TURN_POSE: HeadlandPose(0.5, -0.5, -math.pi / 2), keys.TURN_MAP: turn_map(),
                                  keys.TURN_LANE: 0.5}, bindings={"clock": Clock()})
    assert h.tick() == Status.RUNNING and h.get(keys.GOALS).forward == pytest.approx(0.8)
    h.set_key(keys.TURN_POSE, HeadlandPose(0.5, -1.695, -math.pi / 2))
    assert h.tick() == Status.SUCCESS and h.get(keys.GOALS) == Goals(0.0, 0.0)
    h.set_key(keys.TURN_MAP, turn_map(target=None))
    assert h.tick() == Status.RUNNING  # no next aisle planned: it looks on along the lane, slowly
    assert h.get(keys.GOALS).forward == pytest.approx(0.4) and abs(h.get(keys.GOALS).turning) < 0.05


def test_the_lane_s_heading_is_the_same_whatever_whole_turns_the_frame_s_psi_holds() -> None:
    # A turn back pivots from facing one way along the lane to the other through facing the beds: psi
    # ends at 3/2 pi, not -pi/2 (the frame's psi is dead reckoning's, not wrapped). DriveLane turned a
    # whole turn the other way, into the bed ends (MuJoCo terrain_across_6 seed 0).
    for turns in (-1, 0, 1):
        h = LeafHarness(DriveLane(), {keys.TURN_POSE: HeadlandPose(0.5, -0.5, -math.pi / 2 - 0.1 + turns * math.tau),
                                      keys.TURN_MAP: turn_map(), keys.TURN_LANE: 0.5}, bindings={"clock": Clock()})
        assert h.tick() == Status.RUNNING
        g = h.get(keys.GOALS)
        assert g.forward == pytest.approx(0.8) and 0 < g.turning < 0.3  # on along the lane, 0.1 rad left


def test_a_pivot_back_to_the_lane_held_by_an_obstacle_creeps_on_along_the_lane_then_tries_again() -> None:
    # Real field 21: 0.22 m inside its lane between a bed end and a crate, facing along the lane; the
    # pivot back out was held (the crate in its sweep) while the way straight on was clear: it stood
    # till a call for help.
    clock = Clock()
    h = LeafHarness(DriveLane(creep=0.4, creep_s=1.0), {
        keys.TURN_POSE: HeadlandPose(0.28, -0.5, -math.pi / 2), keys.TURN_MAP: turn_map(), keys.TURN_LANE: 0.5,
        keys.OBSTACLE_BLOCKED: False}, bindings={"clock": clock})
    h.tick()
    pivot = h.get(keys.GOALS)
    assert pivot.forward == 0.0 and pivot.turning != 0.0  # 0.66 rad off the heading wanted: a pivot
    h.set_key(keys.OBSTACLE_BLOCKED, True)  # ObstacleStop held it
    clock.t = 0.1
    h.tick()
    assert h.get(keys.GOALS) == Goals(0.0, 0.4) and "creeping on" in h.leaf.feedback_message
    h.set_key(keys.OBSTACLE_BLOCKED, False)  # creeping, nothing held: on till creep_s is up
    clock.t = 0.9
    h.tick()
    assert h.get(keys.GOALS) == Goals(0.0, 0.4)
    clock.t = 1.2
    h.tick()
    assert h.get(keys.GOALS) == pivot  # then the pivot again
    # Facing the beds (not along the lane), a held pivot waits: creeping on would drive into them.
    h.set_key(keys.TURN_POSE, HeadlandPose(0.28, -0.5, -math.pi))
    h.set_key(keys.OBSTACLE_BLOCKED, True)
    clock.t = 5.0
    h.tick()
    assert h.get(keys.GOALS).forward == 0.0


def test_an_obstacle_on_the_lane_is_passed_on_the_open_side_and_the_lane_kept_till_past() -> None:
    # Turning right along the lane (0.5 m out): a crate 0.6 m on, 0.3-0.7 m out of the bed ends.
    crate = [(s, -1.1 - 0.02 * k) for s in (0.3, 0.5, 0.7) for k in range(6)]
    pose = HeadlandPose(0.5, -0.5, -math.pi / 2)  # facing -c: ahead is -c, left is +s
    points = np.array([[pose.c - c for s, c in crate], [s - pose.s for s, c in crate]])
    bb = {keys.TURN_POSE: pose, keys.TURN_MAP: turn_map(), keys.SCAN_POINTS: points, keys.SCAN_TIME: 1.0,
          keys.OBSTACLE_AHEAD: 0.3, keys.FIELD_HEADLAND: 1.5, keys.FIELD_LANE: 0.5}
    h = LeafHarness(PassObstacle(), bb)
    h.tick()
    assert h.get(keys.TURN_LANE) == pytest.approx(0.7 + 0.25 + 0.15)  # beyond the crate's outer side
    h.set_key(keys.TURN_POSE, HeadlandPose(1.1, -1.5, -math.pi / 2))
    h.tick()
    assert h.get(keys.TURN_LANE) > 1.0  # still passing
    h.set_key(keys.TURN_POSE, HeadlandPose(1.1, -1.7, -math.pi / 2))
    h.tick()
    assert h.get(keys.TURN_LANE) == 0.5  # past its far side: the usual lane


def last_aisle(end_votes: int = 3) -> tuple[LeafHarness, Clock]:
    clock = Clock()
    missing = turn_map(target=None)._replace(found=False, last=-0.45)
    h = LeafHarness(LastAisle(end_votes=end_votes), {keys.TURN_POSE: HeadlandPose(0.5, -0.6, -math.pi / 2),
                                                     keys.TURN_MAP: missing, keys.SCAN_TIME: 0.0},
                    bindings={"clock": clock})
    return h, clock


def scan(h: LeafHarness, clock: Clock, t: float, c: float) -> Status:
    """One new scan at clock time ``t``, the robot ``c`` m across in the headland frame (moving along it: -c)."""
    clock.t = t
    h.set_key(keys.SCAN_TIME, t)
    h.set_key(keys.TURN_POSE, HeadlandPose(0.5, c, -math.pi / 2))
    return h.tick()


def test_the_field_s_end_takes_scan_after_scan_without_a_next_aisle_in_sight() -> None:
    h, clock = last_aisle()
    results = [scan(h, clock, 0.01 * k, -0.6 - 0.02 * k) for k in range(5)]  # driving on along the lane
    # The first scan starts the count; each after it, 2 cm on, votes.
    assert results == [Status.FAILURE, Status.FAILURE, Status.FAILURE, Status.SUCCESS, Status.SUCCESS]
    assert scan(h, clock, 1.0, -0.8) == Status.FAILURE  # a gap: another phase ran; the count starts again


def test_a_scan_counts_only_once_the_robot_has_moved_along_the_headland() -> None:
    h, clock = last_aisle()
    # Standing (pivoting towards its lane, held): scan after scan, nothing new seen, no vote.
    assert [scan(h, clock, 0.01 * k, -0.6) for k in range(40)] == [Status.FAILURE] * 40
    # Jitter of the pose's correction, a few mm either way, is no move either.
    assert [scan(h, clock, 0.4 + 0.01 * k, -0.6 + 0.004 * (-1) ** k) for k in range(10)] == [Status.FAILURE] * 10
    # Nor is moving back, away from the next aisle (the turn side is -c).
    assert [scan(h, clock, 0.5 + 0.01 * k, -0.6 + 0.02 * k) for k in range(5)] == [Status.FAILURE] * 5
    # Moving on towards the next aisle: ground seen before (back to -0.6) gives no vote; beyond it, one
    # vote per step, the end after three.
    moving = [scan(h, clock, 0.6 + 0.01 * k, c) for k, c in enumerate((-0.55, -0.6, -0.612, -0.624, -0.636))]
    assert moving == [Status.FAILURE] * 4 + [Status.SUCCESS]


def test_plant_points_where_the_next_aisle_s_lines_would_end_start_the_count_again() -> None:
    # Dense plants seen end on from the headland: one plant at the bed ends, 1 m beyond the last line (at
    # -0.45) on the turn side, too few points for a line; the field goes on, so no scan votes for its end.
    def with_points(where: list[tuple[float, float]]) -> list[Status]:
        h, clock = last_aisle()
        out = []
        for k in range(6):
            pose = HeadlandPose(0.5, -0.6 - 0.02 * k, -math.pi / 2)  # facing -c: ahead is -c, left is +s
            h.set_key(keys.SCAN_POINTS, np.array([[pose.c - c for s, c in where], [s - pose.s for s, c in where]]))
            out.append(scan(h, clock, 0.01 * k, pose.c))
        return out

    assert with_points([(0.05, -1.45)]) == [Status.FAILURE] * 6
    assert with_points([(-1.2, -1.45)]) == [Status.FAILURE] * 6  # a ragged end, 1.2 m into the beds
    # The last bed's own plants (0.2 and 0.5 m beyond the last line), and a crate out in the headland, are no next aisle.
    assert with_points([(0.05, -0.65), (0.0, -0.95), (1.2, -1.45)]) == [Status.FAILURE] * 3 + [Status.SUCCESS] * 3


def test_slow_motion_votes_once_per_step_travelled_not_once_per_scan() -> None:
    h, clock = last_aisle(end_votes=3)
    # 4 mm a scan: a vote every third scan (0.01 m a vote); three votes take nine scans after the first.
    results = [scan(h, clock, 0.01 * k, -0.6 - 0.004 * (k + 1)) for k in range(10)]
    assert results[:9] == [Status.FAILURE] * 9 and results[9] == Status.SUCCESS


def test_the_field_s_end_is_unsure_when_the_frame_and_the_localiser_disagree_or_the_view_is_blocked() -> None:
    from rowpilot.behaviours.turning import EndClear
    from rowpilot.estimation.localiser import Lattice, Pose

    missing = turn_map(target=None)._replace(found=False, last=-1.25)
    pose = HeadlandPose(0.5, -0.6, -math.pi / 2)  # facing -c: ahead is -c, left is +s
    lattice = Lattice(0.9, 1.7, -0.4, 20.0)
    bb = {keys.TURN_POSE: pose, keys.TURN_MAP: missing, keys.SCAN_POINTS: np.zeros((2, 0)), keys.FIELD_LANE: 0.5,
          keys.POSE: Pose(20.5, -3.4, -math.pi / 2), keys.POSE_LATTICE: lattice}
    h = LeafHarness(EndClear(), bb)
    assert h.tick() == Status.SUCCESS  # 0.5 m out by both, nothing in the headland: sure
    h.set_key(keys.POSE, Pose(21.5, -3.4, -math.pi / 2))  # the localiser: 1.5 m out, the lane not where the turn thinks
    assert h.tick() == Status.FAILURE and "bed ends" in h.leaf.feedback_message
    h.set_key(keys.POSE, Pose(20.5, -3.4, -math.pi / 2))
    crate = [(s, -1.0 - 0.02 * k) for s in (0.6, 0.8) for k in range(6)]  # in the headland, 0.4-0.5 m on
    h.set_key(keys.SCAN_POINTS, np.array([[pose.c - c for s, c in crate], [s - pose.s for s, c in crate]]))
    assert h.tick() == Status.FAILURE and "view" in h.leaf.feedback_message
    h.set_key(keys.SCAN_POINTS, np.zeros((2, 0)))
    h.set_key(keys.POSE_LATTICE, Lattice(0.9, 1.7, None, None))  # no bed end known: the frame's word
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.TURN_MAP, missing._replace(doubtful=True))  # ... unless the row's two line ends disagreed
    assert h.tick() == Status.FAILURE
    h.set_key(keys.TURN_MAP, missing._replace(doubtful=True, ends_seen=3))  # ... and no scan measured the bed ends
    assert h.tick() == Status.SUCCESS
    # Bed ends that three scans of the turn measured (their lines' ends agreeing) outweigh a localiser that
    # disagrees (a curved field's rows carry its dead-reckoned x metres off); two scans do not.
    h.set_key(keys.POSE_LATTICE, lattice)
    h.set_key(keys.POSE, Pose(17.2, -3.4, -math.pi / 2))  # 2.8 m inside the beds, by the localiser
    h.set_key(keys.TURN_MAP, missing._replace(ends_seen=2))
    assert h.tick() == Status.FAILURE and "bed ends" in h.leaf.feedback_message
    h.set_key(keys.TURN_MAP, missing._replace(ends_seen=3))
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.SCAN_POINTS, np.array([[pose.c - c for s, c in crate], [s - pose.s for s, c in crate]]))
    assert h.tick() == Status.FAILURE and "view" in h.leaf.feedback_message  # measured ends, but the view blocked
    h.set_key(keys.SCAN_POINTS, np.zeros((2, 0)))
    h.set_key(keys.TURN_MAP, missing._replace(ends_seen=3, more=True))
    assert h.tick() == Status.FAILURE and "earlier turn" in h.leaf.feedback_message


def entering(pose_c_error: float, blocked: bool = False, heading_deg: float = 180.0) -> LeafHarness:
    """EnterAisle at aisle 1's mouth (far headland, 0.25 m out, on its middle, facing it), whose pose is
    ``pose_c_error`` m off across; the row fit from the true pose."""
    x, y = 10.25, -1.7
    pts = segment_points(field_lines(), x, y, heading_deg, noise=0.003)
    fit = aisle(find_lines(pts, math.radians(180.0 - heading_deg)), pts, 0.9)
    pose = HeadlandPose(0.25, -1.7 + pose_c_error, math.radians(heading_deg) - 2 * math.pi)
    return LeafHarness(EnterAisle(), {keys.TURN_POSE: pose, keys.TURN_MAP: turn_map(), keys.ROW_FIT: fit,
                                      keys.OBSTACLE_BLOCKED: blocked, keys.FIELD_LANE: 0.5})


def test_at_the_aisle_mouth_it_steers_on_the_plant_lines_not_on_a_pose_that_is_off() -> None:
    h = entering(pose_c_error=0.15)
    assert h.tick() == Status.RUNNING
    g = h.get(keys.GOALS)
    # The pose alone asks a hard turn (5.6 rad/s per m: 0.84 rad/s); the lines say it is on the middle, facing it.
    assert g.forward > 0 and abs(g.turning) < 0.1


def test_entering_steers_the_same_whatever_whole_turns_the_frame_s_psi_holds() -> None:
    goals = []
    for turns in (-1, 0, 1):
        h = entering(pose_c_error=0.0, heading_deg=176.0)
        h.set_key(keys.ROW_FIT, None)  # on the pose alone
        h.set_key(keys.TURN_POSE, h.get(keys.TURN_POSE)._replace(psi=math.radians(176.0) + turns * math.tau))
        assert h.tick() == Status.RUNNING
        goals.append(h.get(keys.GOALS))
    assert goals[1].forward > 0 and 0 < goals[1].turning < 0.2  # 4 deg short of facing it: a little left
    for g in (goals[0], goals[2]):
        assert g.forward == goals[1].forward and g.turning == pytest.approx(goals[1].turning, abs=1e-9)


def test_stopped_at_the_mouth_it_faces_the_aisle_then_backs_off_and_tries_again() -> None:
    h = entering(pose_c_error=0.0, blocked=True, heading_deg=172.0)  # askew; ObstacleStop stopped the way in
    leaf = h.leaf
    h.tick()
    g = h.get(keys.GOALS)
    assert leaf.feedback_message == "face" and g.forward == 0.0 and g.turning > 0  # 8 degrees short of 180: left
    h.tick()  # the turn on the spot was stopped too
    assert leaf.feedback_message == "back" and h.get(keys.GOALS).forward < 0
    h.set_key(keys.TURN_POSE, h.get(keys.TURN_POSE)._replace(s=0.5))  # backed out to the lane
    h.set_key(keys.OBSTACLE_BLOCKED, False)
    h.tick()
    assert leaf.feedback_message == "face" and h.get(keys.GOALS).forward == 0.0
    leaf.initialise()  # a new ENTER: driving in again
    assert leaf._mode == "drive"


def test_off_the_next_aisle_once_the_map_re_plans_it_a_pitch_along_the_lane() -> None:
    # Real field 100: pivoting in at the next aisle's middle, a line seen in its mouth made the map's
    # next aisle the one beyond; ENTER steered for it 2 m across and circled for 550 s.
    h = LeafHarness(OffNextAisle(), {keys.TURN_POSE: HeadlandPose(0.47, -1.65, math.pi), keys.TURN_MAP: turn_map()})
    assert h.tick() == Status.FAILURE  # 0.05 m off: in front of it
    h.set_key(keys.TURN_MAP, turn_map(target=-3.4))
    assert h.tick() == Status.SUCCESS and "1.75 m on along the lane" in h.leaf.feedback_message
    # Re-planned behind the robot (real field 15): DriveLane is done at a middle it passed, so back to the
    # lane would come straight back, tick after tick; the entry steers for it.
    h.set_key(keys.TURN_MAP, turn_map(target=-0.85))
    assert h.tick() == Status.FAILURE
    h.set_key(keys.TURN_MAP, turn_map(target=None))
    assert h.tick() == Status.FAILURE
    with pytest.raises(ValueError):
        OffNextAisle(widths=0.0)


def test_entering_on_the_pose_a_target_a_pitch_away_is_approached_at_most_60_degrees_off() -> None:
    h = entering(pose_c_error=1.75, heading_deg=180.0 + 80.0)  # turned 80 degrees towards the target (left)
    h.set_key(keys.ROW_FIT, None)
    h.tick()
    assert h.get(keys.GOALS).turning < 0  # back towards the aisle's way: 60 degrees is the steepest
    h = entering(pose_c_error=1.75, heading_deg=180.0 + 40.0)
    h.set_key(keys.ROW_FIT, None)
    h.tick()
    assert h.get(keys.GOALS).turning > 0  # short of 60 degrees: on towards it


def test_near_the_next_aisle_the_lane_ends_where_the_pivot_into_it_has_room() -> None:
    # Turning right (-c) to the aisle whose middle is at c = -1.7: its bed ends at s = 0, a crate's inner face
    # 0.9 m out of them across the aisle's middle and its left half (a pivot on the 0.5 m lane would touch it).
    target = -1.7
    sc = [(s, c) for c in (target - 0.45, target + 0.45) for s in np.arange(-1.0, 0.001, 0.05)]
    sc += [(0.9, c) for c in np.arange(target - 0.02, target + 0.35, 0.02)]

    def seen_from(pose: HeadlandPose) -> np.ndarray:
        return seen_in_headland(np.array([p[0] for p in sc]), np.array([p[1] for p in sc]), *pose)

    far = HeadlandPose(0.5, -0.2, -math.pi / 2)  # 1.5 m before the aisle: the lane as planned
    bb = {keys.TURN_POSE: far, keys.TURN_MAP: turn_map(target=target), keys.SCAN_POINTS: seen_from(far),
          keys.SCAN_TIME: 1.0, keys.FIELD_HEADLAND: 2.0, keys.FIELD_LANE: 0.5}
    h = LeafHarness(PassObstacle(), bb)
    h.tick()
    assert h.get(keys.TURN_LANE) == 0.5
    near = HeadlandPose(0.5, -0.9, -math.pi / 2)  # 0.8 m before it
    h.set_key(keys.TURN_POSE, near)
    h.set_key(keys.SCAN_POINTS, seen_from(near))
    h.set_key(keys.SCAN_TIME, 1.1)
    h.tick()
    assert 0.35 <= h.get(keys.TURN_LANE) < 0.5 and "where it has room" in h.leaf.feedback_message
    chosen = h.get(keys.TURN_LANE)
    # The crate gone (taken away, or a scan's noise): the place chosen stays while it is clear, no flapping.
    crate = sc[-19:]
    del sc[-19:]
    h.set_key(keys.SCAN_POINTS, seen_from(near))
    h.set_key(keys.SCAN_TIME, 1.2)
    h.tick()
    assert h.get(keys.TURN_LANE) == chosen
    # A turn without the crate: the usual lane to the end.
    h3 = LeafHarness(PassObstacle(), dict(bb, **{keys.TURN_POSE: near, keys.SCAN_POINTS: seen_from(near)}))
    h3.tick()
    assert h3.get(keys.TURN_LANE) == 0.5
    sc += crate
    # Planning switched off: the lane as planned, crate or not.
    h2 = LeafHarness(PassObstacle(place_within=0.0), dict(bb, **{keys.TURN_POSE: near, keys.SCAN_POINTS: seen_from(near)}))
    h2.tick()
    assert h2.get(keys.TURN_LANE) == 0.5
