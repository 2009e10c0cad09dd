"""The keys of a running mission: its state machines', the keys it uses, the noisy ones (trees/mission_keys.py)."""

from __future__ import annotations

import textwrap
from pathlib import Path

from rowpilot.trees import FIELD_MISSION, MISSION, load_tree


def test_the_field_mission_shows_each_of_its_state_machines_and_no_other() -> None:
    keys = load_tree(FIELD_MISSION).mission_keys()
    assert keys.states == ("/field/state", "/go_home/phase", "/turn/phase")  # in the order the tree first reads them (Recover: /field/state)
    assert {"/turn/map", "/rows/lines", "/go_home/flags", "/field/lane", "/module", "/motors/command"} <= set(keys.used)
    assert "/picking/state" not in keys.used and "/lidar/readings" in keys.used  # LidarIn writes the feelers too
    assert {"/scan/points", "/rows/fit", "/pose/estimate", "/goals"} <= keys.noisy
    assert "/field/state" not in keys.noisy and "/motors/command" not in keys.noisy


def test_the_original_mission_has_its_own() -> None:
    keys = load_tree(MISSION).mission_keys()
    assert keys.states == ("/go_home/state", "/picking/state")
    assert "/turn/phase" not in keys.used and "/go_home/counter" in keys.noisy


def test_a_tree_declares_its_own_state_and_noisy_keys(tmp_path: Path) -> None:
    p = tmp_path / "t.yaml"
    p.write_text(textwrap.dedent("""
        keys:
          /spray/state: {doc: "the sprayer", values: ["OFF", "ON"]}
          /spray/flow: {doc: "litres a minute", noisy: true}
        initial: {spray/state: "OFF", spray/flow: 0.0}
        tree:
          sequence: S
          children:
            - {leaf: Check, key: spray/state, value: "ON"}
            - {leaf: Set, key: spray/flow, value: 1.5}
        """))
    keys = load_tree(p).mission_keys()
    assert keys.states == ("/spray/state",) and keys.noisy == frozenset({"/spray/flow"})
    assert set(keys.used) == {"/spray/state", "/spray/flow"}
