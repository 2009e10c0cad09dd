"""Scenario files: every problem is one file:line:col line and exit 2, before anything runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.app.testing.scenario import SLOW_SECONDS, find_scenarios, load_scenario
from rowpilot.core.yamlfile import FileError

from .helpers import REPO

GOOD = """
scenario: ok
tree: {repo}/trees/field_mission.yaml
world: {field: {repo}/sim/fields/default.yaml, seed: 3, rate: 50}
flags: [armBusy@1-2, {flag: basketFull, from: 3}]
duration: 2 s
expect:
  - always: motors stopped while armBusy
"""


def test_a_scenario_reads_its_world_flags_and_duration(write_scenario) -> None:
    sc, loaded = load_scenario(write_scenario(GOOD))
    assert sc.name == "ok" and sc.seed == 3 and sc.rate == 50.0 and sc.duration == 2.0 and not sc.slow
    assert [(f.flag, f.start, f.end) for f in sc.flags] == [("armBusy", 1.0, 2.0), ("basketFull", 3.0, None)]
    assert sc.field == REPO / "sim" / "fields" / "default.yaml" and sc.capture is None
    assert loaded.root.name == "Mission"


def test_long_simulations_are_slow_unless_the_file_says(write_scenario) -> None:
    sc, _ = load_scenario(write_scenario(GOOD.replace("duration: 2 s", f"duration: {SLOW_SECONDS + 1} s")))
    assert sc.slow
    sc, _ = load_scenario(write_scenario(GOOD.replace("duration: 2 s", f"duration: {SLOW_SECONDS + 1} s\nslow: false")))
    assert not sc.slow
    sc, _ = load_scenario(write_scenario(GOOD.replace("duration: 2 s", "")))  # the field's 800 s
    assert sc.slow


@pytest.mark.parametrize("change, at, message", [
    (("expect:", "expectt:"), "expectt:", "unknown top-level key 'expectt' (did you mean 'expect'?)"),
    (("seed: 3", "seed: -1"), "seed: -1", "'seed' must be 0 or more"),
    (("armBusy@1-2", "armBusi@1-2"), "armBusi@1-2", "unknown flag 'armBusi' (did you mean 'armBusy'?)"),
    (("duration: 2 s", "duration: soon"), "soon", "a span of time is written"),
    (("always: motors stopped while armBusy", "always: /go_home/phase == HOME"), "/go_home/phase == HOME",
     "'HOME' is not a value of /go_home/phase"),
    (("always: motors stopped while armBusy", "sometimes: module == Idle"), "sometimes", "an expectation needs one of"),
    (("always: motors stopped while armBusy", "always: aisles_completed == 6"), "aisles_completed",
     "only 'at_end' can read it"),
    (("always: motors stopped while armBusy", "within: 2 s"), "within", "'within' needs 'after'"),
    (("field_mission.yaml", "no_such.yaml"), "{repo}/trees/no_such", "no such file"),
])
def test_a_bad_scenario_is_one_line_at_its_place_and_exit_2(write_scenario, capsys, change, at, message) -> None:
    path = write_scenario(GOOD.replace(*change))
    text = path.read_text().splitlines()
    needle = at.replace("{repo}", str(REPO))
    line = next(i for i, t in enumerate(text) if needle in t)
    col = text[line].index(needle) + 1
    if needle == "seed: -1":
        col += len("seed: ")  # the error points at the value (the repository's path may hold a "-1")
    assert main(["test", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"{path}:{line + 1}:{col}: ") and message in err, err
    assert "Traceback" not in err


def test_a_stand_in_for_a_node_the_tree_lacks_is_an_error_of_the_file(write_scenario) -> None:
    path = write_scenario(GOOD + "stand_ins:\n  - type: NoSuchLeaf\n    returns: SUCCESS\n")
    with pytest.raises(FileError, match=r":9:5: no node of the tree matches stand-in 'type NoSuchLeaf'"):
        load_scenario(path)


@pytest.mark.parametrize("item, message", [
    ("  - node: FollowRow\n    returns: DONE\n", "a status is SUCCESS, FAILURE or RUNNING, not 'DONE'"),
    ("  - node: FollowRow\n    type: FollowRow\n", "one of the two"),
    ("  - node: FollowRow\n    writes: {go_home/phase: HOME}\n", "'HOME' is not a value of /go_home/phase"),
    ("  - node: FollowRow\n    writes: {rows_picked: many}\n", "/rows_picked must be a whole number"),
    ("  - node: FollowRow\n    running_for: 2 s\n    returns: RUNNING\n", "runs first, then returns"),
])
def test_stand_ins_are_checked(write_scenario, item: str, message: str) -> None:
    with pytest.raises(FileError, match=message):
        load_scenario(write_scenario(GOOD + "stand_ins:\n" + item))


def test_every_bad_file_is_reported_before_any_runs(write_scenario, capsys) -> None:
    a = write_scenario(GOOD.replace("seed: 3", "seed: x"), "a.scenario.yaml")
    b = write_scenario(GOOD.replace("expect:", "expect: []\nx:"), "b.scenario.yaml")
    write_scenario(GOOD, "c.scenario.yaml")
    assert main(["test", str(a.parent)]) == 2
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 2 and str(a) in captured.err and str(b) in captured.err
    assert "PASS" not in captured.out


def test_folders_are_searched_for_scenario_files(tmp_path: Path) -> None:
    (tmp_path / "x").mkdir()
    for name in ("x/a.scenario.yaml", "b.scenario.yaml", "c.yaml"):
        (tmp_path / name).write_text("")
    found = find_scenarios([tmp_path, tmp_path / "b.scenario.yaml"])
    assert [p.relative_to(tmp_path).as_posix() for p in found] == ["b.scenario.yaml", "x/a.scenario.yaml"]
