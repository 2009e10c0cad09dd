"""The localiser: dead reckoning from the motor commands, corrections from the one finder's lines."""

from __future__ import annotations

import copy
import math

import pytest

from rowpilot.estimation.localiser import Lattice, Localiser, Pose, aisle_pair_pitch, rows_lines
from rowpilot.estimation.plantlines import Line, PlantLines
from rowpilot.estimation.robot import DEFAULT_ROBOT, tread_speeds

from .scans import lines_at

V70 = 0.5 * 25 / 70  # m/s of a tread at command 70


def test_tread_speeds_invert_the_motor_mapping() -> None:
    def f(cmd):
        return tread_speeds(cmd, 95, 70, (90, 95), 0.5)

    assert f((70, 70)) == pytest.approx((V70, V70))
    assert f((92, 95)) == (0.0, 0.0)  # the controller's deadband: both at rest
    assert f((119, 89)) == pytest.approx((-0.5 * 24 / 70, 0.5 * 6 / 70))
    assert f((0, 200)) == pytest.approx((0.5, -0.5))  # clipped at full speed
    assert tread_speeds((92, 92), 95, 70, None, 0.5) == pytest.approx((0.5 * 3 / 70,) * 2)
    assert DEFAULT_ROBOT.tread_speeds((70, 70)) == f((70, 70))


def test_the_lines_in_the_rows_frame_whichever_way_the_robot_faces() -> None:
    found = PlantLines(0.05, (Line(-0.5, 30, -1.0, 2.0), Line(0.4, 30, -1.5, 2.5)), 0.0, True)
    heading, lines = rows_lines(found, 0.0)
    assert heading == pytest.approx(-0.05) and [ln[0] for ln in lines] == [-0.5, 0.4]
    heading, lines = rows_lines(found, math.pi - 0.1)  # facing -x: the lines' left is the rows frame's right
    assert heading == pytest.approx(math.pi - 0.05)
    assert lines == [(0.5, 30, -2.0, 1.0), (-0.4, 30, -2.5, 1.5)]


def settled(loc: Localiser, x: float, y: float, heading: float, scans: int) -> None:
    for k in range(scans):
        loc.fix(lines_at(x, y, heading, time=0.1 * k))


def driven(loc: Localiser, x: float, y: float, heading: float, scans: int, dt: float = 0.1) -> tuple[float, float]:
    """Drive forward at command 70 for ``scans`` scans ``dt`` s apart, from the true pose (x, y, heading); the true
    pose at the end."""
    for k in range(scans):
        loc.fix(lines_at(x, y, heading, time=dt * k))
        loc.predict(dt, (70, 70))
        x, y = x + V70 * dt * math.cos(heading), y + V70 * dt * math.sin(heading)
    return x, y


def test_the_first_scan_sets_the_frame_and_three_sightings_a_bed_end() -> None:
    loc = Localiser()
    assert loc.fix(lines_at(0.5, 0.10, math.radians(-8.0)))
    assert loc.x == 0.0 and loc.y == pytest.approx(0.10, abs=0.01)  # y = 0 on the aisle's centre line
    assert math.degrees(loc.heading) == pytest.approx(-8.0, abs=0.3)
    lat = loc.lattice
    assert lat.aisle_width == pytest.approx(0.90, abs=0.02) and lat.pitch == 1.7 and lat.x_lo is None
    assert loc.aisle == 0
    settled(loc, 0.5, 0.10, math.radians(-8.0), 12)
    assert loc.lattice.x_lo == pytest.approx(-0.5, abs=0.05) and loc.lattice.x_hi is None  # the bed end 0.5 m behind


def test_line_ends_that_move_with_the_robot_are_no_bed_end() -> None:
    # A curved row's lines, fitted straight, stop where the row bends away: 1.4 m ahead, scan after scan,
    # wherever the robot is (issue 20, seed 3 of the real fields: a far bed end 22 m short, and the field watch
    # called "beyond the field's known edge" in the middle of the aisle).
    def ends_ahead(time: float) -> PlantLines:
        return PlantLines(0.0, (Line(-0.45, 150, -2.3, 1.4), Line(0.45, 150, -2.3, 1.4)), time, True, 200)

    loc = Localiser()
    loc.fix(ends_ahead(0.0))
    for k in range(1, 60):  # 1 m on, an end seen 1.4 m ahead all the way
        loc.predict(0.1, (70, 70))
        loc.fix(ends_ahead(0.1 * k))
    assert loc.x == pytest.approx(59 * 0.1 * V70, abs=0.01) and loc.lattice.x_hi is None


