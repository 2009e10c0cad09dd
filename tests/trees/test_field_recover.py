"""trees/field_recover.yaml: stuck at an obstacle, the recovery waits, backs off, tries again, then calls for help."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import py_trees

from rowpilot.core import keys
from rowpilot.core.values import Goals
from rowpilot.trees import TREES_DIR, load_tree

from tests.support.blackboard import write_initial

STORAGE = py_trees.blackboard.Blackboard.storage
DT = 0.1


def recover_tree(tmp_path: Path, state: str = "FOLLOW") -> tuple[py_trees.trees.BehaviourTree, list[float]]:
    p = tmp_path / "recover.yaml"
    p.write_text(textwrap.dedent(f"""
        initial: {{field/state: {state}, go_home/phase: IDLE, module: Picking, obstacle/blocked: false,
                   obstacle/ahead: 0.1, mission/help: null, mission/help_resolved: false}}
        tree: {{subtree: {TREES_DIR / 'field_recover.yaml'}}}
        """))
    loaded = load_tree(p)
    write_initial(loaded)
    STORAGE[keys.GOALS] = Goals(0.0, 0.5)
    now = [0.0]
    tree = loaded.behaviour_tree()
    tree.setup(clock=lambda: now[0])
    return tree, now


def run(tree: py_trees.trees.BehaviourTree, now: list[float], until: float, blocked: bool = True) -> list[tuple]:
    """Tick every DT s; the modules (not here) would ask to drive on: ObstacleStop stops them (``blocked``)
    except while the recovery itself drives. (time, root status, goals, call) per tick."""
    out = []
    while now[0] < until - 1e-9:
        tree.tick()
        status = tree.root.status
        out.append((now[0], status, STORAGE[keys.GOALS], STORAGE[keys.HELP]))
        # the recovery's own goals (a back off, the stand) are not stopped; the modules' are
        STORAGE[keys.OBSTACLE_BLOCKED] = blocked and status == py_trees.common.Status.FAILURE
        now[0] = round(now[0] + DT, 6)
    return out


def test_it_waits_backs_off_tries_again_and_calls_for_help_within_the_bound(tmp_path: Path) -> None:
    tree, now = recover_tree(tmp_path)
    STORAGE[keys.OBSTACLE_BLOCKED] = True
    ticks = run(tree, now, 60.0)
    F, S, R = py_trees.common.Status.FAILURE, py_trees.common.Status.SUCCESS, py_trees.common.Status.RUNNING
    by = {t: (st, g, c) for t, st, g, c in ticks}
    assert by[2.0][0] == F and by[4.8][0] == F  # waiting: the modules drive on ... until 5 s stuck
    assert by[5.5][0] == S and by[7.5][0] == S and by[6.0][1].forward < 0  # ... then it backs off for 3 s
    assert by[8.5][0] == F and by[20.0][0] == F  # and tries again
    called = [t for t, st, g, c in ticks if c is not None]
    assert called and 44.0 <= called[0] <= 45.2 <= 60.0  # recover/help_after (45 s) of the bound of 60 s
    assert by[50.0][0] == R and by[50.0][1] == Goals(0.0, 0.0)  # standing still while the call stands
    call = by[50.0][2]
    assert "obstacle" in call.reason and call.since == called[0]
    assert STORAGE[keys.MODULE] == "Recover"


def test_the_call_ends_when_answered_and_the_robot_tries_afresh(tmp_path: Path) -> None:
    tree, now = recover_tree(tmp_path)
    STORAGE[keys.OBSTACLE_BLOCKED] = True
    run(tree, now, 50.0)
    assert STORAGE[keys.HELP] is not None
    STORAGE[keys.HELP_RESOLVED] = True
    ticks = run(tree, now, 52.0, blocked=False)
    assert STORAGE[keys.HELP] is None and STORAGE[keys.STUCK_S] == 0.0
    assert ticks[-1][1] == py_trees.common.Status.FAILURE  # the modules drive on


def test_the_call_ends_by_itself_when_what_stood_ahead_is_gone(tmp_path: Path) -> None:
    tree, now = recover_tree(tmp_path)
    STORAGE[keys.OBSTACLE_BLOCKED] = True
    run(tree, now, 50.0)
    STORAGE[keys.OBSTACLE_AHEAD] = math.inf  # the crate taken away
    ticks = run(tree, now, 51.5, blocked=False)  # (clear for Stuck's clear_s, 1 s, on end)
    assert ticks[-1][1] == py_trees.common.Status.FAILURE and STORAGE[keys.STUCK_S] == 0.0


def test_one_clear_scan_does_not_end_the_call(tmp_path: Path) -> None:
    """A scan whose noise leaves out what stands ahead (a canopy at the footprint's margin, seed 130) is not
    the cause gone: the call stands (it was cleared and raised again 45 s later, eight times at one place)."""
    tree, now = recover_tree(tmp_path)
    STORAGE[keys.OBSTACLE_BLOCKED] = True
    run(tree, now, 50.0)
    call = STORAGE[keys.HELP]
    assert call is not None
    STORAGE[keys.OBSTACLE_AHEAD] = math.inf
    run(tree, now, 50.2, blocked=False)
    STORAGE[keys.OBSTACLE_AHEAD] = 0.05
    ticks = run(tree, now, 55.0, blocked=False)
    assert all(st == py_trees.common.Status.RUNNING for _, st, _, _ in ticks) and STORAGE[keys.HELP] is call


def test_in_a_headland_turn_it_does_not_back_off(tmp_path: Path) -> None:
    tree, now = recover_tree(tmp_path, state="TURN")
    STORAGE[keys.OBSTACLE_BLOCKED] = True
    ticks = run(tree, now, 10.0)
    assert all(g.forward >= 0 for _, _, g, _ in ticks)


def test_no_call_while_nothing_holds_the_robot_though_the_episode_runs_on(tmp_path: Path) -> None:
    """Real field 21: a pivot held 36 s by a crate freed, the robot entered the aisle, and 6 s later, 0.85 m
    in (the episode ends 1 m on, or 10 s unstopped), the clock reached 45 s: the call came, and cleared 1 s
    later. The call is raised only while something holds the robot."""
    tree, now = recover_tree(tmp_path)
    STORAGE[keys.OBSTACLE_BLOCKED] = True
    run(tree, now, 38.0)
    free = run(tree, now, 47.0, blocked=False)  # going again: nothing stops the modules
    assert STORAGE[keys.STUCK_S] >= 45.0  # the episode runs on (under 10 s unstopped) ...
    assert all(c is None for _, _, _, c in free)  # ... but no call
    held = run(tree, now, 48.0)  # held again at 47 s: the call at once
    called = [t for t, _, _, c in held if c is not None]
    assert called and called[0] <= 47.2
