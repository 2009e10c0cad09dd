"""Sweep specs: what runs a spec means, and one line file:line:col for every mistake."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.app.sweep.spec import load_spec
from rowpilot.core.yamlfile import FileError

BASE = """
fields: [fields/default.yaml]
trees: [trees/mission.yaml]
seeds: [0]
duration: 5
"""


def test_product_order_and_identity(write_spec):
    spec = load_spec(write_spec("""
        fields: [fields/*.yaml]
        trees: [trees/mission.yaml, trees/mission_headland.yaml]
        seeds: {from: 2, to: 4}
        duration: 7.5
        rate: 50
        flags: [field, [], [basketFull@20, armBusy@3-4]]
        overrides:
          GoalHandler.side_goal: [440, 460]
    """))
    assert len(spec.runs) == 2 * 2 * 3 * 2 * 3
    first, last = spec.runs[0], spec.runs[-1]
    assert (first.field, first.tree, first.flags, first.overrides, first.seed) == (
        "fields/default.yaml", "trees/mission.yaml", None, (("GoalHandler.side_goal", 440),), 2)
    assert (last.field, last.tree, last.flags, last.overrides, last.seed) == (
        "fields/plants.yaml", "trees/mission_headland.yaml", ("basketFull@20", "armBusy@3-4"),
        (("GoalHandler.side_goal", 460),), 4)
    assert [r.seed for r in spec.runs[:4]] == [2, 3, 4, 2]
    assert spec.runs[1].flags is None and spec.runs[6].flags == ()
    assert {r.duration for r in spec.runs} == {7.5} and {r.rate for r in spec.runs} == {50.0}
    assert len({r.key for r in spec.runs}) == len(spec.runs)
    assert [r.index for r in spec.runs] == list(range(len(spec.runs)))


def test_one_schedule_for_every_run_and_explicit_rows(write_spec):
    spec = load_spec(write_spec(BASE + """
        flags: [basketFull@20]
        overrides:
          rows:
            - {GoalHandler.side_goal: 440}
            - {initial: {next_turn: -1}, InRow.threshold: 1900}
    """.replace("\n        ", "\n")))
    assert [r.flags for r in spec.runs] == [("basketFull@20",)] * 2
    assert [r.overrides for r in spec.runs] == [(("GoalHandler.side_goal", 440),),
                                                (("initial.next_turn", -1), ("InRow.threshold", 1900))]
    assert list(spec.overrides) == ["GoalHandler.side_goal", "initial.next_turn", "InRow.threshold"]


def test_keys_follow_content_not_names(write_spec, study: Path):
    """The resume key hashes the files (subtrees included), not their names."""
    spec = write_spec(BASE)
    key = load_spec(spec).runs[0].key
    assert load_spec(spec).runs[0].key == key
    (study / "trees" / "copy.yaml").write_text((study / "trees" / "mission.yaml").read_text())
    spec.write_text(spec.read_text().replace("trees/mission.yaml", "trees/copy.yaml"))
    assert load_spec(spec).runs[0].key == key
    picking = study / "trees" / "picking.yaml"
    picking.write_text(picking.read_text() + "\n# a comment changes the content\n")
    assert load_spec(spec).runs[0].key != key
    spec.write_text(spec.read_text().replace("duration: 5", "duration: 6"))
    assert len({load_spec(spec).runs[0].key, key}) == 2


def test_bundles_hold_the_subtrees(write_spec):
    spec = load_spec(write_spec(BASE))
    tree = spec.bundles[spec.runs[0].tree_bundle]
    assert tree.entry == "mission.yaml"
    assert {"mission.yaml", "picking.yaml", "go_home.yaml", "idle.yaml"} <= {rel for rel, _ in tree.files}
    assert [rel for rel, _ in spec.bundles[spec.runs[0].field_bundle].files] == ["default.yaml"]


BAD = [
    ("fields: [fields/default.yaml]\ntrees: [trees/mission.yaml]\nseeds: [0]\n", "spec.yaml:1:1: missing 'duration'"),
    (BASE + "durration: 3\n", "spec.yaml:5:1: unknown key 'durration' (did you mean 'duration'?)"),
    (BASE.replace("fields/default.yaml", "fields/nope.yaml"), "spec.yaml:1:10: no such field file: fields/nope.yaml"),
    (BASE.replace("fields/default.yaml", "fields/*.yml"), "spec.yaml:1:10: no field matches 'fields/*.yml'"),
    (BASE.replace("seeds: [0]", "seeds: [0, -1]"), "spec.yaml:3:12: a seed is an integer >= 0"),
    (BASE.replace("seeds: [0]", "seeds: {from: 3, to: 1}"), "spec.yaml:3:22: seeds: 'to' must not be below 'from'"),
    (BASE.replace("seeds: [0]", "seeds: {from: 0, upto: 1}"), "spec.yaml:3:18: unknown key 'upto' in 'seeds'"),
    (BASE.replace("duration: 5", "duration: -5"), "spec.yaml:4:11: 'duration' must be a number above 0"),
    (BASE + "flags: [basketFul@20]\n", "spec.yaml:5:9: flag basketFul@20: unknown flag 'basketFul' (did you mean 'basketFull'?)"),
    (BASE + "flags: [[armBusy@5-2]]\n", "spec.yaml:5:10: flag armBusy@5-2: times must be >= 0 with TO after FROM"),
    (BASE + "overrides:\n  GoalHandler.side_gol: [1]\n",
     "spec.yaml:6:3: GoalHandler.side_gol: leaf GoalHandler (GoalHandler) has no parameter 'side_gol' (did you mean 'side_goal'?)"),
    (BASE + "overrides:\n  GoalHandlr.side_goal: [1]\n",
     "spec.yaml:6:3: GoalHandlr.side_goal: no leaf 'GoalHandlr' in trees/mission.yaml (did you mean 'GoalHandler'?)"),
    (BASE + "overrides:\n  GoalHandler.side_goal: [450, 1.5]\n", "spec.yaml:6:3: GoalHandler.side_goal: must be a whole number, not 1.5"),
    (BASE + "overrides:\n  GoalHandler: [1]\n", "spec.yaml:6:3: an override names a leaf and a parameter"),
    (BASE + "overrides:\n  initial: {next_trun: [1]}\n",
     "spec.yaml:6:13: initial.next_trun: unknown blackboard key '/next_trun' (did you mean '/next_turn'?)"),
    (BASE + "overrides:\n  initial: {next_turn: [right]}\n", "spec.yaml:6:13: initial.next_turn: must be a whole number, not 'right'"),
    (BASE + "overrides:\n  MotorsOut.stop_on: [[]]\n", "spec.yaml:6:3: MotorsOut.stop_on: 'stop_on' names a blackboard key"),
    (BASE + "overrides:\n  rows: []\n", "spec.yaml:6:9: 'rows' is a non-empty list"),
    (BASE + "overrides:\n  GoalHandler.side_goal: [440, 440]\n", "spec.yaml:6:32: GoalHandler.side_goal: value 440 is listed twice"),
    (BASE + "seeds: [1]\n", "spec.yaml:5:1: duplicate key 'seeds' (first at line 3)"),
    (BASE + "trees: [\n", "spec.yaml:6:1: YAML syntax"),
    (BASE + "world: mujuco\n", "spec.yaml:5:8: unknown world 'mujuco' (did you mean 'mujoco'?); the worlds are 2d, mujoco"),
    (BASE + "world: [2d, 2d]\n", "spec.yaml:5:13: world '2d' is listed twice"),
]


@pytest.mark.parametrize("text,message", BAD, ids=[m.split(": ", 1)[1][:40] for _, m in BAD])
def test_bad_specs_give_file_line_col(write_spec, study: Path, text: str, message: str, monkeypatch, capsys):
    path = write_spec(text)
    with pytest.raises(FileError) as exc:
        load_spec(path)
    assert str(exc.value).replace(str(study) + "/", "").startswith(message), str(exc.value)
    monkeypatch.chdir(study)
    assert main(["sweep", "spec.yaml", "--dry-run"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(message), err


def test_a_bad_field_file_is_reported_where_it_is(write_spec, study: Path):
    (study / "fields" / "bad.yaml").write_text("beds: {count: 0, width: 0.8, length: 10}\n")
    with pytest.raises(FileError) as exc:
        load_spec(write_spec(BASE.replace("fields/default.yaml", "fields/bad.yaml")))
    assert str(exc.value).startswith(f"{study}/fields/bad.yaml:1:")


def test_dry_run_lists_runs_with_a_sim_command_that_reproduces_them(write_spec, study: Path, monkeypatch, capsys):
    monkeypatch.chdir(study.parent)
    write_spec(BASE.replace("seeds: [0]", "seeds: [0, 3]") + "flags: [basketFull@2]\n")
    assert main(["sweep", f"{study.name}/spec.yaml", "--dry-run"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == "2 runs"
    assert out[1].endswith(f"rowpilot sim {study.name}/fields/default.yaml --tree {study.name}/trees/mission.yaml "
                           "--seed 3 --duration 5 --rate 100 --flag basketFull@2")


def test_worlds_multiply_the_runs_and_name_them(write_spec, study: Path, monkeypatch, capsys):
    two = load_spec(write_spec(BASE + "world: [2d, mujoco]\n"))
    assert [r.world for r in two.runs] == ["2d", "mujoco"]
    one = load_spec(write_spec(BASE, "plain.yaml"))
    assert one.runs[0].world == "2d" and one.runs[0].key == two.runs[0].key  # a 2D run's key is as it was
    assert two.runs[1].key != two.runs[0].key
    assert two.runs[1].sim_command().endswith("--rate 100 --world mujoco")
    assert not two.runs[0].sim_command().endswith("2d")


def test_a_mujoco_sweep_without_mujoco_is_one_line(write_spec, study: Path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco now raises ImportError
    write_spec(BASE + "world: mujoco\n")
    monkeypatch.chdir(study)
    assert main(["sweep", "spec.yaml", "--dry-run"]) == 2
    assert capsys.readouterr().err == ("spec.yaml:5:8: --world mujoco needs MuJoCo, which is not installed: "
                                       "pip install 'rowpilot[mujoco]' (in a checkout: pip install -e '.[mujoco]')\n")


def test_the_schema_accepts_the_example_and_refuses_mistakes(study: Path):
    import jsonschema
    import yaml

    from rowpilot.app.sweep.schema import sweep_schema

    repo = Path(__file__).resolve().parents[3]
    schema = sweep_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    v = jsonschema.Draft202012Validator(schema)
    example = yaml.safe_load((repo / "sweeps" / "example.yaml").read_text())
    assert not list(v.iter_errors(example))
    full = yaml.safe_load("""
        fields: a.yaml
        trees: [b.yaml]
        seeds: {from: 0, to: 2}
        duration: 5
        flags: [field, [], [basketFull@20, armBusy@3-4.5]]
        overrides: {GoalHandler.side_goal: [1, 2], initial: {next_turn: [1, -1]}}
        world: [2d, mujoco]
    """)
    assert not list(v.iter_errors(full))
    rows = dict(full, overrides={"rows": [{"Mission/GoalHandler.side_goal": 1}, {"initial": {"next_turn": 1}}]})
    assert not list(v.iter_errors(rows))
    for bad in (dict(full, durration=1), dict(full, seeds=[-1]), dict(full, flags=["basketFul@1"]),
                dict(full, overrides={"GoalHandler": [1]}), {k: full[k] for k in ("fields", "trees", "seeds")},
                dict(full, world="3d")):
        assert list(v.iter_errors(bad)), bad


def test_duration_and_flags_from_each_field(write_spec, study: Path):
    (study / "fields" / "short.yaml").write_text((study / "fields" / "default.yaml").read_text()
                                                 .replace("\nduration:", "\n# duration:") + "\nduration: 42\n")
    text = BASE.replace("duration: 5", "duration: field").replace("fields/default.yaml", "fields/*.yaml")
    spec = load_spec(write_spec(text + "flags: field\n"))
    from rowpilot.sim.field import load_field

    want = {f"fields/{p.name}": load_field(p).duration or 300.0 for p in (study / "fields").glob("*.yaml")}
    assert want["fields/short.yaml"] == 42
    assert {r.field: r.duration for r in spec.runs} == want
    assert {r.flags for r in spec.runs} == {None}


def test_an_operator_in_a_mujoco_sweep_is_refused_at_its_line(write_spec, study: Path):
    # The simulated operator takes an obstacle away or puts the robot back: only the 2D world can.
    with pytest.raises(FileError, match=r"spec\.yaml:6:11: 'operator' works in the 2D world only"):
        load_spec(write_spec(BASE + "world: [2d, mujoco]\noperator: 60\n"))
    assert load_spec(write_spec(BASE + "operator: 60\n", "plain.yaml")).runs[0].operator == 60.0