def test_dead_reckoning_from_the_commands_written() -> None:
    loc = Localiser()
    loc.predict(1.0, (70, 70))
    assert loc.pose == (0.0, 0.0, 0.0)  # not before the first fix: the frame is made by it
    loc.fix(lines_at(0.5, 0.0, 0.0))
    for _ in range(100):
        loc.predict(0.01, (70, 70))
    x, y, th = loc.pose
    assert x == pytest.approx(V70, rel=1e-6) and y == pytest.approx(0.0, abs=2e-3)
    for _ in range(100):
        loc.predict(0.01, (82, 108))  # a pivot to the right: treads +-13/70
    assert loc.heading - th == pytest.approx(-(2 * 0.5 * 13 / 70) / 0.40, rel=1e-3)
    assert loc.x == pytest.approx(x, rel=1e-6)  # turning in place does not move it


def test_a_scan_corrects_a_drifted_estimate() -> None:
    loc = Localiser()
    x, _ = driven(loc, 0.5, 0.0, 0.0, 12)
    settled(loc, x, 0.0, 0.0, 12)
    # The estimate has drifted: 6 cm left, 4 deg off, 0.2 m along. The scans say otherwise.
    loc.y, loc.heading, loc.x = 0.06, math.radians(4.0), 0.2
    settled(loc, x, 0.0, 0.0, 40)
    assert abs(loc.y) < 0.01 and abs(math.degrees(loc.heading)) < 0.3
    assert loc.x == pytest.approx(x - 0.5, abs=0.05)  # pulled back by the bed end it sees 0.5 m behind


def test_no_line_says_nothing() -> None:
    loc = Localiser()
    assert not loc.fix(PlantLines(0.0, (), 0.0, False))
    assert not loc.started


def test_pose_and_lattice_are_plain_values() -> None:
    assert Pose(1.0, 2.0, 0.5).heading == 0.5
    assert Lattice(0.9, 1.7, None, 9.5).x_hi == 9.5


def test_pitch_from_two_whole_aisles_not_from_a_bed_edge_seen_across_its_end() -> None:
    # Aisles 0.9 m wide, beds 0.8 m: lines of aisle 0 at +-0.45, aisle 1 at -1.25 and -2.15.
    assert aisle_pair_pitch([-2.15, -1.25, -0.45, 0.45], 0.9) == pytest.approx(1.7)
    # plants.yaml seen from aisle 0's mouth: aisle 1's near edge is a plant's near side, 0.22 m
    # short. Bed + aisle would give 1.48 m; an aisle-pair measure refuses to guess.
    assert aisle_pair_pitch([-1.974, -0.831, -0.27, 0.677], 0.941) is None
    # Only bed, aisle, bed (a solid field seen from an aisle's mouth): no pair of aisles, no pitch.
    assert aisle_pair_pitch([-1.35, -0.55, 0.55, 1.35], 1.10) is None
    assert aisle_pair_pitch([-2.45, -1.35, -0.55, 0.55, 1.35], 1.10) == pytest.approx(1.9)  # and one more bed
    assert aisle_pair_pitch([-2.15, -1.25, -0.45, 0.45], None) is None


def test_a_line_seen_too_little_between_four_breaks_the_pair() -> None:
    # home_aisle_075 from the headland: aisles 0.75 m, beds 0.8 m; the line at -1.25 seen by 7 points only.
    lines = [-2.80, -2.00, -1.25, -0.45, 0.30]
    assert aisle_pair_pitch(lines, 0.75) == pytest.approx(1.55, abs=0.01)
    assert aisle_pair_pitch(lines, 0.75, trusted=[True, True, False, True, True]) is None  # not -2.80, -2.00, -0.45, 0.30


def test_a_line_not_seen_at_all_where_beds_are_as_wide_as_aisles_gives_no_pitch() -> None:
    # nav_aisle_075 from a headland (aisles 0.75 m, beds 0.8 m), the line at 0 unseen: -0.77 to 0.78 is a bed
    # and an aisle, and the lines round it look like two aisles either side of one bed (2.32 m, for 1.55).
    assert aisle_pair_pitch([-2.31, -1.51, -0.77, 0.78, 1.58, 2.33], 0.75) is None
    assert aisle_pair_pitch([-2.31, -1.51, -0.77, 0.0, 0.78, 1.58, 2.33], 0.75) == pytest.approx(1.55, abs=0.02)
    # A bed wider than an aisle is no missed line: 0.9 m aisles, 1.25 m beds.
    assert aisle_pair_pitch([-1.7, -0.8, 0.45, 1.35], 0.9) == pytest.approx(2.15)


