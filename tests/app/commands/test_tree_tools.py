"""rowpilot validate / show / schema (app/commands/tree_tools.py)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import jsonschema
import pytest
import yaml

from rowpilot.app.cli import main
from rowpilot.trees import TREES_DIR

HERE = Path(__file__).resolve().parents[2]  # tests/


def test_show_params_gives_each_nodes_parameters_and_ports(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["show", str(TREES_DIR / "go_home.yaml"), "--params", "--ascii"]) == 0
    out = capsys.readouterr().out
    assert "GoHome state  (switch)  key=/go_home/state" in out
    assert "(ReadingInRange)  feeler=sideFrontOfDirection  above=1000  below=2500  readings<-/lidar/readings" in out
    assert "Count  (Increment)  by=1  counter->/go_home/counter" in out
    assert "  ReadingInRange: " in out and "    port readings (reads /lidar/readings): the nine feeler readings, mm" in out
    assert "robot:" not in out  # no leaf of the original's GoHome reads the robot model


def test_show_params_describes_the_robot_model_the_leaves_were_given(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["show", str(TREES_DIR / "field_mission.yaml"), "--params"]) == 0
    out = capsys.readouterr().out
    assert "  length = 0.6 m: footprint along the heading, centred on the reference point" in out
    assert "  command.deadband = [90, 95] servo units: " in out
    assert "(undescribed)" not in out


def test_every_port_and_parameter_of_every_registered_leaf_is_described() -> None:
    from rowpilot.trees.registry import builtin_leaf_types

    missing = [f"{name}.{p}" for name, lt in builtin_leaf_types().items() for p, param in lt.params.items() if not param.doc]
    missing += [f"{name} port {p}" for name, lt in builtin_leaf_types().items() for p in lt.ports if not lt.port_docs.get(p)]
    assert not missing, f"undescribed: {missing}"


def test_show_dot_is_py_trees_graph(tmp_path: Path) -> None:
    out = tmp_path / "idle.dot"
    assert main(["show", str(TREES_DIR / "idle.yaml"), "--format", "dot", "-o", str(out)]) == 0
    text = out.read_text()
    assert text.startswith("digraph") and '"Idle?"' in text and "SetGoals" in text


def test_show_svg_or_says_what_it_needs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "idle.svg"
    status = main(["show", str(TREES_DIR / "idle.yaml"), "--format", "svg", "-o", str(out)])
    if shutil.which("dot"):  # .ci/run installs Graphviz
        assert status == 0 and "<svg" in out.read_text()
    else:
        assert status == 2 and "needs Graphviz's dot program" in capsys.readouterr().err


def test_png_needs_an_output_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["show", str(TREES_DIR / "idle.yaml"), "--format", "png"]) == 2
    assert "give --output FILE" in capsys.readouterr().err


def test_schema_leaves_describes_custom_leaves(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(HERE / "trees" / "custom_leaves")  # the module is found in the current folder
    out = tmp_path / "schema.json"
    assert main(["schema", "--leaves", "creep", "-o", str(out)]) == 0
    schema = json.loads(out.read_text())
    creep = schema["$defs"]["leaf_creep:Creep"]["properties"]
    assert creep["near"] == {"type": "integer", "description": "mm; nearer than this ahead, creep.", "default": 800}
    jsonschema.validate({"tree": {"leaf": "creep:Creep", "factor": 0.3}}, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"tree": {"leaf": "creep:Creep", "facter": 0.3}}, schema)


def test_schema_leaves_of_a_missing_module_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", "--leaves", "no_such_leaves_module"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("rowpilot: --leaves no_such_leaves_module: cannot import it") and err.count("\n") == 1


def test_the_schema_accepts_switch_trees_and_rejects_a_bad_case(tmp_path: Path) -> None:
    from rowpilot.trees.schema import tree_schema

    schema = tree_schema()
    jsonschema.validate(yaml.safe_load((TREES_DIR / "headland_rows.yaml").read_text()), schema)
    bad = {"tree": {"switch": "S", "key": "k", "cases": {"A": {"when": {"leaf": "InRow"}}}}}  # no goto, no do
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)
    bad = {"tree": {"switch": "S", "key": "k", "cases": {"A": [{"leaf": "InRow", "treshold": 1}]}}}
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)


def test_the_schema_accepts_declared_state_values() -> None:
    from rowpilot.trees.schema import tree_schema

    schema = tree_schema()
    tree = {"keys": {"/door/state": {"doc": "the door", "values": ["SHUT", "OPEN"]}, "/door/log": "a note"},
            "tree": {"leaf": "Success"}}
    jsonschema.validate(tree, schema)
    tree["keys"]["/door/state"]["valeus"] = ["X"]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(tree, schema)


def test_validate_reports_every_mistake_of_a_file_initial_and_keys_included(tmp_path: Path,
                                                                            capsys: pytest.CaptureFixture[str]) -> None:
    tree = tmp_path / "five.yaml"
    tree.write_text(
        "keys:\n"
        "  /sprayer/state: {doc: what it does, values: [IDLE, SPRAYING], colour: red}\n"
        "initial:\n"
        "  direction: straight\n"
        "  picking/state: TURNNG\n"
        "tree:\n"
        "  sequence: Mission\n"
        "  children:\n"
        "    - leaf: FitRow\n"
        "    - {leaf: InRow, treshold: 3}\n")
    assert main(["validate", str(tree)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert [line.split(": ", 1)[0].rsplit(":", 2)[-2:] for line in lines] == [["2", "65"], ["4", "14"], ["5", "18"],
                                                                             ["9", "13"], ["10", "21"]], lines
    assert "unknown field 'colour'" in lines[0] and "/direction must be a whole number" in lines[1]
    assert "'TURNNG' is not a value of /picking/state" in lines[2] and "'FitRow'" in lines[3] and "'treshold'" in lines[4]
