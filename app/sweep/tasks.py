"""What a worker does: run a batch of runs, each as ``rowpilot sim --metrics`` would, one row each.

A task carries its runs and the bundles (file contents) of their fields and
trees, so a worker on another machine needs rowpilot installed but not our
files: each bundle is written once per machine, under the temporary
directory in a folder named by its content digest, and loaded from there. A run that raises becomes a row with its
``error``; it never ends the batch or the sweep.

Seeding: the simulator's sensor noise takes the run's ``seed`` exactly as
``rowpilot sim --seed`` does, so any row can be reproduced on its own. The
process-wide generators (``random``, ``numpy.random``), which rowpilot does
not use but a custom leaf might, are reseeded before each run from a
``numpy.random.SeedSequence`` of the seed and the run's key: a run then
sees the same streams whichever worker runs it and whatever ran before it.
"""

from __future__ import annotations

import dataclasses
import os
import random
import shutil
import tempfile
import threading
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np

from rowpilot import __version__
from rowpilot.app.sweep.overrides import Override, build_tree
from rowpilot.app.sweep.results import base_row, flatten_metrics
from rowpilot.app.sweep.spec import Bundle, Run

_EXTRACTED: dict[str, Path] = {}  # bundle digest -> its directory, per worker process
# py_trees' blackboard is one per process: a worker started with several
# threads (dask worker --nthreads N) must still run one simulation at a time.
_ONE_AT_A_TIME = threading.Lock()


def worker_info() -> dict[str, Any]:
    """What a worker runs (checked before a sweep is sent to a cluster)."""
    import sys

    return {"rowpilot": __version__, "python": sys.version.split()[0], "numpy": np.__version__}


def bundle_root() -> Path:
    """Where workers keep bundles: one folder per content digest, shared by every process and sweep."""
    return Path(tempfile.gettempdir()) / f"rowpilot-sweep-{os.getuid()}"


def _extract(digest: str, bundle: Bundle) -> Path:
    # Content-addressed, so a folder once written is right for every later run: worker
    # processes end without running atexit hooks, and a folder per process would pile up.
    where = _EXTRACTED.get(digest)
    if where is None or not where.is_dir():
        root = bundle_root()
        root.mkdir(mode=0o700, exist_ok=True)
        where = root / digest
        if not where.is_dir():
            part = Path(tempfile.mkdtemp(prefix=f"{digest}.", dir=root))
            for rel, data in bundle.files:
                target = part / rel
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(data)
            try:
                part.rename(where)  # whole or not at all, whichever process gets there first
            except OSError:
                shutil.rmtree(part, ignore_errors=True)
        _EXTRACTED[digest] = where
    return where / bundle.entry


def extract_bundle(bundle: Bundle) -> Path:
    """The bundle's entry file, its files written once per machine (``rowpilot test --scheduler`` ships scenarios so)."""
    return _extract(bundle.digest, bundle)


def one_at_a_time() -> threading.Lock:
    """The lock that keeps a worker's runs one at a time (py_trees' blackboard is one per process)."""
    return _ONE_AT_A_TIME


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return f"local:{os.getpid()}"


def seed_globals(run: Run) -> None:
    """Reseed ``random`` and ``numpy.random`` from (seed, run key), independent of worker and order."""
    ss = np.random.SeedSequence(entropy=run.seed, spawn_key=(int(run.key, 16),))
    state = ss.generate_state(4)
    np.random.seed(state[:2])
    random.seed(int.from_bytes(state.tobytes(), "little"))


def simulate(run: Run, field_path: Path, tree_path: Path, overrides: dict[str, Override]) -> dict[str, Any]:
    """The metrics of ``rowpilot sim FIELD --tree TREE --seed S --duration D --rate R [--flag ...] [--world W] --metrics``."""
    from rowpilot.app.flag_schedule import flag_window
    from rowpilot.sim.field import load_field
    from rowpilot.app.sessions.field_robot import robot_base
    from rowpilot.app.sessions.sim import Simulation

    field = load_field(field_path)
    if run.flags is not None:
        field = dataclasses.replace(field, flags=tuple(flag_window(f) for f in run.flags))
    tree = build_tree(tree_path, {overrides[name]: value for name, value in run.overrides}, display=run.tree,
                      robot_base=robot_base(field))  # the mission's model on the field's geometry
    sim = Simulation(field, tree, rate=run.rate, seed=run.seed, operator=run.operator, world=run.world)
    try:
        if run.until_done:
            from rowpilot.app.sessions.until_done import UntilDone

            result = sim.run(run.duration, on_tick=UntilDone())
        else:
            result = sim.run(run.duration)
    finally:
        sim.close()
    result["tree"] = run.tree
    result["seed"] = run.seed
    result["rate"] = run.rate
    return result


def run_one(run: Run, bundles: dict[str, Bundle], overrides: dict[str, Override]) -> dict[str, Any]:
    """One row: the run's identity, its flattened metrics (or its error), wall_s and worker."""
    with _ONE_AT_A_TIME:
        return _run_one(run, bundles, overrides)


def _run_one(run: Run, bundles: dict[str, Bundle], overrides: dict[str, Override]) -> dict[str, Any]:
    row = base_row(run)
    start = time.perf_counter()
    try:
        seed_globals(run)
        field_path = _extract(run.field_bundle, bundles[run.field_bundle])
        tree_path = _extract(run.tree_bundle, bundles[run.tree_bundle])
        row.update(flatten_metrics(simulate(run, field_path, tree_path, overrides)))
        row["error"] = ""
    except Exception as exc:  # noqa: BLE001 - a failing run is a row, never the end of the sweep
        last = traceback.extract_tb(exc.__traceback__)[-1]
        row["error"] = f"{type(exc).__name__}: {exc} ({Path(last.filename).name}:{last.lineno})"
    row["wall_s"] = round(time.perf_counter() - start, 3)
    row["worker"] = _worker_name()
    return row


def run_batch(runs: list[Run], bundles: dict[str, Bundle], overrides: dict[str, Override]) -> list[dict[str, Any]]:
    """The rows of several runs, in order (one Dask task)."""
    return [run_one(run, bundles, overrides) for run in runs]
