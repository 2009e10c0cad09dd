"""Rows: metrics flattened to scalar columns; the journal, CSV and Parquet files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rowpilot.app.sweep import results
from rowpilot.app.sweep.results import Journal, columns, flatten_metrics


def test_flatten_nested_points_and_lists():
    metrics = {
        "field": "default strawberry field", "tree": "t.yaml", "seed": 3, "rate": 100.0,
        "aisles_completed": 2, "left_field": None,
        "cross_track_interior_cm": {"rms": 0.9, "max": 2.6, "samples": 10},
        "min_clearance_at": [9.74, 0.08],
        "module_seconds": {"Picking": 55.0, "Idle": 0.3},
        "collision_list": [{"t": 56.5, "x": 9.74, "object": "plant line"}],
        "go_home": {"states": [[150.0, "INROW"], [151.0, "TURNTOHOME"]], "at": [1.0, 2.0]},
        "go_home_episodes": [
            {"flag": "basketFull", "start_s": 60.0, "arrived_s": 80.5, "stop_error_m": 0.12, "resumed_aisle": True},
            {"flag": "batteryLow", "start_s": 200.0, "arrived_s": None, "stop_error_m": None, "resumed_aisle": False},
            {"flag": "basketFull", "start_s": 300.0, "arrived_s": 330.0, "stop_error_m": 0.25, "resumed_aisle": True},
        ],
    }
    flat = flatten_metrics(metrics)
    assert flat == {
        "field_name": "default strawberry field", "aisles_completed": 2, "left_field": None,
        "cross_track_interior_cm.rms": 0.9, "cross_track_interior_cm.max": 2.6, "cross_track_interior_cm.samples": 10,
        "min_clearance_at.0": 9.74, "min_clearance_at.1": 0.08,
        "module_seconds.Picking": 55.0, "module_seconds.Idle": 0.3,
        "collision_list.count": 1, "collision_list.t.max": 56.5, "collision_list.x.max": 9.74,
        "collision_list.object": "plant line",
        "go_home.states.count": 2, "go_home.at.0": 1.0, "go_home.at.1": 2.0,
        "go_home_episodes.count": 3, "go_home_episodes.start_s.max": 300.0,
        "go_home_episodes.arrived_s.null": 1, "go_home_episodes.arrived_s.max": 330.0,
        "go_home_episodes.stop_error_m.null": 1, "go_home_episodes.stop_error_m.max": 0.25,
        "go_home_episodes.resumed_aisle.true": 2, "go_home_episodes.flag": "basketFull | batteryLow | basketFull",
    }
    assert all(not isinstance(v, (list, dict)) for v in flat.values())


def test_flatten_the_simulators_own_metrics():
    from rowpilot.sim.field import load_field
    from rowpilot.app.sessions.sim import Simulation

    sim = Simulation(load_field(), seed=0)
    result = sim.run(2.0)
    sim.close()
    flat = flatten_metrics(result)
    assert all(v is None or isinstance(v, (str, bool, int, float)) for v in flat.values())
    for col in ("aisles_completed", "collisions", "cross_track_cm.rms", "final_pose.x", "headland_turns.count",
                "distance_m", "ticks"):
        assert col in flat
    assert flat["ticks"] == 200


def test_columns_put_identity_and_overrides_first_and_union_the_metrics():
    rows = [{"key": "a", "field": "f", "x.y": 1, "error": "", "wall_s": 1.0, "worker": "w", "P.q": 1},
            {"key": "b", "field": "f", "z": 2, "x.y": 3, "error": "boom", "P.q": 2}]
    assert columns(rows, ["P.q"]) == [*results.ID_COLUMNS, "P.q", "x.y", "z", "wall_s", "worker", "error"]


def test_csv_and_parquet_hold_the_same_rows(tmp_path: Path):
    rows = [{"key": "a", "seed": 0, "flags": "field", "m": 1.5, "n": None, "ok": True, "error": ""},
            {"key": "b", "seed": 1, "flags": "", "m": 2, "n": "text", "ok": False, "error": "ValueError: x"}]
    cols = ["key", "seed", "flags", "m", "n", "ok", "error"]
    results.write_csv(tmp_path / "runs.csv", rows, cols)
    back = results.read_csv(tmp_path / "runs.csv")
    assert back == [{"key": "a", "seed": "0", "flags": "field", "m": "1.5", "n": "", "ok": "True", "error": ""},
                    {"key": "b", "seed": "1", "flags": "", "m": "2", "n": "text", "ok": "False", "error": "ValueError: x"}]
    assert results.parquet_available(), "pyarrow comes with the sweep extra"
    assert results.write_parquet(tmp_path / "runs.parquet", rows, cols)
    import pyarrow.parquet as pq

    table = pq.read_table(tmp_path / "runs.parquet").to_pylist()
    assert table == [dict(rows[0], m=1.5), dict(rows[1], m=2.0)]


def test_without_pyarrow_there_is_no_parquet(tmp_path: Path, monkeypatch):
    monkeypatch.setattr(results, "parquet_available", lambda: False)
    assert not results.write_parquet(tmp_path / "runs.parquet", [{"a": 1}], ["a"])
    assert not (tmp_path / "runs.parquet").exists()


def test_the_journal_survives_a_torn_last_line(tmp_path: Path):
    j = Journal(tmp_path / "runs.jsonl")
    j.append([{"key": "a", "v": 1}, {"key": "b", "v": 2}])
    j.close()
    with open(j.path, "a") as fh:
        fh.write('{"key": "c", "v"')  # killed mid-write
    assert list(Journal(j.path).read()) == ["a", "b"]
    j2 = Journal(j.path)
    j2.append([{"key": "c", "v": 3}, {"key": "a", "v": 4}])
    j2.close()
    rows = Journal(j.path).read()
    assert rows == {"a": {"key": "a", "v": 4}, "b": {"key": "b", "v": 2}, "c": {"key": "c", "v": 3}}
    assert all(json.loads(line) for line in j.path.read_text().splitlines()[:2])


@pytest.mark.parametrize("value,cell", [(None, ""), (float("nan"), ""), ([1, 2], "[1, 2]"), ("x", "x"), (0, 0)])
def test_cells(value, cell):
    assert results._cell(value) == cell
