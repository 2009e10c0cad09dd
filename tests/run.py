#!/usr/bin/env python3
"""The test command (the README's second command, and what CI runs): every check, in sets, timed.

    .venv/bin/python tests/run.py [SET ...] [-- PYTEST ARGS]

Sets, in the order they run when none is named:

- ``lint``: the import layers (.importlinter, import-linter) and no private cross-module imports.
- ``docs``: the site builds with ``mkdocs build --strict`` (a broken link or reference fails it).
- ``fast``: every test that is neither slow nor timed against the wall clock, on every core
  (pytest-xdist) in a random order (pytest-randomly).
- ``wallclock``: the tests that time threads, ptys, sockets and processes, in a random order, on
  two workers and with nothing else: they mostly wait (the set used a third of a core, one at a
  time), so two of them still leave a core idle; beside the CPU-bound sets their bounds would be
  a lottery.
- ``slow``: the end-to-end runs (whole simulated missions, hardware in the loop), on every core.

Each set prints its slowest tests and its wall time; the end prints every set's time and the status.
Arguments after ``--`` go to every pytest set (``tests/run.py fast -- -k capture``).
"""

from __future__ import annotations

import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
WORKERS = str(min(os.cpu_count() or 1, 4))
PYTEST = [PYTHON, "-m", "pytest", "-p", "no:cacheprovider", "--durations=15", "--durations-min=1.0"]
LINT = ["tests/test_layers.py", "tests/test_private_imports.py"]
NOT_LINT = [f"--deselect={path}" for path in LINT]  # the lint set ran them
SETS = {
    "lint": [*PYTEST, "-p", "no:randomly", "-q", *LINT],
    "fast": [*PYTEST, "-m", "not slow and not wallclock", "-n", WORKERS, *NOT_LINT],
    "wallclock": [*PYTEST, "-m", "wallclock", "-n", "2", *NOT_LINT],
    "slow": [*PYTEST, "-m", "slow and not wallclock", "-n", WORKERS, *NOT_LINT],
}
ORDER = ["lint", "docs", "fast", "wallclock", "slow"]


def mkdocs() -> list[str]:
    os.environ.setdefault("NO_MKDOCS_2_WARNING", "1")  # Material's banner about MkDocs 2, at every build
    site = tempfile.mkdtemp(prefix="rowpilot-site-")
    return [PYTHON, "-m", "mkdocs", "build", "--strict", "--quiet", "--site-dir", site]


def _cpu() -> float:
    """CPU seconds (user and system) of every child process that has ended so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(name: str, extra: list[str]) -> tuple[int, float, float]:
    argv = mkdocs() if name == "docs" else SETS[name] + (extra if name != "lint" else [])
    print(f"\n=== {name}: {' '.join(argv[1:] if argv[0] == PYTHON else argv)}", flush=True)
    start, cpu = time.monotonic(), _cpu()
    status = subprocess.call(argv, cwd=REPO)
    if name == "docs" and status == 0:
        shutil.rmtree(argv[-1], ignore_errors=True)
    if status == 5:  # pytest collected nothing: a set that runs no test is a failure, not a pass
        print(f"=== {name}: no test collected", flush=True)
        status = 1
    return status, time.monotonic() - start, _cpu() - cpu


def main(args: list[str]) -> int:
    extra = args[args.index("--") + 1:] if "--" in args else []
    names = args[: args.index("--")] if "--" in args else args
    unknown = [n for n in names if n not in ORDER]
    if unknown:
        print(f"tests/run.py: unknown set {', '.join(unknown)} (sets: {', '.join(ORDER)})", file=sys.stderr)
        return 2
    results = {name: run(name, extra) for name in (names or ORDER)}
    # Wall time depends on what else the machine runs; the CPU time the set's processes used does much less,
    # so a figure taken on a busy machine can still be judged (on idle cores, wall >= CPU / cores).
    print("\n=== durations (wall time; CPU time of the set's processes)")
    for name, (status, seconds, cpu) in results.items():
        print(f"  {name:<10} {seconds:7.1f} s wall  {cpu:7.1f} s CPU  {'ok' if status == 0 else f'FAILED (exit {status})'}")
    wall, cpu = sum(r[1] for r in results.values()), sum(r[2] for r in results.values())
    print(f"  {'total':<10} {wall:7.1f} s wall  {cpu:7.1f} s CPU  "
          f"(load average {os.getloadavg()[0]:.1f} at the end, {os.cpu_count()} cores)")
    return max(r[0] for r in results.values())


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
