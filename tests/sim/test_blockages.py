"""sim/blockages.py: whether an obstacle leaves the robot a way past, from the field file's geometry."""

from __future__ import annotations

from pathlib import Path

import pytest

from rowpilot.sim.blockages import AISLE_END, LEAVES, NO_WAY, ROOM, way_past
from rowpilot.sim.field import load_field


def field(tmp_path: Path, obstacle: str, headland: float = 2.0, plants: str = "{layout: edges}") -> object:
    """The default field's layout (7 beds 0.8 m wide, 10 m long, aisles 0.9 m; the 0.6 x 0.5 m tank) with one obstacle."""
    p = tmp_path / "f.yaml"
    p.write_text(f"""
name: t
beds: {{count: 7, width: 0.8, length: 10.0}}
aisle_width: 0.9
headland: {headland}
margin: 0.9
plants: {plants}
obstacles: [{obstacle}]
start: {{aisle: 0, x: 0.5, heading: 0}}
home: {{aisle: 0, x: -1.0}}
""")
    return load_field(p)


def only(f: object) -> str:
    return way_past(f, f.obstacles[0])


def test_in_an_aisle_a_crate_leaves_room_only_when_the_footprint_fits_beside_it(tmp_path: Path) -> None:
    # Aisle 0: plant lines at y = +-0.45. A 0.3 m crate against the upper line leaves 0.6 m: the tank
    # (0.5 m) with 4 cm either side fits; one in the middle leaves 0.3 m each side: nothing gets past.
    assert only(field(tmp_path, "{box: [4.0, 0.15, 4.4, 0.45]}")) == ROOM
    assert only(field(tmp_path, "{box: [4.0, -0.15, 4.4, 0.15]}")) == NO_WAY


def test_single_plants_canopies_narrow_the_room_beside_an_aisle_crate(tmp_path: Path) -> None:
    # The same crate against the upper line: single plants of 0.1 m radius on the lines leave 0.5 m between
    # the crate and the lower line's canopy, under the tank's 0.58 m; plants of 0.01 m leave room.
    crate = "{box: [4.0, 0.15, 4.4, 0.45]}"
    assert only(field(tmp_path, crate, plants="{layout: plants, spacing: 0.3, radius: 0.1}")) == NO_WAY
    assert only(field(tmp_path, crate, plants="{layout: plants, spacing: 0.3, radius: 0.01}")) == ROOM


def test_a_crate_that_walks_away_is_no_blockage(tmp_path: Path) -> None:
    assert only(field(tmp_path, "{circle: [4.0, 0.0], radius: 0.3, from: 10, to: 40}")) == LEAVES


def test_in_a_headland_between_two_aisles_mouths_a_crate_with_room_either_side_leaves_room(tmp_path: Path) -> None:
    # In front of bed 1 (between aisles 0 and 1, y -0.45 .. -1.25), 0.8-1.2 m out of the bed ends: the lane
    # inside is 0.8 m wide, outside 0.8 m too (headland 2 m). Too far from either mouth to spoil a pivot.
    assert only(field(tmp_path, "{box: [10.8, -1.0, 11.2, -0.7]}")) == ROOM


def test_a_crate_across_the_headland_leaving_neither_lane_wide_enough_leaves_no_way(tmp_path: Path) -> None:
    # Headland 1.5 m: a crate 0.5-0.95 m out leaves 0.5 m inside and 0.55 m outside, both under 0.58 m.
    assert only(field(tmp_path, "{box: [10.5, -1.0, 10.95, -0.7]}", headland=1.5)) == NO_WAY


def test_a_crate_before_an_aisle_s_mouth_with_no_room_to_pivot_there_blocks_that_aisle_s_end(tmp_path: Path) -> None:
    # Before aisle 0's far end, 0.65 m out: the lane inside (0.65 m) is wide enough to drive along,
    # and outside there is room too, but pivoting out of aisle 0 there sweeps 0.43 m round the middle.
    assert only(field(tmp_path, "{box: [10.65, -0.2, 11.05, 0.2]}")) == AISLE_END
    # The same crate 1.2 m out: room to pivot out of the aisle before it.
    assert only(field(tmp_path, "{box: [11.2, -0.2, 11.6, 0.2]}")) == ROOM


@pytest.mark.parametrize("start_side", [True, False])
def test_the_start_headland_is_judged_as_the_far_one(tmp_path: Path, start_side: bool) -> None:
    box = "{box: [-0.95, -1.0, -0.5, -0.7]}" if start_side else "{box: [10.5, -1.0, 10.95, -0.7]}"
    assert only(field(tmp_path, box, headland=1.5)) == NO_WAY
