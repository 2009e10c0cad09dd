"""The field watch's leaves: BeyondField, RowsUnseen, EndsRideAlong and NoProgress as conditions on the blackboard."""

from __future__ import annotations

import math
from dataclasses import replace

from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.behaviours.watch import AisleTooLong, BeyondField, EndsRideAlong, NoProgress, RowsUnseen
from rowpilot.core import keys
from rowpilot.core.values import Goals, Help, MotorCommand
from rowpilot.estimation.robot import DEFAULT_ROBOT
from rowpilot.estimation.localiser import Lattice, Pose
from rowpilot.estimation.plantlines import NO_LINES, Line, PlantLines

HELP = Help("some other cause", 0.0, 0.0, 0, 1.0)


def _aisle(t: float) -> PlantLines:
    return PlantLines(0.0, (Line(-0.45, 40, -1.0, 3.0), Line(0.45, 40, -1.0, 3.0)), t, True)


def test_beyond_field_succeeds_past_the_headland_it_may_use_and_says_which_way() -> None:
    h = LeafHarness(BeyondField(tolerance=0.5, across_slack=0.5, clear_by=0.0), {
        keys.POSE: Pose(2.0, 0.0, 0.0), keys.ROW_LINES: _aisle(0.1), keys.POSE_LATTICE: Lattice(0.9, 1.7, None, None),
        keys.FIELD_HEADLAND: 1.5, keys.HOME_X: -1.5})
    assert h.tick() == Status.FAILURE  # lines from x 1 to 5 seen
    h.set_key(keys.POSE, Pose(6.6, 0.0, 0.0))
    assert h.tick() == Status.FAILURE  # 1.6 m past the lines' ends: the front within 1.5 + 0.5
    h.set_key(keys.POSE, Pose(6.8, 0.0, 0.0))  # the front (0.3 m ahead) 2.1 m past them
    assert h.tick() == Status.SUCCESS and "beyond the far bed ends" in h.leaf.feedback_message
    h.set_key(keys.POSE, Pose(4.0, -1.9, 0.0))  # 1.45 m right of the right-most line, past 0.45 + 0.5
    assert h.tick() == Status.SUCCESS and "right of the right-most" in h.leaf.feedback_message
    h.set_key(keys.POSE, Pose(4.0, -1.35, 0.0))  # 0.9 m: within
    assert h.tick() == Status.FAILURE


def test_beyond_field_by_default_allows_the_headland_parameter_and_half_an_aisle_across() -> None:
    h = LeafHarness(BeyondField(clear_by=0.0), {
        keys.POSE: Pose(2.0, 0.0, 0.0), keys.ROW_LINES: _aisle(0.1), keys.POSE_LATTICE: Lattice(0.9, 1.7, None, None),
        keys.FIELD_HEADLAND: 1.5, keys.HOME_X: -1.5})
    assert h.tick() == Status.FAILURE
    half = DEFAULT_ROBOT.length / 2  # the footprint's front past the headland counts, not its middle
    for pose, beyond in ((Pose(6.45 - half, 0.0, 0.0), False), (Pose(6.55 - half, 0.0, 0.0), True),
                         (Pose(3.0, 1.1, 0.0), False), (Pose(3.0, 1.2, 0.0), True)):
        h.set_key(keys.POSE, pose)
        assert h.tick() == (Status.SUCCESS if beyond else Status.FAILURE), pose


