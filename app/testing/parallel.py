"""Scenarios run side by side: in this process, in worker processes on the local cores, or on a Dask cluster.

py_trees' blackboard is one per process, so scenarios run in processes,
never threads. Locally a process pool takes one scenario at a time (a
scenario is seconds of work; the pool's own cost is a few milliseconds).
With ``--scheduler`` the sweep's Dask code (app/sweep/engine.py) connects and
checks the workers, and each scenario travels as a bundle of its files (the
scenario, its tree and includes, its field or capture), so workers need
rowpilot installed but not our files.
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Callable, Iterable

from rowpilot.app.testing.run import Outcome, run_for_pool
from rowpilot.app.testing.scenario import Scenario
from rowpilot.trees import LoadedTree

Done = Callable[[Outcome], None]


def run_local(paths: list[Path], jobs: int, coverage: bool, records: dict[Path, Path], done: Done) -> None:
    """Run ``paths`` on ``jobs`` processes (1: in this process); ``done`` gets each outcome as it comes."""
    if jobs <= 1 or len(paths) <= 1:
        for p in paths:
            done(run_for_pool(str(p), coverage, _record(records, p)))
        return
    with ProcessPoolExecutor(max_workers=min(jobs, len(paths))) as pool:
        futures = {pool.submit(run_for_pool, str(p), coverage, _record(records, p)): p for p in paths}
        for fut in as_completed(futures):
            done(fut.result())


def _record(records: dict[Path, Path], p: Path) -> str | None:
    r = records.get(p)
    return str(r) if r is not None else None


def default_jobs() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


# -- Dask ------------------------------------------------------------------------------------


def bundle_of(sc: Scenario, loaded: LoadedTree) -> tuple[object, Path]:
    """The files a worker needs for a scenario, and the folder they are relative to here."""
    from rowpilot.app.sweep.spec import Bundle

    files = [sc.path, sc.tree, *loaded.files, *(p for p in (sc.field, sc.capture) if p is not None)]
    paths = sorted({Path(p).resolve() for p in files})
    root = Path(os.path.commonpath([p.parent for p in paths]))
    return Bundle.of(sc.path, list(paths)), root


def run_bundle(bundle: object, coverage: bool) -> Outcome:
    """On a worker: write the bundle's files (once per machine), run the scenario, paths made relative again."""
    from rowpilot.app.sweep.tasks import extract_bundle, one_at_a_time

    path = extract_bundle(bundle)  # type: ignore[arg-type]
    root = path.parent
    for _ in Path(bundle.entry).parts[:-1]:  # type: ignore[attr-defined]
        root = root.parent
    with one_at_a_time():
        out = run_for_pool(str(path), coverage, None)
    out.path = os.path.relpath(out.path, root)
    if out.coverage is not None:
        out.coverage = {os.path.relpath(t, root): d for t, d in out.coverage.items()}
    return out


def run_dask(scheduler: str, items: Iterable[tuple[Path, Scenario, LoadedTree]], coverage: bool, done: Done) -> None:
    """Run the scenarios on the cluster at ``scheduler``; outcomes come back with this machine's paths."""
    from distributed import as_completed as dask_completed

    from rowpilot.app.sweep.engine import check_workers, client_for

    with client_for(scheduler, None) as client:
        check_workers(client)
        futures = {}
        for path, sc, loaded in items:
            bundle, root = bundle_of(sc, loaded)
            fut = client.submit(run_bundle, bundle, coverage, pure=False, retries=0, key=f"scenario-{bundle.digest}")  # type: ignore[attr-defined]
            futures[fut] = (path, root)
        for fut in dask_completed(futures):
            path, root = futures.pop(fut)
            try:
                out = fut.result()
            except Exception as exc:  # noqa: BLE001 - a lost task is a scenario that did not run, said so
                out = Outcome(str(path), "", "", True, None, error=f"the worker failed: {type(exc).__name__}: {exc}")
            out.path = str(path)
            if out.coverage is not None:
                out.coverage = {str((root / t).resolve()): d for t, d in out.coverage.items()}
            done(out)


__all__ = ["run_local", "run_dask", "default_jobs", "bundle_of", "run_bundle"]
