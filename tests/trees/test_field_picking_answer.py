"""trees/field_picking.yaml after a call for help answered: the phase under way is judged afresh from the scan."""

from __future__ import annotations

import textwrap
from pathlib import Path

import py_trees

from rowpilot.core import keys
from rowpilot.core.values import Goals
from rowpilot.estimation.headland import HeadlandMap
from rowpilot.estimation.localiser import Pose
from rowpilot.estimation.plantlines import NO_LINES, AisleFit
from rowpilot.trees import TREES_DIR, load_tree

from tests.support.blackboard import write_initial

STORAGE = py_trees.blackboard.Blackboard.storage
AISLE = AisleFit(0.0, 0.45, -0.45, 3.0, 3.0, 40, 0.9)  # between two lines running on ahead
HEADLAND = AisleFit(None, None, None, None, None, 0, 0.9)  # no line beside
# The turn began facing +x out of aisle 3, to the right (the next aisle on the frame's -c side).
TURN_MAP = HeadlandMap(-1, 0.9, (-0.45, 0.45), None, False, -0.45, 100.0, out=0.0, aisle=3)


def picking(tmp_path: Path, state: str, phase: str, fit: AisleFit) -> tuple[py_trees.trees.BehaviourTree, list[float]]:
    p = tmp_path / "picking.yaml"
    p.write_text(textwrap.dedent(f"""
        initial: {{next_turn: 1, rows_picked: 4, field/aisles: 0, field/aisles_done: 4, field/headland: 1.5,
                   field/lane: 0.5, field/turned_back: false, mission/help: null, mission/answers: 0}}
        tree: {{subtree: {TREES_DIR / 'field_picking.yaml'}}}
        """))
    loaded = load_tree(p)
    write_initial(loaded)
    STORAGE.update({keys.FIELD_STATE: state, keys.TURN_PHASE: phase, keys.ROW_FIT: fit, keys.ROW_LINES: NO_LINES,
                    keys.GOALS: Goals(0.0, 0.0), keys.SCAN_TIME: 0.0, keys.TURN_MAP: TURN_MAP,
                    keys.POSE: Pose(30.0, -5.1, 0.0), keys.POSE_AISLE: 3, keys.OBSTACLE_BLOCKED: False})
    now = [0.0]
    tree = loaded.behaviour_tree()
    tree.setup(clock=lambda: now[0])
    return tree, now


def answer_and_tick(tree: py_trees.trees.BehaviourTree, now: list[float], seconds: float = 0.6) -> list[str]:
    """The operator's answer, then ``seconds`` of ticks with a new scan every 0.1 s: the field state per tick."""
    STORAGE[keys.HELP_ANSWERS] += 1
    states = []
    for _ in range(int(seconds / 0.1 + 0.5)):
        tree.tick()
        states.append(STORAGE[keys.FIELD_STATE])
        now[0] = round(now[0] + 0.1, 6)
        STORAGE[keys.SCAN_TIME] = now[0]
    return states


def test_put_back_in_the_aisle_the_turn_left_it_follows_it_counted_once(tmp_path: Path) -> None:
    tree, now = picking(tmp_path, "TURN", "CROSS", AISLE)
    STORAGE[keys.POSE] = Pose(30.0, -5.1, 3.1)  # put back facing the other way along it
    states = answer_and_tick(tree, now)
    assert states[:5] == ["TURN"] * 5 and states[-1] == "FOLLOW"  # once the scan is of the new place
    assert STORAGE[keys.TURN_PHASE] == "DONE" and STORAGE[keys.TURN_UNCLEAR] is False
    assert STORAGE[keys.AISLES_DONE] == 3 and STORAGE[keys.ROWS_PICKED] == 3  # counted again at its end
    assert STORAGE[keys.NEXT_TURN] == -1  # facing -x now: left is the side of the field the turn went


def test_put_back_in_another_aisle_the_count_stands(tmp_path: Path) -> None:
    tree, now = picking(tmp_path, "TURN", "ENTER", AISLE)
    STORAGE[keys.POSE_AISLE] = 4
    assert answer_and_tick(tree, now)[-1] == "FOLLOW"
    assert STORAGE[keys.AISLES_DONE] == 4 and STORAGE[keys.NEXT_TURN] == 1


def test_put_back_during_a_turn_back_the_next_turn_passes_over_the_aisles_done(tmp_path: Path) -> None:
    # issue 20, seed 39: the turn back from aisle 8 for aisle 3 (passing over 7-4, aisle 3 to the left
    # facing +x) was stopped; put back in aisle 8 it follows it, and its end's turn goes past 7-4 again
    tree, now = picking(tmp_path, "TURN", "CROSS", AISLE)
    STORAGE[keys.TURN_MAP] = TURN_MAP._replace(side=1, aisle=8, skip=4)
    STORAGE[keys.POSE_AISLE] = 8
    assert answer_and_tick(tree, now)[-1] == "FOLLOW"
    assert STORAGE[keys.TURN_SKIP] == 4 and STORAGE[keys.NEXT_TURN] == -1  # left, past four aisles