def test_beyond_field_counts_the_robot_s_own_footprint_from_its_model() -> None:
    def beyond(length: float, x: float, heading: float = 0.0) -> bool:
        h = LeafHarness(BeyondField(robot=replace(DEFAULT_ROBOT, length=length)), {
            keys.POSE: Pose(2.0, 0.0, 0.0), keys.ROW_LINES: _aisle(0.1), keys.POSE_LATTICE: Lattice(0.9, 1.7, None, 5.0),
            keys.FIELD_HEADLAND: 1.5, keys.HOME_X: -1.5})
        h.tick()
        h.set_key(keys.POSE, Pose(x, 0.0, heading))
        return h.tick() == Status.SUCCESS

    # the field's edge at 6.5: a 0.6 m robot facing out calls with its middle past 6.2, a 1.2 m one past 5.9
    assert not beyond(0.6, 6.15) and beyond(0.6, 6.25)
    assert not beyond(1.2, 5.85) and beyond(1.2, 5.95)
    assert beyond(0.6, 6.25, math.pi)  # facing back into the rows: its back is as far out
    # driving along the headland (a detour round a crate) the footprint reaches half its width (0.25 m) out
    assert not beyond(1.2, 6.2, math.pi / 2) and beyond(1.2, 6.3, -math.pi / 2)


def test_rows_unseen_succeeds_after_its_seconds_and_starts_afresh_once_a_call_ends() -> None:
    now = [0.0]
    h = LeafHarness(RowsUnseen(seconds=10.0), {keys.ROW_LINES: NO_LINES, keys.HELP: None},
                    bindings={"clock": lambda: now[0]})
    assert h.tick() == Status.FAILURE
    now[0] = 9.9
    assert h.tick() == Status.FAILURE
    now[0] = 10.0
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.HELP, HELP)  # the call raised, then answered
    now[0] = 20.0
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.HELP, None)
    now[0] = 21.0
    assert h.tick() == Status.FAILURE
    h.set_key(keys.ROW_LINES, _aisle(21.0))
    now[0] = 40.0
    assert h.tick() == Status.FAILURE  # a line in sight
    h.set_key(keys.ROW_LINES, NO_LINES)
    now[0] = 49.0
    assert h.tick() == Status.FAILURE
    now[0] = 50.0
    assert h.tick() == Status.SUCCESS


def test_no_progress_succeeds_when_still_and_never_while_a_call_stands() -> None:
    now = [0.0]
    h = LeafHarness(NoProgress(seconds=5.0), {keys.POSE: Pose(1.0, 0.0, 0.0), keys.HELP: None},
                    bindings={"clock": lambda: now[0]})
    results = []
    for _ in range(51):
        results.append(h.tick())
        now[0] = round(now[0] + 0.1, 6)
    assert results[:50] == [Status.FAILURE] * 50 and results[50] == Status.SUCCESS
    h.set_key(keys.HELP, HELP)  # the call it led to: it holds until answered, whatever the estimate does
    now[0] += 0.1
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.POSE, Pose(1.5, 0.0, 0.0))
    now[0] += 0.1
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.POSE, Pose(1.0, 0.0, 0.0))
    h.set_key(keys.HELP, None)  # answered
    now[0] += 0.1
    assert h.tick() == Status.FAILURE  # the count started afresh
    h.set_key(keys.HELP, HELP)  # another branch's call
    for _ in range(60):
        now[0] = round(now[0] + 0.1, 6)
        assert h.tick() == Status.FAILURE
    h.set_key(keys.HELP, None)
    moving = []
    for _ in range(100):  # 10 s creeping at 0.1 m/s: 0.2 m every 2 s is progress
        now[0] = round(now[0] + 0.1, 6)
        h.set_key(keys.POSE, Pose(1.0 + 0.1 * now[0], 0.0, 0.0))
        moving.append(h.tick())
    assert moving == [Status.FAILURE] * 100
    for _ in range(100):  # turning on the spot at 10 deg/s is progress too
        now[0] = round(now[0] + 0.1, 6)
        h.set_key(keys.POSE, Pose(5.0, 0.0, math.radians(10.0) * now[0]))
        moving.append(h.tick())
    assert moving == [Status.FAILURE] * 200


