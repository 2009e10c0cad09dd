"""The headland frame (estimation/headland.py): where a turn starts, what it remembers, what hides the next aisle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rowpilot.estimation.headland import HeadlandFrame, HeadlandPose, beyond_bed_ends, open_beyond, plan_lane, view_blocked
from rowpilot.estimation.localiser import Lattice
from rowpilot.estimation.plantlines import AisleFit, Line, PlantLines


def row_end(left_end: float, right_end: float) -> AisleFit:
    """The row fit at a row end: both lines behind the robot (their ends at negative x), on its middle."""
    return AisleFit(0.0, 0.45, -0.45, left_end, right_end, 0, 0.9)


def test_with_the_line_ends_agreeing_the_frame_starts_at_their_bed_end() -> None:
    f = HeadlandFrame()
    f.start(row_end(-0.5, -0.55), next_turn=1, lane=0.5, now=0.0, beyond=1.5)
    assert f.s == pytest.approx(0.5) and not f.map.doubtful  # the localiser's word is not needed


def test_line_ends_that_disagree_are_settled_by_the_localiser_s_bed_end() -> None:
    # A crate over the bed end in line with the left line carries it on a metre: which end is the bed end?
    f = HeadlandFrame()
    f.start(row_end(-0.5, -1.5), next_turn=1, lane=0.5, now=0.0, beyond=1.4)
    assert f.s == pytest.approx(1.5) and f.map.doubtful  # the right line's end: 1.5 m out, as the localiser says
    # A gap ended the right line early: the localiser agrees with the farther end.
    f.start(row_end(-0.5, -1.5), next_turn=1, lane=0.5, now=0.0, beyond=0.6)
    assert f.s == pytest.approx(0.5)
    # No bed end known here: the farther end (gaps are the commoner), and the frame says it was a choice.
    f.start(row_end(-0.5, -1.5), next_turn=1, lane=0.5, now=0.0, beyond=None)
    assert f.s == pytest.approx(0.5) and f.map.doubtful


def test_beyond_the_bed_ends_is_measured_from_the_nearest_known_one() -> None:
    lattice = Lattice(0.9, 1.7, -0.4, 36.5)
    assert beyond_bed_ends((37.0, -3.0, -1.6), lattice) == pytest.approx(0.5)  # facing along the headland: by x
    assert beyond_bed_ends((-2.0, -3.0, math.pi), lattice) == pytest.approx(1.6)
    assert beyond_bed_ends((37.0, 0.0, 0.0), Lattice(0.9, 1.7, -0.4, None)) is None  # the far side not seen yet
    assert beyond_bed_ends(None, lattice) is None


def test_lines_seen_in_an_earlier_turn_show_an_aisle_beyond_what_this_turn_sees() -> None:
    f = HeadlandFrame()
    # Turn 1, at the far side (driving +x, rows heading 0), turning left (+c, +y): lines out to y = 4.2.
    f.start(row_end(-0.5, -0.5), next_turn=-1, lane=0.5, now=0.0)
    f.lines = [-0.45, 0.45, 1.25, 2.15, 3.0, 4.2]
    f.plan()
    f.remember((36.0, 0.0, 0.0))
    assert f.seen == pytest.approx([-0.45, 0.45, 1.25, 2.15, 3.0, 4.2])
    # Turn 2, at the start side, in the aisle at y = 1.7 driving -x (its +c is -y), turning right (-c, +y):
    # this turn has seen only its own aisle's lines and the bed's far edge (y 2.15 -> c -0.45, y 3.0 -> c -1.3).
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=10.0)
    f.lines = [-1.3, -0.45, 0.45]
    f.plan()
    assert f.target is not None and not f.found  # no next aisle whole in this turn's map
    f.remember((-1.0, 1.7, math.pi))
    assert f.map.more  # turn 1 saw y = 4.2: the next aisle's far line, 1.2 m beyond the bed's far edge
    # At the true field's end nothing was seen beyond: no such evidence.
    g = HeadlandFrame()
    g.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=0.0)
    g.lines = [-1.3, -0.45, 0.45]
    g.plan()
    g.remember((-1.0, 1.7, math.pi))
    assert not g.map.more


def test_remembered_lines_beyond_the_aisle_s_own_show_an_aisle_only_an_aisle_s_width_apart() -> None:
    # MuJoCo terrain_bumps_4 seed 0: crossing the headland over bumps, a scan laid on a raised bed's top saw
    # a line along bed 0's middle; with bed 0's far edge that made two lines beyond the start aisle's own,
    # "an aisle beyond", and the field's end after the trip back was unsure (a call for help).
    f = HeadlandFrame()
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=0.0)  # driving +x in aisle 0, turning right
    f.lines = [0.85, 1.25, -0.45, 0.45]  # ... and the bed-top line at y 0.85 (turn 1 faced +x: c is y)
    f.plan()
    f.remember((10.0, 0.0, 0.0))
    f.start(row_end(-0.5, -0.5), next_turn=-1, lane=0.5, now=10.0)  # back in aisle 0, driving +x, turning left
    f.lines = [-0.45, 0.45]
    f.plan()
    assert f.lines_beyond((-1.0, 0.0, 0.0)) == []  # 0.4 m apart: no aisle
    f.seen.append(2.15)  # the next aisle's far line as well: 0.9 m beyond the bed's far edge, an aisle
    assert f.lines_beyond((-1.0, 0.0, 0.0)) == pytest.approx([1.25, 2.15])
    # Past a bed's far edge one line beyond tells an aisle, but only an aisle's width beyond: the same
    # seed's trip back ended with the bed-top line (y 0.85) the last line seen, and bed 0's far edge
    # (y 1.25) 0.4 m beyond it read as the next aisle's far line.
    f.seen.remove(2.15)
    f.lines = [-0.45, 0.45, 0.85]
    f.plan()
    assert f.map.last == pytest.approx(0.85) and f.lines_beyond((-1.0, 0.0, 0.0)) == []
    f.seen.append(1.55)  # 0.7 m beyond: an aisle (the narrowest shipped fields' is 0.75 m)
    assert f.lines_beyond((-1.0, 0.0, 0.0)) == pytest.approx([1.55])


def test_remembered_lines_beyond_give_way_to_scans_that_see_open_ground_where_they_would_end() -> None:
    f = HeadlandFrame()
    # Turn 1 saw lines out to y = 4.2 (as above); a localiser that slid across by half a pitch between turns
    # places lines as wrongly as that, where the field has none.
    f.start(row_end(-0.5, -0.5), next_turn=-1, lane=0.5, now=0.0)
    f.lines = [-0.45, 0.45, 1.25, 2.15, 3.0, 4.2]
    f.plan()
    f.remember((36.0, 0.0, 0.0))
    # Turn 2 (as above: driving -x, its +c is -y, turning right, -c), 0.5 m out and 1 m along its lane: the
    # remembered y = 4.2 would end at c = -2.5, 1.2 m beyond the bed's far edge (c = -1.3), 1.7 m away.
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=10.0)
    f.s, f.c, f.psi = 0.5, -1.0, 0.0
    f.lines = [-1.3, -0.45, 0.45]
    f.plan()
    estimate = (-1.0, 2.7, math.pi)
    assert f.lines_beyond(estimate) == pytest.approx([-2.5])
    pose = f.pose
    for _ in range(2):
        f.remember(estimate, frame_points(pose, []))
        assert f.map.more  # two open scans are not yet enough
    f.remember(estimate, frame_points(pose, []))
    assert not f.map.more  # three in a row: the scans outweigh the memory
    plants = [(-0.05 - 0.1 * k, -2.45) for k in range(6)]  # a plant line there after all: the memory holds again
    f.remember(estimate, frame_points(pose, plants))
    assert f.map.more
    f.remember(estimate, frame_points(pose, [(-0.3 - 0.1 * k, -1.3) for k in range(6)]))  # the bed's own line: open
    assert f.map.more and f.more_open == 1
    # Out of sight (the robot 2.5 m back along the lane) a scan cannot tell: it neither counts nor resets.
    f.c = 1.5
    far = (-1.0, 2.7 - 2.5, math.pi)
    for _ in range(4):
        f.remember(far, frame_points(f.pose, []))
    assert f.map.more and f.more_open == 1
    f.c = -1.0
    f.remember(estimate)  # no scan points given: no evidence either way
    assert f.map.more and f.more_open == 1


def test_remembered_lines_keep_their_place_when_the_localiser_learns_a_pitch() -> None:
    # The localiser puts aisle j at y = -j * pitch and scales y with each pitch it learns (learn_pitch): a line
    # remembered in metres slides by y times the change. The field: aisles 1.7 m apart and 0.9 m wide, aisle 5
    # the last, its outer bed's far line 1.25 m beyond its middle (terrain_bumps_4 in MuJoCo, seed 0, 649 s).
    f = HeadlandFrame()
    # Turn 1, far side, in aisle 4 driving +x, turning right (-c, -y), the localiser's pitch 1.64: y -6.56.
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=0.0)
    f.lines = [-2.95, -2.15, -1.25, -0.45, 0.45]  # out to the field's last line (bed 6's far edge, c -2.95)
    f.plan()
    f.remember((36.0, -4 * 1.64, 0.0), pitch=1.64)
    # Turn 2, start side, in the last aisle driving -x (its +c is -y), turning left (+c); the pitch learnt is
    # 1.58 now (aisle 5 at y -7.9), and this turn sees its own lines and the bed's far edge: the field's end.
    f.start(row_end(-0.5, -0.5), next_turn=-1, lane=0.5, now=10.0)
    f.lines = [-0.45, 0.45, 1.25]
    f.plan()
    estimate = (-1.0, -5 * 1.58, math.pi)
    assert f.lines_beyond(estimate, pitch=1.58) == []
    f.remember(estimate, pitch=1.58)
    assert not f.map.more  # turn 1's last line is this turn's: no aisle beyond
    # Kept in metres (y -9.51 as seen), that line would lie 0.36 m beyond this turn's last: an aisle not there.
    metres = HeadlandFrame()
    metres.start(row_end(-0.5, -0.5), next_turn=-1, lane=0.5, now=10.0)
    metres.lines, metres.seen = [-0.45, 0.45, 1.25], [m * 1.64 for m in f.seen]
    metres.plan()
    assert metres.lines_beyond(estimate) == []  # 0.36 m is no aisle's width: refused on that count too
    metres.min_aisle = 0.3  # (the bound before: 0.3 m beyond a bed's far edge was taken for an aisle's far line)
    assert metres.lines_beyond(estimate) == pytest.approx([1.61], abs=0.01)
    # The memory still tells of aisles that are there: from aisle 3, turn 1's aisle 4 lies beyond.
    f.start(row_end(-0.5, -0.5), next_turn=-1, lane=0.5, now=20.0)
    f.lines = [-0.45, 0.45, 1.25]
    f.plan()
    f.remember((-1.0, -3 * 1.58, math.pi), pitch=1.58)
    assert f.map.more


def test_a_scan_whose_line_ends_agree_measures_the_bed_ends() -> None:
    f = HeadlandFrame()
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=0.0)  # 0.5 m out, facing out of the beds
    assert f.map.ends_seen == 0

    def scan(ends: list[float], t: float) -> PlantLines:
        return PlantLines(0.0, tuple(Line(c, 40, -2.5, e) for c, e in zip((-1.25, -0.45, 0.45), ends)), t, True)

    f.correct(scan([-0.5, -0.52, -0.48], 0.1))  # three ends together, at the frame's bed ends
    assert f.map.ends_seen == 1
    f.correct(scan([-0.5, -0.8, -1.1], 0.2))  # ragged: no three agree, the bed ends not measured by this scan
    assert f.map.ends_seen == 1
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=1.0)  # a new turn counts afresh
    assert f.map.ends_seen == 0


def test_something_in_the_headland_towards_the_next_aisle_blocks_the_view() -> None:
    f = HeadlandFrame()
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=0.0)  # turning right: -c
    f.lines = [-1.25, -0.45, 0.45]
    f.plan()
    pose = HeadlandPose(0.5, -0.6, -math.pi / 2)  # facing -c along the lane: ahead is -c, left is +s
    crate = [(s, -1.0 - 0.02 * k) for s in (0.6, 0.8) for k in range(6)]
    points = np.array([[pose.c - c for _, c in crate], [s - pose.s for s, _ in crate]])
    assert view_blocked(pose, f.map, points, lane=0.5) == len(crate)
    plants = [(-0.3 - 0.3 * k, -1.25) for k in range(6)]  # the plant line beside, inside the bed ends
    points = np.array([[pose.c - c for _, c in plants], [s - pose.s for s, _ in plants]])
    assert view_blocked(pose, f.map, points, lane=0.5) == 0
    behind = [(0.6, -0.2 + 0.02 * k) for k in range(6)]  # on the side already crossed
    points = np.array([[pose.c - c for _, c in behind], [s - pose.s for s, _ in behind]])
    assert view_blocked(pose, f.map, points, lane=0.5) == 0


def test_the_pitch_is_the_first_aisle_beyond_seen_whole_whichever_aisle_the_turn_aims_for() -> None:
    f = HeadlandFrame()
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=0.0)  # turning right: -c
    f.lines = [-0.45, 0.45, -1.5]  # the bed's far edge only: the next aisle not whole
    f.lines.sort()
    f.plan()
    assert f.map.pitch is None and not f.map.found
    f.lines = sorted([-0.45, 0.45, -1.5, -2.4, -3.45, -4.35])  # aisle 1 whole (middle -1.95), aisle 2 whole
    f.plan()
    assert f.map.found and f.map.target == pytest.approx(-1.95) and f.map.pitch == pytest.approx(1.95)
    f.skip = 1  # aiming past aisle 1 (done) for aisle 2, as a turn back does: the pitch is still aisle 1's middle
    f.plan()
    assert f.map.target == pytest.approx(-3.9) and f.map.pitch == pytest.approx(1.95)
    # Single plants: the bed's far edge seen from across its end shows the plants' inner side, 0.24 m short
    # (real field 176). The pitch is between the lines facing an aisle: this one's own, the next one's far line.
    f.skip = 0
    f.lines = sorted([-0.45, 0.45, -1.26, -2.4])
    f.plan()
    assert f.map.pitch == pytest.approx(1.95)  # (its middle from the two lines would say 1.83)
    f.lines = [-1.26, -2.4]  # the own line not in the map: from the frame's c 0, this aisle's middle
    f.plan()
    assert f.map.pitch == pytest.approx(1.83)


def test_no_pitch_from_a_first_aisle_beyond_much_wider_than_this_one() -> None:
    # MuJoCo terrain_worst seed 0: on the 6 degree slope the scan plane met bed 0's top 0.21 m in from its
    # edge; with the own line and the bed's far edge unseen, that and the next aisle's far line made a 1.49 m
    # "aisle" beside a 0.90 m one. The turn still aims between them; the pitch is not measured from it.
    f = HeadlandFrame()
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=0.0)
    f.width = 0.9
    f.lines = sorted([0.45, -0.66, -2.15])
    f.plan()
    assert f.map.found and f.map.target == pytest.approx(-1.405)
    assert f.map.pitch is None
    f.lines = sorted([0.45, -0.66, -1.25, -2.15])  # the bed's far edge too: aisle 1 as wide as this one
    f.plan()
    assert f.map.pitch == pytest.approx(1.70)


def frame_points(pose: HeadlandPose, where: list[tuple[float, float]]) -> np.ndarray:
    """Points at (s, c) of the headland frame, in the robot frame of ``pose`` (heading along +s)."""
    assert pose.psi == 0.0
    return np.array([[s - pose.s for s, _ in where], [c - pose.c for _, c in where]], dtype=float)


def test_open_ground_beyond_the_outer_bed_is_evidence_only_when_the_bed_s_line_was_seen_and_in_sight() -> None:
    f = HeadlandFrame()
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=0.0)  # turning right (-c): the far side is +c
    pose = HeadlandPose(0.5, 0.0, 0.0)
    f.lines = [-1.25, -0.45, 0.45]  # nothing seen beyond the aisle's own line the other way: no evidence
    f.plan()
    assert open_beyond(pose, f.map, frame_points(pose, [])) is None
    f.lines = [-1.25, -0.45, 0.45, 1.25]  # the outer bed's far line: the next would be at 2.15
    f.plan()
    assert open_beyond(pose, f.map, frame_points(pose, [])) is True
    line = [(-0.05 - 0.1 * k, 2.15) for k in range(6)]  # a plant line there, its end in the beds
    assert open_beyond(pose, f.map, frame_points(pose, line)) is False
    assert open_beyond(pose, f.map, frame_points(pose, [(-0.1, 2.1)])) is False  # one plant of a ragged bed end
    assert open_beyond(pose, f.map, frame_points(pose, [(-0.1, 1.3)])) is True  # the outer bed's own line
    assert open_beyond(HeadlandPose(0.5, -1.0, 0.0), f.map, frame_points(pose, [])) is None  # out of sight
    f.lines = [-1.25, -0.45, 0.45, 1.25, 2.15]  # two lines beyond: a corridor, not an outer bed
    f.plan()
    assert open_beyond(pose, f.map, frame_points(pose, [])) is None
    f.lines = [-1.25, -0.45, 0.45, 2.55]  # a line 2 m beyond the own: a bed's line missed between, not the outer bed
    f.plan()
    assert open_beyond(pose, f.map, frame_points(pose, [])) is None


def test_one_scan_seeing_something_beyond_the_outer_bed_closes_the_open_ground_for_the_turn() -> None:
    f = HeadlandFrame()
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=0.0)
    f.s, f.lines = 0.5, [-0.45, 0.45, 1.25]
    f.plan()
    pose = f.pose
    for _ in range(3):
        f.look_behind(frame_points(pose, []))
    assert f.map.open_behind == 3
    f.look_behind(frame_points(pose, [(-0.2, 2.1), (-0.3, 2.12)]))  # two plants where the next line would be
    f.look_behind(frame_points(pose, []))
    assert f.map.open_behind == 0
    f.start(row_end(-0.5, -0.5), next_turn=1, lane=0.5, now=1.0)  # a new turn counts afresh
    assert f.map.open_behind == 0 and not f.behind_closed


def test_a_gap_beyond_an_obstacle_narrower_than_the_clearances_is_passed_in_its_middle() -> None:
    # Turning right (-c) along the lane at 0.5 m; a crate 0.44-1.04 m out of the bed ends ahead.
    pose = HeadlandPose(0.5, -0.6, -math.pi / 2)
    crate = [(s, -1.3 - 0.05 * k) for s in (0.44, 0.74, 1.04) for k in range(5)]
    points = np.array([[pose.c - c for _, c in crate], [s - pose.s for s, _ in crate]])
    plan = dict(side=-1, points=points, lane=0.5, current=0.5, until=None, half_width=0.25, clearance=0.15,
                min_lane=0.4)
    lane, until = plan_lane(pose, headland=2.0, **plan)  # room for the clearances: 0.4 m beyond the crate
    assert lane == pytest.approx(1.04 + 0.4) and until is not None
    lane, until = plan_lane(pose, headland=1.76, **plan)  # 0.72 m beyond it for a 0.5 m footprint: its middle
    assert lane == pytest.approx(0.5 * (1.04 + 1.76)) and until is not None
    lane, until = plan_lane(pose, headland=1.6, **plan)  # 0.56 m: no room, the lane stays (ObstacleStop holds)
    assert lane == 0.5 and until is None


def lane_points(pose: HeadlandPose, things: list[tuple[float, float, float, float]]) -> np.ndarray:
    """Robot-frame points (facing -c along the lane) on the outlines of boxes (s0, s1, c0, c1) in the headland frame."""
    pts = [(s, c) for s0, s1, c0, c1 in things for s in np.linspace(s0, s1, 6) for c in np.linspace(c0, c1, 4)]
    return np.array([[pose.c - c for _, c in pts], [s - pose.s for s, _ in pts]])


def test_a_crate_beside_the_robot_keeps_it_out_beyond_the_crate_not_steering_back_into_it() -> None:
    # Real field 165: the pivot out crept past a crate 0.3-0.8 m out of the bed ends; beside it, at 1.16 m,
    # the usual lane (0.5) had the robot pivot back towards the beds, into the crate, until the call.
    pose = HeadlandPose(1.16, -0.6, -math.pi / 2)
    face = lane_points(pose, [(0.8, 0.8, -0.4, -0.85)])  # beside it only its outer face shows
    lane, until = plan_lane(pose, -1, face, 0.5, 0.5, None, headland=2.9, half_width=0.25, clearance=0.15,
                            min_lane=0.4)
    assert lane == pytest.approx(0.8 + 0.4) and until == pytest.approx(0.85 + 0.45)
    # Taken for all there is, the face left a 0.8 m way inside it (the footprint 0.5 m): the crate's body.
    lane, _ = plan_lane(pose, -1, face, 0.5, 0.5, None, headland=2.9, half_width=0.25, clearance=0.15,
                        min_lane=0.4, unseen=0.0)
    assert lane == pytest.approx(0.4)
    # Past it (its points behind the tail): the usual lane again.
    pose = HeadlandPose(1.2, -1.5, -math.pi / 2)
    lane, until = plan_lane(pose, -1, lane_points(pose, [(0.3, 0.8, -0.4, -0.85)]), 0.5, lane, until, headland=2.9,
                            half_width=0.25, clearance=0.15, min_lane=0.4)
    assert lane == 0.5 and until is None


def test_between_a_ragged_bed_end_and_a_crate_the_way_is_the_corridor_between_them() -> None:
    # A neighbouring bed reaching 0.3 m out, a crate from 1.05 m out to 1.5 m: the lane threads between
    # (0.75 m for a 0.5 m footprint: the middle), not outside the crate (the headland ends at 1.7 m).
    pose = HeadlandPose(0.5, -0.6, -math.pi / 2)
    points = lane_points(pose, [(0.1, 0.3, -1.0, -1.9), (1.05, 1.5, -1.3, -1.7)])
    lane, until = plan_lane(pose, -1, points, 0.5, 0.5, None, headland=1.7, half_width=0.25, clearance=0.15,
                            min_lane=0.4)
    assert lane == pytest.approx(0.5 * (0.3 + 1.05)) and until is not None
    # A crate 0.7 m out of the bed ends with no room outside: the narrow way inside, in its middle.
    points = lane_points(pose, [(0.7, 1.2, -1.3, -1.7)])
    lane, until = plan_lane(pose, -1, points, 0.5, 0.5, None, headland=1.7, half_width=0.25, clearance=0.15,
                            min_lane=0.4)
    assert lane == pytest.approx(0.35) and until is not None