def test_a_pitch_measured_across_a_headland_scales_y_and_keeps_the_aisle() -> None:
    loc = Localiser(pitch=1.7)
    loc.aisle_width = 1.06
    loc.y = -3.4 - 0.1  # aisle 2 on the 1.7 m lattice, 0.1 m right of its middle
    for _ in range(40):
        loc.learn_pitch(2.02)
    assert loc.pitch == pytest.approx(2.02, abs=1e-3) and loc.aisle == 2
    assert loc.y == pytest.approx(-3.5 * 2.02 / 1.7, abs=1e-3)
    for junk in (0.5, 1.1, 3.5):  # no field has it: below an aisle width and a bed, or beyond the sight
        loc.learn_pitch(junk)
    assert loc.pitch == pytest.approx(2.02, abs=1e-3)


def test_moved_by_hand_it_finds_x_and_y_again_on_what_it_knows() -> None:
    # The operator lifted the robot from the headland back into its aisle, 0.6 m inside the bed ends
    # (a call for help answered): dead reckoning still has it 1.5 m out and 0.3 m across, which the
    # usual gates (1.5 m along, a quarter aisle across) take for another bed end and another line.
    def moved_back(told: bool) -> Localiser:
        loc = Localiser()
        settled(loc, 9.4, 0.0, 0.0, 15)  # default.yaml's aisle 0, 0.6 m short of the far bed end
        assert loc.lattice.x_hi == pytest.approx(0.6, abs=0.05) and loc.x == pytest.approx(0.0, abs=0.02)
        loc.x, loc.y = 2.1, 0.3
        if told:
            loc.moved()
        settled(loc, 9.4, 0.0, 0.0, 15)
        return loc

    kept = moved_back(told=False)
    assert kept.x == pytest.approx(2.1, abs=0.05) and kept.y == pytest.approx(0.3, abs=0.02)
    found = moved_back(told=True)
    assert found.x == pytest.approx(0.0, abs=0.05) and found.y == pytest.approx(0.0, abs=0.02)
    assert found.lattice.x_hi == pytest.approx(0.6, abs=0.05)  # the landmark is the field's: kept


def test_moved_by_hand_the_half_turn_is_the_shorter_turn_from_where_the_rows_ran() -> None:
    # In a curved field's headland facing along the lane: the estimate says -95 deg in the rows frame, but
    # the rows there ran 85 deg left in the robot frame (they bend: -10 deg in the rows frame). The
    # operator turned it the shorter way, 85 deg left, along the aisle: the lines alone cannot tell +x
    # from -x at a quarter turn, and the nearest half turn to the estimate is -x.
    def turned(direction: float | None) -> Localiser:
        loc = Localiser()
        settled(loc, 9.4, 0.0, 0.0, 15)
        loc.x, loc.heading = 2.1, math.radians(-95.0)
        loc.moved(direction)
        settled(loc, 9.4, 0.0, 0.0, 15)
        return loc

    right = turned(math.radians(85.0))
    assert math.degrees(right.heading) == pytest.approx(0.0, abs=0.5) and right.x == pytest.approx(0.0, abs=0.05)
    guessed = turned(None)  # the nearest half turn to the estimate: facing -x, the wrong way
    assert abs(math.degrees(guessed.heading)) == pytest.approx(180.0, abs=0.5)


def test_moved_by_hand_across_the_rows_the_bed_ends_tell_the_half_turn() -> None:
    # Stood across the rows in the far headland (the estimate -92 deg, 1.5 m past the far bed end), the
    # robot was carried into its aisle and turned 88 deg to face along it: "the shorter way" says -x, but
    # a turn that near a quarter may have gone either way. Facing -x, the lines it sees would run 9 m
    # past the far bed end from where it stood; facing +x they fit, 1.5 m off: +x.
    def turned(x: float, true_x: float) -> Localiser:
        loc = Localiser()
        settled(loc, 9.4, 0.0, 0.0, 15)  # the far bed end a landmark 0.6 m ahead
        loc.x, loc.heading = x, math.radians(-92.0)
        loc.moved(math.radians(-88.0))
        settled(loc, true_x, 0.0, 0.0, 15)
        return loc

    near_end = turned(2.1, 9.4)
    assert math.degrees(near_end.heading) == pytest.approx(0.0, abs=0.5)
    assert near_end.x == pytest.approx(0.0, abs=0.05)
    # In the aisle's middle (5 m from both ends) the lines fit either way: the shorter way stands.
    middle = turned(-4.4, 5.0)
    assert abs(math.degrees(middle.heading)) == pytest.approx(180.0, abs=0.5)