def test_ends_ride_along_succeeds_when_driving_does_not_bring_the_ends_nearer_and_holds_till_answered() -> None:
    now = [0.0]
    ahead = PlantLines(0.0, (Line(0.45, 30, 0.3, 1.2), Line(-0.45, 30, 0.35, 1.3)), 0.0, True)
    forward = MotorCommand(60, 60)
    speed = sum(DEFAULT_ROBOT.tread_speeds(forward)) / 2
    h = LeafHarness(EndsRideAlong(stretch=1.0, stretches=2), {keys.MOTORS: forward, keys.ROW_LINES: ahead,
                                                              keys.HELP: None}, bindings={"clock": lambda: now[0]})
    statuses = []
    while now[0] * speed < 3.5:
        now[0] += 0.1
        h.set_key(keys.ROW_LINES, ahead._replace(time=now[0]))  # a new scan each 0.1 s, the same ends
        statuses.append(h.tick())
    first = statuses.index(Status.SUCCESS)
    assert 2.0 <= first * 0.1 * speed < 3.2  # two stretches of 1 m, the first from the first scan
    h.set_key(keys.HELP, HELP)  # the call it led to; the robot stopped
    h.set_key(keys.MOTORS, MotorCommand(90, 90))
    now[0] += 5.0
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.HELP, None)  # answered: afresh
    now[0] += 0.1
    assert h.tick() == Status.FAILURE


def test_ends_ride_along_stays_quiet_while_the_ends_come_nearer() -> None:
    now = [0.0]
    forward = MotorCommand(60, 60)
    speed = sum(DEFAULT_ROBOT.tread_speeds(forward)) / 2
    h = LeafHarness(EndsRideAlong(), {keys.MOTORS: forward, keys.HELP: None,
                                      keys.ROW_LINES: PlantLines(0.0, (), 0.0, False)}, bindings={"clock": lambda: now[0]})
    for _ in range(40):
        now[0] += 0.1
        end = 1.4 - now[0] * speed  # a bed end ahead, standing still on the field
        h.set_key(keys.ROW_LINES, PlantLines(0.0, (Line(0.45, 30, -1.4, end),), now[0], True))
        assert h.tick() == Status.FAILURE


def test_beyond_field_measures_from_the_aisle_it_left_not_from_a_box_placed_at_an_earlier_visit() -> None:
    # The start side's bed ends placed at x 0 by the first scans; the estimate then drifts 1.5 m along
    # the rows (real field 56). Back at the start side, the aisle's end is where this visit's scans put it.
    h = LeafHarness(BeyondField(), {
        keys.POSE: Pose(1.0, 0.0, 0.0), keys.ROW_LINES: _aisle(0.1), keys.POSE_LATTICE: Lattice(0.9, 1.7, 0.0, 20.0),
        keys.FIELD_HEADLAND: 1.5, keys.HOME_X: -0.5})
    assert h.tick() == Status.FAILURE
    h.set_key(keys.POSE, Pose(-0.4, 0.0, math.pi))  # this visit: the lines end 1.0 m ahead, at -1.4 (drifted)
    h.set_key(keys.ROW_LINES, PlantLines(0.0, (Line(-0.45, 40, -3.0, 1.0), Line(0.45, 40, -3.0, 1.0)), 0.2, True))
    assert h.tick() == Status.FAILURE
    half = DEFAULT_ROBOT.length / 2
    h.set_key(keys.POSE, Pose(-1.4 - 1.5 + half + 0.05, 0.0, math.pi))
    assert h.tick() == Status.FAILURE
    h.set_key(keys.POSE, Pose(-1.4 - 1.5 + half - 0.05, 0.0, math.pi))  # the lattice's box would allow -1.5 + half
    assert h.tick() == Status.SUCCESS and "behind the start side's bed ends" in h.leaf.feedback_message


