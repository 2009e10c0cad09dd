"""The state machines rewritten with switch tick exactly as the files they replaced.

``tests/trees/data/*_before_switch.yaml`` are the shipped state machines as
they were written before ``switch`` (selectors of Check-guarded sequences,
inverters named "Not yet"); they also show that the old forms still load.
Each random run feeds both versions the same inputs and compares every
blackboard key each tick, including the states, counters, goals and direction.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import py_trees
from hypothesis import given, settings
from hypothesis import strategies as st

from rowpilot.core import keys
from rowpilot.core.values import Goals
from rowpilot.trees import TREES_DIR, load_tree

DATA = Path(__file__).resolve().parent / "data"
FLAG_SETS = [frozenset(), frozenset({"basketFull"}), frozenset({"goHomeRequest", "armBusy"})]
SHARED = {keys.DIRECTION: 0, keys.NEXT_TURN: 1, keys.INITIAL_TURN: 1, keys.ROWS_PICKED: 0,
          keys.GOALS: Goals(0.0, 0.5), keys.MODULE: ""}


def tables() -> list[np.ndarray]:
    """LIDAR tables that make every test of headland_rows.yaml pass and fail: plant lines near or gone."""
    out = []
    for far in ([], [25, 335], [90], [90, 270, 130, 230], [25, 335, 90, 270, 130, 230], list(range(0, 360, 10))):
        t = np.full(360, 600, dtype=np.int32)
        for a in far:
            for d in range(-6, 7):
                t[(a + d) % 360] = 3000
        out.append(t)
    return out


TABLES = tables()
READINGS = [(0, 0, 0, 0, 1800, 0, 0, 0, 0), (900, 900, 400, 1500, 1800, 1500, 400, 900, 900),
            (2600, 2600, 2600, 2600, 2600, 2600, 2600, 2600, 2600), (1200, 1300, 1100, 1000, 800, 1700, 1900, 1400, 2100)]


def run(path: Path, ticks: list[tuple[int, int, int, float]]) -> list[dict[str, Any]]:
    py_trees.blackboard.Blackboard.clear()
    loaded = load_tree(path)
    writer = py_trees.blackboard.Client(name="test")
    watched = sorted({*SHARED, *loaded.initial, keys.LIDAR_TABLE, keys.READINGS, keys.FLAGS})
    for key in watched:
        writer.register_key(key, access=py_trees.common.Access.WRITE)
    for key, value in {**SHARED, **loaded.initial}.items():
        writer.set(key, value)
    now = [0.0]
    tree = py_trees.trees.BehaviourTree(loaded.root)
    tree.setup(clock=lambda: now[0])
    seen = []
    for table, readings, flags, dt in ticks:
        now[0] += dt
        writer.set(keys.LIDAR_TABLE, TABLES[table])
        writer.set(keys.READINGS, READINGS[readings])
        writer.set(keys.FLAGS, FLAG_SETS[flags])
        loaded.root.tick_once()
        seen.append({"status": loaded.root.status,
                     **{k: py_trees.blackboard.Blackboard.storage.get(k) for k in watched if k != keys.LIDAR_TABLE}})
    return seen


TICKS = st.lists(st.tuples(st.integers(0, len(TABLES) - 1), st.integers(0, len(READINGS) - 1),
                           st.integers(0, len(FLAG_SETS) - 1), st.sampled_from([0.01, 0.05, 0.1, 0.5])),
                 min_size=1, max_size=200)


def same(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> bool:
    return len(a) == len(b) and all(x.keys() == y.keys() and all(str(x[k]) == str(y[k]) for k in x) for x, y in zip(a, b))


@settings(max_examples=150, deadline=None)
@given(TICKS)
def test_headland_rows_ticks_as_before(ticks) -> None:
    before, after = run(DATA / "headland_rows_before_switch.yaml", ticks), run(TREES_DIR / "headland_rows.yaml", ticks)
    assert same(before, after), (before, after)


@settings(max_examples=100, deadline=None)
@given(TICKS)
def test_go_home_and_picking_tick_as_before(ticks) -> None:
    for name in ("go_home", "picking"):
        before, after = run(DATA / f"{name}_before_switch.yaml", ticks), run(TREES_DIR / f"{name}.yaml", ticks)
        assert same(before, after), name


def test_the_runs_reach_every_headland_state() -> None:
    # One scripted run through FOLLOW -> RUNOUT -> CLEAR -> PARKED -> ARC -> ENTER -> FOLLOW, so the
    # comparison above is known to cover the transitions, not only the first state.
    script = [(1, 0, 0, 0.01), (3, 0, 0, 0.01)] + [(0, 0, 1, 0.05)] * 30 + [(0, 0, 0, 0.05)] * 300 + [(0, 0, 0, 0.01)]
    states = [s[keys.HEADLAND_STATE] for s in run(TREES_DIR / "headland_rows.yaml", script)]
    phases = [x for i, x in enumerate(states) if i == 0 or x != states[i - 1]]
    assert phases == ["RUNOUT", "CLEAR", "PARKED", "ARC", "ENTER", "FOLLOW"], states
    assert same(run(DATA / "headland_rows_before_switch.yaml", script), run(TREES_DIR / "headland_rows.yaml", script))