def test_an_answer_in_the_headland_leaves_the_turn_as_it_was(tmp_path: Path) -> None:
    tree, now = picking(tmp_path, "TURN", "END", HEADLAND)  # (END: the turn's phase that drives nothing)
    assert answer_and_tick(tree, now)[-1] == "END"  # the turn's own end, not a FOLLOW
    assert STORAGE[keys.AISLES_DONE] == 4


def test_an_answer_while_following_keeps_following(tmp_path: Path) -> None:
    tree, now = picking(tmp_path, "FOLLOW", "DONE", AISLE)
    assert answer_and_tick(tree, now)[-1] == "FOLLOW" and STORAGE[keys.AISLES_DONE] == 4


def test_an_answer_while_following_stands_until_the_scan_is_of_the_new_place(tmp_path: Path) -> None:
    # real field 186: put back at an aisle's end, RowEnded counted the aisle 0.17 s later on the fit
    # from before the move; now nothing in FOLLOW runs until the scan has settled
    tree, now = picking(tmp_path, "FOLLOW", "DONE", AISLE)
    STORAGE[keys.HELP_ANSWERS] += 1
    forward = []
    for _ in range(7):
        tree.tick()
        forward.append(STORAGE[keys.GOALS].forward)
        now[0] = round(now[0] + 0.1, 6)
        STORAGE[keys.SCAN_TIME] = now[0]
    assert forward[:5] == [0.0] * 5  # the scan of 0.0-0.4 s holds angles measured before the answer
    assert forward[5] > 0  # the scan 0.5 s after the answer's: FollowRow drives on
    assert STORAGE[keys.HELP_JUDGED] == 1  # judged: the turn at this aisle's end will not stand for it


def test_stopped_by_an_obstacle_on_the_run_out_the_row_ends_once_its_lines_end_behind_the_middle(tmp_path: Path) -> None:
    ended = AisleFit(0.0, 0.45, -0.45, -0.2, -0.25, 0, 0.9)  # both lines end 0.2 m behind the middle
    tree, now = picking(tmp_path, "FOLLOW", "DONE", ended)
    tree.tick()
    assert STORAGE[keys.FIELD_STATE] == "FOLLOW"  # not blocked: the run-out goes on (0.5 m)
    STORAGE[keys.OBSTACLE_BLOCKED] = True  # a crate in the headland before the aisle's mouth
    tree.tick()
    assert STORAGE[keys.FIELD_STATE] == "TURN" and STORAGE[keys.AISLES_DONE] == 5


def test_a_turn_stalled_600_s_calls_and_put_back_in_an_aisle_picks_on_to_the_side_the_sweep_went(tmp_path: Path) -> None:
    # issue 20, real field 100: the call of a turn not done in 600 s went to FOLLOW at once, so its
    # answer (the robot put back in an aisle) was never judged as a turn's: the sweep's side was lost
    # and the mission re-picked the aisles done
    tree, now = picking(tmp_path, "TURN", "ENTER", HEADLAND)
    for _ in range(6010):
        tree.tick()
        now[0] = round(now[0] + 0.1, 6)
        STORAGE[keys.SCAN_TIME] = now[0]
    call = STORAGE[keys.HELP]
    assert call is not None and call.reason == "headland turn not done in 600 s"
    assert STORAGE[keys.FIELD_STATE] == "TURN" and STORAGE[keys.GOALS] == Goals(0.0, 0.0)
    # put back in aisle 4, facing -x: the turn had left aisle 3 facing +x for the next aisle to its right
    # (the map as a turn begun at a row end has it; this one began in ENTER, with no heading)
    STORAGE.update({keys.TURN_MAP: TURN_MAP, keys.ROW_FIT: AISLE, keys.POSE_AISLE: 4, keys.POSE: Pose(30.0, -6.8, 3.1)})
    STORAGE[keys.HELP_RESOLVED] = True
    states = []
    for _ in range(10):
        tree.tick()
        states.append(STORAGE[keys.FIELD_STATE])
        now[0] = round(now[0] + 0.1, 6)
        STORAGE[keys.SCAN_TIME] = now[0]
    assert states[-1] == "FOLLOW" and STORAGE[keys.HELP] is None  # no second call at once
    assert STORAGE[keys.NEXT_TURN] == -1  # facing -x: left is the side of the field the turn went
    assert STORAGE[keys.AISLES_DONE] == 4  # another aisle than the one the turn left: the count stands


def test_a_turn_stalled_600_s_answered_in_the_headland_goes_on_600_s_more_before_calling_again(tmp_path: Path) -> None:
    tree, now = picking(tmp_path, "TURN", "ENTER", HEADLAND)

    def run(seconds: float) -> None:
        for _ in range(round(seconds / 0.1)):
            tree.tick()
            now[0] = round(now[0] + 0.1, 6)
            STORAGE[keys.SCAN_TIME] = now[0]

    run(601.0)
    assert STORAGE[keys.HELP] is not None
    STORAGE[keys.HELP_RESOLVED] = True  # answered, the robot left where it stands (a crate taken away)
    run(1.0)
    assert STORAGE[keys.HELP] is None and STORAGE[keys.FIELD_STATE] == "TURN"  # the turn goes on
    run(590.0)
    assert STORAGE[keys.HELP] is None
    run(20.0)
    assert STORAGE[keys.HELP] is not None and STORAGE[keys.HELP].reason == "headland turn not done in 600 s"
