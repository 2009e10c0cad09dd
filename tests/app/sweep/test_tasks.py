"""A worker's task: each run as ``rowpilot sim --metrics`` runs it, a failing run a row with its error."""

from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np

from rowpilot.app.cli import main
from rowpilot.app.sweep import tasks
from rowpilot.app.sweep.results import WALL_COLUMNS, flatten_metrics
from rowpilot.app.sweep.spec import load_spec

SPEC = """
fields: [fields/plants.yaml]
trees: [trees/mission.yaml]
seeds: [4]
duration: 3
flags: [basketFull@1]
overrides:
  rows:
    - {robot.goals.speed_multiplier: 0.3}
    - {MotorsOut.sink: nowhere}
"""


def test_a_run_is_what_rowpilot_sim_metrics_reports(write_spec, study: Path, tmp_path: Path, monkeypatch):
    spec = load_spec(write_spec(SPEC.replace("robot.goals.speed_multiplier: 0.3", "GoalHandler.side_goal: 450")))
    run = spec.runs[0]
    row = tasks.run_one(run, spec.bundles, spec.overrides)
    assert row["error"] == "" and row["worker"].startswith("local:") and row["wall_s"] > 0
    monkeypatch.chdir(study)
    metrics = tmp_path / "m.json"
    assert main(["sim", "fields/plants.yaml", "--tree", "trees/mission.yaml", "--seed", "4", "--duration", "3",
                 "--flag", "basketFull@1", "--metrics", str(metrics), "--quiet"]) == 0
    expected = flatten_metrics(json.loads(metrics.read_text()))
    got = {k: v for k, v in row.items() if k in expected}
    assert set(expected) <= set(row)
    for col in WALL_COLUMNS:
        expected.pop(col, None), got.pop(col, None)
    assert got == expected
    assert row["go_home.first_ran"] is not None  # the flag schedule reached the run


def test_a_failing_run_is_a_row_with_its_error(write_spec):
    spec = load_spec(write_spec(SPEC))
    rows = tasks.run_batch(spec.runs, spec.bundles, spec.overrides)
    assert [r["key"] for r in rows] == [r.key for r in spec.runs]
    assert rows[0]["error"] == "" and rows[0]["robot.goals.speed_multiplier"] == 0.3
    # The runner's TreeSetupError (a RuntimeError) names the leaf that could not set up.
    assert rows[1]["error"].startswith("TreeSetupError: the tree cannot start here: MotorsOut: no motor sink bound as 'nowhere'")
    assert rows[1]["MotorsOut.sink"] == "nowhere" and "aisles_completed" not in rows[1]


def test_the_process_generators_are_seeded_per_run_not_per_worker(write_spec):
    spec = load_spec(write_spec(SPEC.replace("seeds: [4]", "seeds: [4, 5]")))
    a, b = spec.runs[0], spec.runs[1]

    def draws(run):
        tasks.seed_globals(run)
        return random.random(), float(np.random.random())

    first = draws(a)
    np.random.random(1000), random.random()  # whatever ran before on this worker
    assert draws(a) == first
    assert draws(b) != first


def test_bundles_are_written_once_and_do_not_need_the_spec_folder(write_spec, study: Path, tmp_path: Path, monkeypatch):
    import shutil

    spec = load_spec(write_spec(SPEC))
    shutil.rmtree(study / "trees")  # a worker on another machine has none of these files
    shutil.rmtree(study / "fields")
    monkeypatch.setattr(tasks.tempfile, "gettempdir", lambda: str(tmp_path))
    monkeypatch.setattr(tasks, "_EXTRACTED", {})
    rows = tasks.run_batch(spec.runs[:1], spec.bundles, spec.overrides)
    assert rows[0]["error"] == ""
    root = tasks.bundle_root()
    assert root.parent == tmp_path
    assert sorted(p.name for p in root.iterdir()) == sorted({spec.runs[0].field_bundle, spec.runs[0].tree_bundle})
    tasks._EXTRACTED.clear()  # another worker process on the same machine
    assert tasks.run_batch(spec.runs[:1], spec.bundles, spec.overrides)[0]["error"] == ""
    assert len(list(root.iterdir())) == 2  # reused, not written again
    tree = root / spec.runs[0].tree_bundle
    assert (tree / "mission.yaml").read_bytes() == dict(spec.bundles[spec.runs[0].tree_bundle].files)["mission.yaml"]


def test_runs_in_one_worker_process_are_one_at_a_time(write_spec):
    """A worker with several threads shares py_trees' one blackboard: its runs must not overlap."""
    from concurrent.futures import ThreadPoolExecutor

    spec = load_spec(write_spec(SPEC.replace("seeds: [4]", "seeds: [4, 5, 6]").replace(
        "    - {MotorsOut.sink: nowhere}\n", "")))
    alone = [tasks.run_one(r, spec.bundles, spec.overrides) for r in spec.runs]
    with ThreadPoolExecutor(3) as pool:
        together = list(pool.map(lambda r: tasks.run_one(r, spec.bundles, spec.overrides), spec.runs))
    strip = lambda rows: [{k: v for k, v in r.items() if k not in WALL_COLUMNS} for r in rows]  # noqa: E731
    assert strip(together) == strip(alone)
    assert all(r["error"] == "" for r in together)