def test_beyond_field_keeps_home_on_the_field_however_deep_it_lies_measured_at_the_start() -> None:
    def at(x: float, drift: float = 0.0) -> Status:
        h = LeafHarness(BeyondField(home_slack=0.2), {
            keys.POSE: Pose(1.0, 0.0, 0.0), keys.ROW_LINES: _aisle(0.1), keys.POSE_LATTICE: Lattice(0.9, 1.7, 0.0, 20.0),
            keys.FIELD_HEADLAND: 1.5, keys.HOME_X: -1.6})  # home 1.6 m past the start side's bed end (x 0)
        h.tick()
        # a later visit, the estimate drifted by ``drift``: the lines end 1.0 m ahead of 1.0 + drift
        h.set_key(keys.POSE, Pose(1.0 + drift, 0.0, math.pi))
        h.set_key(keys.ROW_LINES, PlantLines(0.0, (Line(-0.45, 40, -3.0, 1.0), Line(0.45, 40, -3.0, 1.0)), 0.2, True))
        h.tick()
        h.set_key(keys.POSE, Pose(x + drift, 0.0, math.pi / 2))  # along the lane
        return h.tick()

    assert at(-1.7) == Status.FAILURE  # 1.7 m out, home is 1.6 m out: within home_slack
    assert at(-1.95) == Status.SUCCESS
    # home's depth is past the aisle's end, measured at the first scan: a drifted home_x changes nothing
    assert at(-1.7, drift=1.5) == Status.FAILURE and at(-1.95, drift=1.5) == Status.SUCCESS


def test_beyond_field_once_beyond_is_back_on_the_field_only_clear_by_inside() -> None:
    # Standing while it calls, the estimate jitters about the margin: one call, not one a scan (real field 78).
    h = LeafHarness(BeyondField(clear_by=0.1), {
        keys.POSE: Pose(2.0, 0.0, 0.0), keys.ROW_LINES: _aisle(0.1), keys.POSE_LATTICE: Lattice(0.9, 1.7, None, None),
        keys.FIELD_HEADLAND: 1.5, keys.HOME_X: -1.5})
    h.tick()
    edge = 5.0 + 1.5 - DEFAULT_ROBOT.length / 2  # the far lines' end, the headland, less the footprint's reach
    for x, beyond in ((edge - 0.02, False), (edge + 0.02, True), (edge - 0.02, True), (edge - 0.08, True),
                      (edge - 0.12, False), (edge - 0.02, False)):
        h.set_key(keys.POSE, Pose(x, 0.0, 0.0))
        assert h.tick() == (Status.SUCCESS if beyond else Status.FAILURE), x
    # across alike: half the aisle width plus across_slack, then clear_by less
    h.set_key(keys.POSE, Pose(3.0, 1.2, 0.0))
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.POSE, Pose(3.0, 1.12, 0.0))
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.POSE, Pose(3.0, 1.0, 0.0))
    assert h.tick() == Status.FAILURE


def test_beyond_field_counts_the_metres_driven_since_the_aisle_not_a_jump_of_the_estimate() -> None:
    # Real field 78: past a far end the localiser snapped its x 1.3 m on to a bed end it saw. The metres
    # past the aisle's end are those the goals drove since its last scan (dead reckoning), not the jump.
    def run(goals: Goals | None) -> list[Status]:
        start = {keys.POSE: Pose(4.9, 0.0, 0.0), keys.POSE_LATTICE: Lattice(0.9, 1.7, None, None),
                 keys.ROW_LINES: PlantLines(0.0, (Line(-0.45, 40, -3.0, 0.15), Line(0.45, 40, -3.0, 0.15)), 0.1, True),
                 keys.FIELD_HEADLAND: 1.5, keys.HOME_X: -1.5}
        if goals is not None:
            start[keys.GOALS] = goals
        h = LeafHarness(BeyondField(), start)
        h.tick()  # the aisle's last scan: its far end at x 5.05
        speed = DEFAULT_ROBOT.motion(Goals(0.0, 1.0))[0]
        seen = []
        for k in range(1, 41):  # 4 s: 0.7 m driven, the estimate 1.3 m ahead of that
            t = 0.1 + 0.1 * k
            h.set_key(keys.ROW_LINES, PlantLines(0.0, (Line(-1.2, 40, -3.0, -1.0),), t, True))  # no aisle round it
            h.set_key(keys.POSE, Pose(4.9 + 1.3 + speed * (t - 0.1), 0.0, 0.0))
            seen.append(h.tick())
        return seen

    assert set(run(Goals(0.0, 1.0))) == {Status.FAILURE}  # 0.7 m past the end: within the headland
    assert run(None)[-1] == Status.SUCCESS  # no goals to reckon by: the estimate's 2.0 m past it