def test_moved_by_hand_y_is_an_aisle_middle_from_the_two_lines_beside() -> None:
    # default.yaml's beds (0.8 m) are nearly as wide as its aisles (0.9 m): put back 0.7 m across from
    # where dead reckoning has it, every line it sees lies within half a bed of some line of the lattice,
    # and matched line by line they settled y half a pitch off, on a bed's middle (field seed 176). The
    # robot stands in an aisle: the middle of the two lines beside it is an aisle's middle.
    loc = Localiser()
    settled(loc, 9.4, 0.0, 0.0, 15)
    loc.y = -0.7
    loc.moved()
    settled(loc, 9.4, 0.0, 0.0, 15)
    assert loc.y == pytest.approx(0.0, abs=0.02) and loc.aisle == 0
    loc.y = -1.0  # nearer the next aisle's middle than this one's: that aisle, whole
    loc.moved()
    settled(loc, 9.4, 0.0, 0.0, 15)
    assert loc.y == pytest.approx(-1.7, abs=0.02) and loc.aisle == 1


def test_moved_by_hand_a_bed_end_seen_near_outweighs_a_wrong_heading_before_the_lift() -> None:
    # Real field 46: standing across the rows beside a crate, the estimate had the robot facing -x
    # (90 degrees off) in the near headland, and the scan before the lift read rows along the robot
    # (5 degrees: "sure"). Put back 0.6 m into the aisle facing +x, the near bed end 0.6 m behind:
    # taken as facing -x it is the far end's, and x jumped 10 m there.
    loc = Localiser()
    settled(loc, 0.6, 0.0, 0.0, 15)  # the frame's x 0 at true 0.6: the near bed end a landmark at -0.6
    loc.x = 8.8
    settled(loc, 9.4, 0.0, 0.0, 15)  # and the far one at 9.4
    assert loc.x_lo == pytest.approx(-0.6, abs=0.1) and loc.x_hi == pytest.approx(9.4, abs=0.1)

    def put_back(x: float, heading_deg: float) -> Localiser:
        moved = copy.deepcopy(loc)
        moved.x, moved.heading = x, math.radians(heading_deg)
        moved.moved(math.radians(-5.0))
        settled(moved, 0.6, 0.0, 0.0, 15)
        return moved

    wrong = put_back(-2.0, 175.0)  # the estimate 2 m out in the near headland, facing -x
    assert math.degrees(wrong.heading) == pytest.approx(0.0, abs=0.5) and wrong.x == pytest.approx(0.0, abs=0.05)
    # In the middle of the aisle no bed end is near: the shorter turn stands, wrong or not.
    middle = copy.deepcopy(loc)
    middle.x, middle.heading = 4.4, math.radians(175.0)
    middle.moved(math.radians(-5.0))
    settled(middle, 5.0, 0.0, 0.0, 15)
    assert abs(math.degrees(middle.heading)) == pytest.approx(180.0, abs=0.5)


def test_moved_by_hand_into_the_aisle_a_call_named_y_is_found_on_that_aisle() -> None:
    # Real field 100: called for an aisle left at the field's end, the operator carried the robot two
    # aisles over into it; found on the aisle nearest the estimate, every aisle after was one off.
    def put_in(aisle: int | None) -> Localiser:
        loc = Localiser()
        settled(loc, 5.0, 0.0, 0.0, 15)
        loc.moved(None, aisle)
        settled(loc, 5.0, -3.4, 0.0, 15)  # truly in aisle 2
        return loc

    told = put_in(2)
    assert told.y == pytest.approx(-3.4, abs=0.02) and told.aisle == 2
    assert put_in(None).aisle == 0  # untold: the aisle nearest where it was


def test_a_turn_s_pitch_far_off_the_last_taken_waits_for_another_turn_to_agree() -> None:
    # MuJoCo terrain_across_6 seed 3: two turns measured 1.70 m, then a line on the slope made the second
    # turn's map say 1.39 m, scan after scan; taken, it scaled y 18 % and the trip home stopped 0.7 m short.
    loc = Localiser()
    for _ in range(30):
        loc.learn_pitch(1.45, turn=10.0)  # the first turn's measure is taken, however far from the guess
    assert loc.pitch == pytest.approx(1.45, abs=1e-3)
    for _ in range(30):
        loc.learn_pitch(1.46, turn=60.0)  # within 10 %: taken
    assert loc.pitch == pytest.approx(1.46, abs=1e-3)
    for _ in range(30):
        loc.learn_pitch(1.20, turn=60.0)  # the same turn's stray: held
    assert loc.pitch == pytest.approx(1.46, abs=1e-3)
    for _ in range(30):
        loc.learn_pitch(1.47, turn=110.0)  # the next turn's disagrees with it: the stray is dropped
    assert loc.pitch == pytest.approx(1.47, abs=1e-3)
    loc.learn_pitch(1.72, turn=160.0)  # a change: held until another turn agrees
    assert loc.pitch == pytest.approx(1.47, abs=1e-3)
    for _ in range(30):
        loc.learn_pitch(1.70, turn=210.0)
    assert loc.pitch == pytest.approx(1.70, abs=1e-3)  # taken, and its own turn's measures after it too
