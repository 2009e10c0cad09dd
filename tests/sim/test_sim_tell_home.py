"""rowpilot sim tells a tree where home is, relative to the start, and the headland's depth, when the tree declares the keys."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from rowpilot.app.sweep.overrides import build_tree, initial_override
from rowpilot.core import keys
from rowpilot.core.yamlfile import Where
from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.app.sessions.sim import tell_headland, tell_home
from rowpilot.trees import load_tree

TREES = Path(__file__).resolve().parents[2] / "trees"


def test_the_field_s_home_relative_to_the_start() -> None:
    tree = load_tree(TREES / "field_mission.yaml")
    assert tree.initial[keys.HOME_X] == 0.0 and tree.initial[keys.HOME_AISLE] == 0  # the start, by default
    field = load_field(DEFAULT_FIELD)  # start aisle 0 x 0.5; home aisle 0 x -1.0
    tell_home(tree, field)
    assert tree.initial[keys.HOME_X] == -1.5 and tree.initial[keys.HOME_AISLE] == 0
    # Started in aisle 2 facing -x from x = 9: home is 10 m ahead and two aisles to the robot's right.
    turned = dataclasses.replace(field, start=(9.0, -2 * field.pitch, math.pi))
    tell_home(tree, turned)
    assert tree.initial[keys.HOME_X] == 10.0 and tree.initial[keys.HOME_AISLE] == 2
    home3 = dataclasses.replace(field, home=(-1.0, -3 * field.pitch))
    tell_home(tree, home3)
    assert tree.initial[keys.HOME_AISLE] == 3 and isinstance(tree.initial[keys.HOME_AISLE], int)


def test_a_tree_without_the_keys_is_left_alone() -> None:
    tree = load_tree(TREES / "mission.yaml")
    before = dict(tree.initial)
    tell_home(tree, load_field(DEFAULT_FIELD))
    assert tree.initial == before and keys.HOME_X not in tree.initial


def test_the_field_s_headland_is_declared_to_a_tree_that_declares_it() -> None:
    tree = load_tree(TREES / "field_mission.yaml")
    assert tree.initial[keys.FIELD_HEADLAND] == 1.5  # the tree's own default
    field = dataclasses.replace(load_field(DEFAULT_FIELD), headland=2.76)
    tell_headland(tree, field)
    assert tree.initial[keys.FIELD_HEADLAND] == 2.76  # the detour room and the field watch's margin
    original = load_tree(TREES / "mission.yaml")
    before = dict(original.initial)
    tell_headland(original, field)
    assert original.initial == before


def test_what_a_sweep_pinned_is_not_told_over() -> None:
    # A sweep varying the headland or home (initial: {field/headland: [...]}) must get the values it names,
    # not the field file's: else every row of the sweep would silently run the same.
    at = Where("sweep.yaml", 3, 5)
    tree = build_tree(TREES / "field_mission.yaml", {initial_override("field/headland", at): 1.0,
                                                      initial_override("go_home/home_x", at): -4.0})
    assert tree.pinned == {keys.FIELD_HEADLAND, keys.HOME_X}
    plain = load_field(DEFAULT_FIELD)
    field = dataclasses.replace(plain, headland=2.76, home=(-1.0, -3 * plain.pitch))
    tell_headland(tree, field)
    tell_home(tree, field)
    assert tree.initial[keys.FIELD_HEADLAND] == 1.0 and tree.initial[keys.HOME_X] == -4.0
    assert tree.initial[keys.HOME_AISLE] == 3  # not pinned: told
