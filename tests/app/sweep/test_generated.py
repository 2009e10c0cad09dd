"""Sweep specs that draw their fields from a generator spec, with an operator; the summary per profile."""

from __future__ import annotations

from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.app.sweep import summary
from rowpilot.app.sweep.spec import load_spec
from rowpilot.app.sweep.tasks import run_one
from rowpilot.core.yamlfile import FileError
from rowpilot.sim.generate import field_text, load_generator

SPEC = """
name: drawn
fields: [{generate: fields/generators/realistic.yaml, count: 4, first: 10}, fields/default.yaml]
trees: [trees/field_mission.yaml]
seeds: field
duration: 5
operator: 60
"""


def test_generated_fields_are_drawn_at_load_and_sent_as_their_text(write_spec, study: Path) -> None:
    spec = load_spec(write_spec(SPEC))
    assert [r.field for r in spec.runs] == [*(f"fields/generators/realistic.yaml#{n}" for n in range(10, 14)),
                                            "fields/default.yaml"]
    assert [r.seed for r in spec.runs] == [10, 11, 12, 13, 0]  # seeds: field -> each field's own seed
    assert {r.operator for r in spec.runs} == {60.0}
    gen = load_generator(study / "fields" / "generators" / "realistic.yaml")
    for r in spec.runs[:4]:
        bundle = spec.bundles[r.field_bundle]
        (name, data), = bundle.files
        assert data.decode() == field_text(gen, r.seed)
        assert r.group.startswith("fields/generators/realistic.yaml [") and r.generated == ("fields/generators/realistic.yaml", r.seed)
    assert spec.runs[4].group is None
    # the operator is part of what a run's result depends on
    again = load_spec(write_spec(SPEC.replace("operator: 60", "operator: 30"), "other.yaml"))
    assert [a.key for a in again.runs] != [r.key for r in spec.runs]


def test_a_generated_run_reproduces_with_the_command_the_dry_run_prints(write_spec, study: Path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(study)
    write_spec(SPEC)
    assert main(["sweep", "spec.yaml", "--dry-run"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].endswith("rowpilot field generate fields/generators/realistic.yaml --seed 10 -o realistic-10.yaml && "
                           "rowpilot sim realistic-10.yaml --tree trees/field_mission.yaml --seed 10 --duration 5 "
                           "--rate 100 --operator 60")


def test_a_worker_runs_a_generated_field_with_the_operator(write_spec) -> None:
    spec = load_spec(write_spec(SPEC))
    row = run_one(spec.runs[0], spec.bundles, spec.overrides)
    assert row["error"] == "" and row["operator"] == 60.0 and row["group"] == spec.runs[0].group
    assert row["interventions.count"] == 0 and row["distance_m"] > 0


@pytest.mark.parametrize("change, message", [
    ("count: 4, first: 10", "spec.yaml:2:62: 'count' (fields to draw) is an integer >= 1"),
    ("generate: fields/generators/realistic.yaml", "spec.yaml:2:21: no such generator spec: fields/nope.yaml"),
    ("operator: 60", "spec.yaml:6:11: 'operator' (sim --operator: seconds before a call for help is answered) is a number >= 0, not -1"),
])
def test_mistakes_are_file_line_col(write_spec, study: Path, change: str, message: str) -> None:
    bad = {"count: 4, first: 10": "count: 0, first: 10", "generate: fields/generators/realistic.yaml": "generate: fields/nope.yaml",
           "operator: 60": "operator: -1"}[change]
    with pytest.raises(FileError) as exc:
        load_spec(write_spec(SPEC.replace(change, bad)))
    assert str(exc.value).replace(str(study) + "/", "") == message


def row(group: str, field: str, **metrics):
    base = {"field": field, "group": group, "tree": "t.yaml", "flags": "field", "error": "", "aisles": 4}
    base.update(metrics)
    return base


def test_the_summary_groups_generated_fields_by_profile_and_pools_them() -> None:
    rows = [
        row("g.yaml [curved plants]", "g.yaml#0", aisles_completed=4, distance_m=600.0, **{"interventions.count": 1}),
        row("g.yaml [curved plants]", "g.yaml#1", aisles_completed=3, distance_m=400.0, **{"interventions.count": 0}),
        row("g.yaml [straight edges]", "g.yaml#2", aisles_completed=4, distance_m=1500.0, **{"interventions.count": 0}),
        row("f.yaml", "f.yaml", aisles_completed=4, distance_m=50.0),
    ]
    groups = summary.summarise(rows, [])
    assert [g["field"] for g in groups] == ["g.yaml [curved plants]", "g.yaml [straight edges]", "f.yaml", "g.yaml [all]"]
    by = {g["field"]: g for g in groups}
    assert by["g.yaml [curved plants]"]["aisles_pct"] == 87.5 and by["g.yaml [curved plants]"]["m_per_call"] == 1000.0
    assert by["g.yaml [straight edges]"]["m_per_call"] is None
    pooled = by["g.yaml [all]"]
    assert (pooled["n"], pooled["calls"], pooled["m_per_call"]) == (3, 1, 2500.0)
    table = {r[0]: r for r in summary.table_rows(groups)}
    assert table["g.yaml [all]"][-3:] == ("2.50", "1 (1/3)", "2500")
