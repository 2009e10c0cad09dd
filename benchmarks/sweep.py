"""Sweep overhead and speed-up: the same simulated runs in a plain loop, on 1 Dask worker and on 2.

    python benchmarks/sweep.py [--runs N] [--duration S] [--repeat R]

Each repetition times, interleaved: N runs of ``mission.yaml`` in the
default field (seeds 0..N-1, S simulated s each, 100 Hz) in a plain loop
in this process; the same N runs through ``rowpilot sweep``'s engine on a
LocalCluster of 1 worker process; and on 2. The clusters are started before
the clock starts and warmed with one short run (their start-up is printed
apart). Figures: overhead per run (1 worker against the loop) as seconds and
as a share of one run, and the speed-up of 2 workers over the loop. Goals:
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


def plain_loop(runs) -> float:
    """The runs one after another in this process, as a script calling the simulator would."""
    from rowpilot.sim.field import load_field
    from rowpilot.sim.session import Simulation
    from rowpilot.trees import load_tree

    start = time.perf_counter()
    for run in runs:
        sim = Simulation(load_field(run.field), load_tree(run.tree), rate=run.rate, seed=run.seed)
        sim.run(run.duration)
        sim.close()
    return time.perf_counter() - start


def on_cluster(client, spec, runs) -> float:
    from rowpilot.sweep.engine import execute

    rows: list[dict] = []
    start = time.perf_counter()
    execute(client, runs, spec.bundles, spec.overrides, rows.extend)
    elapsed = time.perf_counter() - start
    bad = [r["error"] for r in rows if r.get("error")]
    if bad or len(rows) != len(runs):
        raise SystemExit(f"sweep failed: {bad[:1]} ({len(rows)} rows of {len(runs)})")
    return elapsed


def spread(values: list[float], fmt: str = "{:.2f}") -> str:
    med = statistics.median(values)
    return f"{fmt.format(med)} (range {fmt.format(min(values))}-{fmt.format(max(values))})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    from rowpilot.sweep.engine import check_workers, client_for
    from rowpilot.sweep.spec import load_spec

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.yaml"
        path.write_text(f"fields: [{REPO}/sim/fields/default.yaml]\ntrees: [{REPO}/trees/mission.yaml]\n"
                        f"seeds: {{from: 0, to: {args.runs - 1}}}\nduration: {args.duration}\nbatch: 1\n")
        spec = load_spec(path)
    runs = spec.runs  # their field and tree are absolute paths, which the plain loop reads
    short = [dataclasses.replace(runs[0], duration=1.0)]  # warms each process's imports and caches

    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"dask {version('dask')}, distributed {version('distributed')}, numpy {version('numpy')}")
    print(f"{len(runs)} runs of mission.yaml, default field, {args.duration:g} simulated s at 100 Hz each; "
          f"{args.repeat} repetitions\n")
    t0 = time.perf_counter()
    with client_for(None, 1, dashboard=None) as one:
        t1 = time.perf_counter()
        with client_for(None, 2, dashboard=None) as two:
            t2 = time.perf_counter()
            for c in (one, two):
                check_workers(c)
                on_cluster(c, spec, short * 2)
            plain_loop(short)
            loop, w1, w2 = [], [], []
            for i in range(args.repeat):
                loop.append(plain_loop(runs))
                w1.append(on_cluster(one, spec, runs))
                w2.append(on_cluster(two, spec, runs))
                print(f"  repetition {i + 1}: loop {loop[-1]:.2f} s, 1 worker {w1[-1]:.2f} s, 2 workers {w2[-1]:.2f} s",
                      file=sys.stderr)
    n = len(runs)
    per_run = [t / n for t in loop]
    overhead = [(a - b) / n for a, b in zip(w1, loop)]
    share = [o / p * 100 for o, p in zip(overhead, per_run)]
    speedup = [a / b for a, b in zip(loop, w2)]
    print(f"LocalCluster start-up: 1 worker {t1 - t0:.1f} s, 2 workers {t2 - t1:.1f} s (once per sweep)")
    print(f"one run in a plain loop:        {spread(per_run)} s  ({args.duration / statistics.median(per_run):.0f}x real time)")
    print(f"sweep on 1 worker, per run:     {spread([t / n for t in w1])} s")
    print(f"overhead per run (1 worker):    {spread(overhead, '{:+.3f}')} s = {spread(share, '{:+.1f}')} % of a run   (goal <= 2 %)")
    print(f"speed-up on 2 workers vs loop:  {spread(speedup)}x   (goal >= 1.8x)")
    print(f"2 workers vs 1 worker:          {spread([a / b for a, b in zip(w1, w2)])}x")


if __name__ == "__main__":
    main()
