"""The field mission's state keys declare their values: a misspelt Set or Check in its shipped trees is a file error."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from rowpilot.core import keys
from rowpilot.trees import TREES_DIR, load_tree
from rowpilot.core.yamlfile import FileError

FIELD_TREES = ("field_mission.yaml", "field_picking.yaml", "field_go_home.yaml")


def test_the_state_keys_declare_every_value_the_field_mission_uses() -> None:
    assert keys.KEYS[keys.FIELD_STATE].values == ("FOLLOW", "TURN", "END")
    assert keys.KEYS[keys.TURN_PHASE].values == ("START", "PIVOT_OUT", "CROSS", "PIVOT_IN", "ENTER", "DONE", "END")
    assert keys.KEYS[keys.GO_HOME_PHASE].values == ("IDLE", "OUT", "AT_HOME", "BACK")


@pytest.mark.parametrize("name", sorted(p.name for p in TREES_DIR.glob("*.yaml")))
def test_every_shipped_tree_still_validates(name: str) -> None:
    load_tree(TREES_DIR / name)


def copy_trees(tmp_path: Path) -> Path:
    for name in FIELD_TREES + ("idle.yaml", "field_turn.yaml", "field_recover.yaml", "field_watch.yaml"):
        shutil.copy(TREES_DIR / name, tmp_path / name)
    return tmp_path


# (file, the text as shipped, the text misspelt, the key named in the error)
MISTAKES = [
    ("field_picking.yaml", "goto: TURN\n", "goto: TRUN\n", "/field/state"),
    ("field_picking.yaml", "value: START}", "value: STRAT}", "/turn/phase"),
    ("field_picking.yaml", "  field/state: FOLLOW\n", "  field/state: FOLOW\n", "/field/state"),
    ("field_go_home.yaml", "{goto: AT_HOME}", "{goto: ATHOME}", "/go_home/phase"),
]


@pytest.mark.parametrize("file, good, bad, key", MISTAKES)
def test_a_misspelt_state_value_is_a_file_line_col_error(tmp_path: Path, file: str, good: str, bad: str, key: str) -> None:
    d = copy_trees(tmp_path)
    text = (d / file).read_text()
    assert good in text, f"{file} no longer has {good!r}: update the test"
    line = text[: text.index(good)].count("\n") + 1
    (d / file).write_text(text.replace(good, bad, 1))
    with pytest.raises(FileError) as info:
        load_tree(d / "field_mission.yaml")
    message = str(info.value)
    wrong = bad.split(":")[-1].strip(" \n}")
    assert re.search(rf"{file}:{line}:\d+: .*'{wrong}' is not a value of {key} ", message), message


def test_validate_exits_2_with_one_line(tmp_path: Path) -> None:
    d = copy_trees(tmp_path)
    p = d / "field_go_home.yaml"
    p.write_text(p.read_text().replace("goto: BACK\n", "goto: BAK\n", 1))
    run = subprocess.run([sys.executable, "-m", "rowpilot", "validate", str(d / "field_mission.yaml")],
                         capture_output=True, text=True)
    assert run.returncode == 2, run.stderr
    assert re.search(r"field_go_home\.yaml:\d+:\d+: .*'BAK' is not a value of /go_home/phase .*did you mean 'BACK'",
                     run.stdout + run.stderr)
    assert "Traceback" not in run.stderr


def test_the_flags_that_send_the_robot_home_are_one_list_of_flag_names(tmp_path: Path) -> None:
    d = copy_trees(tmp_path)
    text = (d / "field_go_home.yaml").read_text()
    assert text.count("flags_key: go_home/flags") == 3 and text.count("basketFull") == 1
    p = d / "field_go_home.yaml"
    p.write_text(text.replace("[basketFull, batteryLow", "[basketFul, batteryLow", 1))
    with pytest.raises(FileError, match=r"field_go_home\.yaml:\d+:\d+: initial value of /go_home/flags item 'basketFul': "
                                        r"must be a flag name .*did you mean 'basketFull'"):
        load_tree(d / "field_mission.yaml")
