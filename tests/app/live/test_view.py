"""The live views' shared keys and layout (app/live/view.py), in sim --live and run --live alike."""

from __future__ import annotations

import dataclasses
import io

from rowpilot.app.live import view as liveview
from rowpilot.core.values import FLAG_NAMES
from rowpilot.sim.field import DEFAULT_FIELD, FlagWindow, load_field
from rowpilot.app.live.sim import FieldMap, LiveView
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import FIELD_MISSION, TREES_DIR


def test_a_flags_letter_and_its_number_toggle_the_same_flag_space_holds_q_quits() -> None:
    toggled, holds, rest = [], [], []
    assert liveview.handle_keys("b1a3 xq", toggled.append, lambda: holds.append(1), rest.append) is True
    assert toggled == ["basketFull", "basketFull", "armBusy", "armBusy"] and holds == [1] and rest == ["x"]
    assert {liveview.FLAG_KEYS[str(i + 1)] for i in range(6)} == set(FLAG_NAMES)


def test_the_sim_frame_fits_80_by_24_with_a_fixed_width_tree_panel() -> None:
    sim = Simulation(load_field(DEFAULT_FIELD), TREES_DIR / "mission_headland.yaml", render=True)
    view = LiveView(sim, out=io.StringIO(), keys_in=io.StringIO())
    sim.run(2.0)
    frame = view.frame(80, 24).splitlines()
    assert len(frame) <= 24 and max(map(len, frame)) <= 80
    body = [line for line in frame if " | " in line]
    assert len({line.index(" | ") for line in body}) == 1  # the map starts in the same column on every line
    assert "headland FOLLOW" in "\n".join(frame)  # the state keys of whichever mission runs


def test_during_a_headland_turn_the_header_shows_every_state_machine_and_the_tree_the_running_path() -> None:
    sim = Simulation(load_field(DEFAULT_FIELD), FIELD_MISSION, render=True)  # its first headland turn: ~60-80 s
    view = LiveView(sim, out=io.StringIO(), keys_in=io.StringIO())
    sim.run(70.0)
    text = view.frame(120, 60)
    assert "field TURN" in text and "turn CROSS" in text and "go_home IDLE" in text
    panel = liveview.tree_panel(sim.runner.root, sim.runner.snapshot, 100, 400)
    running = [line for line in panel if "[*]" in line]  # py_trees' RUNNING mark: the path to the turn's phase
    assert any("Mission" in line for line in running) and any("CROSS" in line for line in running)
    assert any("Drive the lane" in line for line in running)


def test_beds_are_shaded_and_a_robot_off_the_map_is_drawn_at_its_edge() -> None:
    field = load_field(DEFAULT_FIELD)
    fmap = FieldMap(field, 140, 60)  # beds several rows tall: their plant-line edges leave an inside to shade
    lines = fmap.render([], (field.bounds[2] + 5.0, 0.0, 0.0), None, [])
    assert any("░" in line for line in lines)
    assert lines[fmap._edge_cell(field.bounds[2] + 5.0, 0.0)[0]].rstrip().endswith("→")


def test_the_tree_panel_keeps_its_width_and_narrows_to_the_visited_nodes() -> None:
    sim = Simulation(load_field(DEFAULT_FIELD), render=True)
    sim.run(0.5)
    full = liveview.tree_panel(sim.runner.root, sim.runner.snapshot, 40, 200)
    short = liveview.tree_panel(sim.runner.root, sim.runner.snapshot, 40, 20)
    assert {len(line) for line in full + short} == {40}
    assert len(short) == 20 and sum(bool(line.strip()) for line in full) > 20


def _field_mission_frames(sizes: list[tuple[int, int]]) -> list[tuple[tuple[int, int], list[str]]]:
    """Frames of the field mission driving home (basketFull from 2 s: home, AT_HOME, by 20 s)."""
    field = dataclasses.replace(load_field(DEFAULT_FIELD), flags=(FlagWindow("basketFull", 2.0, None),))
    sim = Simulation(field, FIELD_MISSION, render=True)
    view = LiveView(sim, out=io.StringIO(), keys_in=io.StringIO())
    sim.run(20.0)
    return [((cols, rows), view.frame(cols, rows).splitlines()) for cols, rows in sizes]


def test_the_field_missions_frame_truly_fits_80_by_24_and_120_by_40() -> None:
    for (cols, rows), frame in _field_mission_frames([(80, 24), (120, 40)]):
        text = "\n".join(frame)
        assert len(frame) <= rows and max(map(len, frame)) <= cols, f"{cols}x{rows}"
        # Every line is whole: the header wraps, it is never cut (issue 23: cut at 80 columns).
        assert "turns 0/0" in text and "flags on: basketFull" in text or "b*basketFull" in text
        # The running branch and each state machine's phase.
        assert "GoHome [✓]" in text and "go_home AT_HOME" in text and "field FOLLOW" in text
        assert "AT_HOME [✓]" in text  # the GoHome phase case that ran, in the tree panel
        # Every key is named: p, +/- and 1-6 too.
        assert "1-6" in text and ("p pause" in text) and "+/- speed" in text


def test_the_map_tells_beds_from_aisles_at_80_by_24() -> None:
    ((_, frame),) = _field_mission_frames([(80, 24)])
    field_map = [line.split(" | ", 1)[1] for line in frame if " | " in line]
    shaded = [("░" in row) for row in field_map]
    assert sum(shaded) >= 5, "beds are shaded"
    first, last = shaded.index(True), len(shaded) - 1 - shaded[::-1].index(True)
    assert not all(shaded[first:last + 1]), "aisles between the beds stay blank"
    assert sum(row.count("#") for row in field_map) < 40, "the plant lines do not fill the map"
