"""How long the shipped scenarios take: each one's wall and CPU time in this process, and the fast set's.

    python benchmarks/scenarios.py [--rounds R] [--all] [--quick]

One scenario at a time (``rowpilot test -j 1`` runs them so), the median over
rounds; ``--all`` includes the slow ones (a whole field: minutes). Prints the
figures for docs/testing-missions.md with the machine and its load; asserts nothing.
``--quick`` (tests/benchmarks/) runs the first fast scenario once: a smoke run, not figures.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

from rowpilot.app.testing.run import run_scenario
from rowpilot.app.testing.scenario import find_scenarios, load_scenario

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--all", action="store_true", help="the slow scenarios too")
    ap.add_argument("--quick", action="store_true", help="the first fast scenario, once: a smoke run, not figures")
    args = ap.parse_args()
    if args.quick:
        args.rounds, args.all = 1, False
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; "
          f"load average {os.getloadavg()[0]:.1f} at the start")
    total_wall = total_cpu = 0.0
    for path in find_scenarios([REPO / "scenarios"]):
        sc, _ = load_scenario(path)
        if sc.slow and not args.all:
            continue
        if args.quick and total_wall:
            break
        walls, cpus, seconds = [], [], 0.0
        for _ in range(args.rounds if not sc.slow else 1):
            w0, c0 = time.perf_counter(), time.process_time()
            out = run_scenario(path)
            walls.append(time.perf_counter() - w0)
            cpus.append(time.process_time() - c0)
            assert out.passed, f"{path}: {out.broken or out.error}"
            seconds = out.seconds
        wall, cpu = statistics.median(walls), statistics.median(cpus)
        total_wall += wall
        total_cpu += cpu
        print(f"  {path.relative_to(REPO)!s:55s} {seconds:6.1f} s {'simulated' if sc.simulated else 'replayed '}  "
              f"wall {wall:6.2f} s, CPU {cpu:6.2f} s{'  (slow)' if sc.slow else ''}")
    print(f"  one after another: wall {total_wall:.1f} s, CPU {total_cpu:.1f} s; load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