def test_beyond_field_after_an_answer_judges_afresh_from_the_next_scan() -> None:
    # Real fields 56 and 3: put back in an aisle, the pose was still the one from before the answer until
    # Localise fixed it (the scan settle s after the answer's); the watch called again 0.02 and 0.1 s after
    # the answer, a call that ended once the pose was fixed.
    h = LeafHarness(BeyondField(clear_by=0.0), {
        keys.POSE: Pose(2.0, 0.0, 0.0), keys.ROW_LINES: _aisle(0.1), keys.POSE_LATTICE: Lattice(0.9, 1.7, None, None),
        keys.FIELD_HEADLAND: 1.5, keys.HOME_X: -1.5, keys.HELP_ANSWERS: 0})
    assert h.tick() == Status.FAILURE
    h.set_key(keys.POSE, Pose(8.0, 0.0, 0.0))
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.HELP_ANSWERS, 1)  # answered: the pose estimate not yet re-judged
    assert h.tick() == Status.FAILURE and "afresh" in h.leaf.feedback_message
    assert h.tick() == Status.FAILURE
    h.set_key(keys.ROW_LINES, PlantLines(0.0, (), 0.5, False))  # the next scans (no line), within settle (0.5 s)
    assert h.tick() == Status.FAILURE
    h.set_key(keys.ROW_LINES, PlantLines(0.0, (), 0.6, False))  # the one Localise fixes the pose on: judged again
    assert h.tick() == Status.SUCCESS


def test_aisle_too_long_holds_until_the_call_is_answered_then_counts_afresh() -> None:
    bb = {keys.POSE: Pose(0.0, 0.0, 0.0), keys.HELP: None, keys.FIELD_STATE: "FOLLOW", keys.GO_HOME_PHASE: "IDLE",
          keys.AISLES_DONE: 0}
    h = LeafHarness(AisleTooLong(factor=1.25, slack=2.0), bb)
    for x in (0.0, 5.0, 10.0):
        h.set_key(keys.POSE, Pose(x, 0.0, 0.0))
        assert h.tick() == Status.FAILURE
    h.set_key(keys.FIELD_STATE, "TURN")
    h.set_key(keys.AISLES_DONE, 1)
    assert h.tick() == Status.FAILURE
    h.set_key(keys.FIELD_STATE, "FOLLOW")
    h.set_key(keys.GO_HOME_PHASE, "OUT")  # a trip home is no aisle followed
    h.set_key(keys.POSE, Pose(-20.0, -1.7, math.pi))
    assert h.tick() == Status.FAILURE
    h.set_key(keys.GO_HOME_PHASE, "IDLE")
    h.set_key(keys.POSE, Pose(10.0, -1.7, math.pi))
    assert h.tick() == Status.FAILURE
    h.set_key(keys.POSE, Pose(-4.6, -1.7, math.pi))  # 14.6 m along it: more than 1.25 x 10 + 2
    assert h.tick() == Status.SUCCESS and "at most 14.5" in h.leaf.feedback_message
    h.set_key(keys.HELP, Help("farther along this aisle", -4.6, -1.7, 1, 100.0))
    h.set_key(keys.POSE, Pose(-4.0, -1.7, math.pi))  # what the estimate does meanwhile is no answer
    assert h.tick() == Status.SUCCESS
    h.set_key(keys.HELP, None)  # answered: counted afresh from here
    assert h.tick() == Status.FAILURE
    h.set_key(keys.POSE, Pose(-18.0, -1.7, math.pi))
    assert h.tick() == Status.FAILURE
