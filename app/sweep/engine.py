"""Run a sweep's runs on Dask distributed: a LocalCluster, or an existing cluster by address.

Each task is a batch of runs (:func:`rowpilot.app.sweep.tasks.run_batch`); runs
are batched only when they are short, so one task is at least
``TASK_SECONDS`` of work, and never so much that fewer than four tasks per
worker remain to balance. Results are taken as tasks finish and handed to
``on_rows`` (the journal and the progress line). A task lost with its worker
(it died, ran out of memory) becomes rows with that error: the sweep goes on.
"""

from __future__ import annotations

import logging
import math
import os
import sys
from contextlib import contextmanager
from typing import IO, Any, Callable, Iterator

from rowpilot import __version__
from rowpilot.app.commands import UsageError
from rowpilot.app.sweep.overrides import Override
from rowpilot.app.sweep.results import base_row
from rowpilot.app.sweep.spec import Bundle, Run

TASK_SECONDS = 1.0  # the least work worth one task: Dask's own cost per task is a few ms
SIM_SPEED = 25.0  # simulated seconds per CPU second, a low estimate (benchmarks/sim.py)
CONNECT_TIMEOUT = 20.0
#: Dask settings for the LocalCluster: its processes' own periodic work (the event-loop
#: watchdog every 20 ms, the statistical profiler every 10 ms, the system and memory
#: monitors) took 5.8 % of a core beside the runs with 2 workers, 1.6 % with these.
QUIET = {
    "distributed.admin.tick.interval": "500ms",
    "distributed.worker.profile.enabled": False,
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def require_dask() -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise UsageError("rowpilot sweep needs Dask distributed: pip install 'rowpilot[sweep]'") from None


#: Where the LocalCluster's dashboard listens unless the user names an address: this machine only.
DEFAULT_DASHBOARD = "127.0.0.1:8787"
_LOOPBACK = ("127.0.0.1", "localhost", "::1", "[::1]")


def dashboard_address(spec: str | None, out: IO[str] = sys.stderr) -> str | None:
    """The dashboard's listening address: ``:PORT`` (no host) is loopback, not every interface as Dask takes it.

    A wider address is the user's choice, said once at start.
    """
    if spec is None:
        return None
    host, sep, port = spec.rpartition(":")
    if not sep:  # a bare port
        host, port = "", spec
    if not host:
        return f"127.0.0.1:{port}"
    if host not in _LOOPBACK:
        print(f"rowpilot sweep: the dashboard listens on {spec}, beyond this machine: anyone who can reach it "
              "sees the cluster and can act on it", file=out)
    return spec


@contextmanager
def client_for(scheduler: str | None, workers: int | None, dashboard: str | None = DEFAULT_DASHBOARD) -> Iterator[Any]:
    """A Dask client: on a new LocalCluster (one single-threaded worker process per core) or ``scheduler``.

    Everything the LocalCluster opens listens on 127.0.0.1 (the scheduler,
    the workers, their nannies, the dashboard), unless ``dashboard`` names a
    wider address.
    """
    require_dask()
    import dask
    from distributed import Client, LocalCluster

    if scheduler is None:
        dashboard = dashboard_address(dashboard)
        n = workers or os.cpu_count() or 1
        # Without a dashboard the scheduler still serves HTTP (health checks): on any free port.
        quiet = {} if dashboard else {"scheduler_kwargs": {"dashboard": False, "dashboard_address": "127.0.0.1:0"}}
        # Runs are CPU-bound Python: processes, one thread each.
        with dask.config.set(QUIET):  # the nannies hand the config to the worker processes
            # Dask's own logs at CRITICAL only: a run's error comes back to the client as its exception and is
            # reported with the run; at ERROR a worker whose heartbeat crosses the scheduler's close at the end
            # of a sweep prints a traceback ("Failed to communicate with scheduler during heartbeat", a
            # shutdown race of distributed's, seen under load) after a sweep that went well.
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                   dashboard_address=dashboard, silence_logs=logging.CRITICAL, **quiet)
            try:
                with Client(cluster) as client:
                    yield client
            finally:
                cluster.close()
        return
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise UsageError(f"--scheduler {scheduler}: cannot connect: {exc}") from None
    try:
        if workers:
            try:
                client.wait_for_workers(workers, timeout=CONNECT_TIMEOUT * 3)
            except TimeoutError:
                raise UsageError(f"--scheduler {scheduler}: fewer than {workers} workers came") from None
        yield client
    finally:
        client.close()


def check_workers(client: Any) -> dict[str, dict[str, Any]]:
    """Every worker's rowpilot version; UsageError if one cannot import rowpilot or runs another version."""
    from rowpilot.app.sweep.tasks import worker_info

    if not client.scheduler_info().get("workers"):
        client.wait_for_workers(1, timeout=CONNECT_TIMEOUT * 3)
    try:
        info = client.run(worker_info, on_error="return")
    except Exception as exc:  # noqa: BLE001 - whatever the workers say, one line
        raise UsageError(f"the workers cannot run rowpilot: {type(exc).__name__}: {exc}") from None
    for address, got in info.items():
        if isinstance(got, BaseException):
            raise UsageError(f"worker {address} cannot run rowpilot ({type(got).__name__}: {got}); "
                             "install the project on every worker")
        if got["rowpilot"] != __version__:
            raise UsageError(f"worker {address} runs rowpilot {got['rowpilot']}, this is {__version__}")
    return info


def batches(runs: list[Run], workers: int, size: int | None = None) -> list[list[Run]]:
    """Consecutive runs grouped into tasks (see the module docstring)."""
    if not runs:
        return []
    if size is None:
        per_run = max(min(r.duration for r in runs) / SIM_SPEED, 1e-3)
        size = max(1, math.ceil(TASK_SECONDS / per_run))
        size = min(size, max(1, len(runs) // (4 * max(workers, 1))))
    return [runs[i:i + size] for i in range(0, len(runs), size)]


def execute(client: Any, runs: list[Run], bundles: dict[str, Bundle], overrides: dict[str, Override],
            on_rows: Callable[[list[dict[str, Any]]], None], batch: int | None = None) -> None:
    """Run ``runs`` on the client's cluster; ``on_rows`` gets each task's rows as it finishes."""
    from distributed import as_completed

    from rowpilot.app.sweep.tasks import run_batch

    workers = max(len(client.scheduler_info().get("workers", {})), 1)
    groups = batches(runs, workers, batch)
    futures = {}
    for group in groups:
        needed = {d: bundles[d] for r in group for d in (r.field_bundle, r.tree_bundle)}
        # pure=False: rerunning the same runs (e.g. --resume) must run them again.
        fut = client.submit(run_batch, group, needed, overrides, pure=False, retries=0,
                            key=f"runs-{group[0].index}-{group[-1].index}-{group[0].key}")
        futures[fut] = group
    try:
        for fut in as_completed(futures):
            group = futures.pop(fut)
            try:
                rows = fut.result()
            except Exception as exc:  # noqa: BLE001 - a lost task is rows with the error
                rows = []
                for run in group:
                    row = base_row(run)
                    row.update({"error": f"{type(exc).__name__}: {exc}", "wall_s": None, "worker": ""})
                    rows.append(row)
            on_rows(rows)
    finally:
        for fut in futures:
            fut.cancel()
