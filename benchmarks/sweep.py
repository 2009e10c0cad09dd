"""Sweep overhead and speed-up: the same simulated runs in a plain loop, on 1 Dask worker and on 2.

    python benchmarks/sweep.py [--runs N] [--duration S] [--repeat R]

Each repetition times, interleaved: N runs of ``mission.yaml`` in the
default field (seeds 0..N-1, S simulated s each, 100 Hz) in a plain loop
in this process; the same N runs through ``rowpilot sweep``'s engine on a
LocalCluster of 1 worker process; and on 2. Each cluster is started and
warmed with a short run before the clock starts (start-up, 2-4 s, is once
per sweep). Wall time, and CPU time of every process involved (a machine
shared with other work stretches wall time, not CPU time). Figures: the
overhead per run (1 worker against the loop) in wall and CPU time, as
seconds and as a share of one run; the dispatch per run (the 1-worker
sweep's wall time less the time its rows say the runs took inside the
worker, which other work on the machine inflates least); and the speed-up
of 2 workers over the loop and over 1 worker. Goals:
overhead at most 2 % of a 60 s simulated run, speed-up at least 1.8 on 2
cores. Prints medians and ranges; asserts nothing.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import statistics
import sys
import tempfile
import time
from importlib.metadata import version
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def cpu_seconds() -> float:
    """CPU time of this process and all its children (the LocalCluster's scheduler runs in here, its workers below)."""
    import psutil

    me = psutil.Process()
    total = 0.0
    for p in (me, *me.children(recursive=True)):
        try:
            t = p.cpu_times()
        except psutil.NoSuchProcess:
            continue
        total += t.user + t.system
    return total


def plain_loop(runs) -> tuple[float, float]:
    """(wall s, CPU s) of the runs one after another in this process, as a script calling the simulator would."""
    from rowpilot.sim.field import load_field
    from rowpilot.app.sessions.sim import Simulation
    from rowpilot.trees import load_tree

    cpu, start = cpu_seconds(), time.perf_counter()
    for run in runs:
        sim = Simulation(load_field(run.field), load_tree(run.tree), rate=run.rate, seed=run.seed)
        sim.run(run.duration)
        sim.close()
    return time.perf_counter() - start, cpu_seconds() - cpu


def on_cluster(workers: int, spec, runs, warm) -> tuple[float, float, float]:
    """(wall s, CPU s of every process, wall s inside the tasks' runs) through the sweep engine on a new, warmed LocalCluster."""
    from rowpilot.app.sweep.engine import check_workers, client_for, execute

    rows: list[dict] = []
    with client_for(None, workers, dashboard=None) as client:
        check_workers(client)
        execute(client, warm * workers, spec.bundles, spec.overrides, rows.extend)
        rows.clear()
        cpu, start = cpu_seconds(), time.perf_counter()
        execute(client, runs, spec.bundles, spec.overrides, rows.extend)
        wall, cpu = time.perf_counter() - start, cpu_seconds() - cpu
    bad = [r["error"] for r in rows if r.get("error")]
    if bad or len(rows) != len(runs):
        raise SystemExit(f"sweep failed: {bad[:1]} ({len(rows)} rows of {len(runs)})")
    return wall, cpu, sum(r["wall_s"] for r in rows)


def spread(values: list[float], fmt: str = "{:.2f}") -> str:
    med = statistics.median(values)
    return f"{fmt.format(med)} ({fmt.format(min(values))} to {fmt.format(max(values))})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="a smoke run in seconds (tests/benchmarks/): not figures")
    args = ap.parse_args()
    if args.quick:
        args.runs, args.duration, args.repeat = 2, 2.0, 1

    from rowpilot.app.sweep.spec import load_spec

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.yaml"
        path.write_text(f"fields: [{REPO}/sim/fields/default.yaml]\ntrees: [{REPO}/trees/mission.yaml]\n"
                        f"seeds: {{from: 0, to: {args.runs - 1}}}\nduration: {args.duration}\nbatch: 1\n")
        spec = load_spec(path)
    runs = spec.runs  # their field and tree are absolute paths, which the plain loop reads
    warm = [dataclasses.replace(runs[0], duration=1.0)]  # each process's imports and caches, before the clock

    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"dask {version('dask')}, distributed {version('distributed')}, numpy {version('numpy')}; "
          f"load average {os.getloadavg()[0]:.1f} at the start")
    print(f"{len(runs)} runs of mission.yaml, default field, {args.duration:g} simulated s at 100 Hz each; "
          f"{args.repeat} repetitions, interleaved\n")
    plain_loop(warm)
    loop, w1, w2 = [], [], []
    for i in range(args.repeat):
        loop.append(plain_loop(runs))
        w1.append(on_cluster(1, spec, runs, warm))
        w2.append(on_cluster(2, spec, runs, warm))
        print(f"  repetition {i + 1}: wall (CPU) s: loop {loop[-1][0]:.2f} ({loop[-1][1]:.2f}), "
              f"1 worker {w1[-1][0]:.2f} ({w1[-1][1]:.2f}), 2 workers {w2[-1][0]:.2f} ({w2[-1][1]:.2f})", file=sys.stderr)
    n = len(runs)
    per_run = [w / n for w, _ in loop]
    over_wall = [(a[0] - b[0]) / n for a, b in zip(w1, loop)]
    over_cpu = [(a[1] - b[1]) / n for a, b in zip(w1, loop)]
    print(f"one run in a plain loop:             {spread(per_run)} s wall, "
          f"{spread([c / n for _, c in loop])} s CPU ({args.duration / statistics.median(per_run):.0f}x real time)")
    print(f"overhead per run, 1 worker, wall:    {spread(over_wall, '{:+.3f}')} s = "
          f"{spread([o / p * 100 for o, p in zip(over_wall, per_run)], '{:+.1f}')} % of a run   (goal <= 2 %)")
    print(f"overhead per run, 1 worker, CPU:     {spread(over_cpu, '{:+.3f}')} s = "
          f"{spread([o / (c / n) * 100 for o, (_, c) in zip(over_cpu, loop)], '{:+.1f}')} % of a run "
          "(all processes: scheduler, nanny, worker)")
    dispatch = [(w - inside) / n for w, _, inside in w1]
    print(f"dispatch per run, 1 worker:          {spread(dispatch, '{:.3f}')} s = "
          f"{spread([d / p * 100 for d, p in zip(dispatch, per_run)], '{:.2f}')} % of a run "
          "(the sweep's wall time less the time inside the runs)")
    print(f"speed-up, 2 workers vs the loop:     {spread([a[0] / b[0] for a, b in zip(loop, w2)])}x   (goal >= 1.8x)")
    print(f"speed-up, 2 workers vs 1 worker:     {spread([a[0] / b[0] for a, b in zip(w1, w2)])}x")
    print(f"load average at the end: {os.getloadavg()[0]:.1f} (other work on the machine slows the parallel runs)")


if __name__ == "__main__":
    main()
