#!/usr/bin/env python3
"""The test command (the README's second command, and what CI runs): every check, in sets, timed.

    .venv/bin/python tests/run.py [SET ...] [-- PYTEST ARGS]

Sets, in the order they run when none is named:

- ``lint``: the import layers (.importlinter, import-linter) and no private cross-module imports.
- ``docs``: the site builds with ``mkdocs build --strict`` (a broken link or reference fails it).
- ``fast``: every test that is neither slow nor timed against the wall clock, on every core
  (pytest-xdist) in a random order (pytest-randomly).
- ``wallclock``: the tests that time threads, ptys, sockets and processes, in a random order, on
  two workers: they mostly wait (the set used a third of a core, one at a time), so two of them
  still leave a core idle.
- ``slow``: the end-to-end runs (whole simulated missions, hardware in the loop), on every core.
  When both run, the slow set runs *beside* the wall-clock set at the lowest CPU priority
  (``nice 19``): it takes only the cycles the wall-clock tests leave (a nice-0 task that wakes
  preempts it; CFS gives it 1.5 % of a core against one), so the wall-clock bounds see an idle
  machine while the cores the waiting tests leave do the slow set's work. Its output is printed
  when it ends, not mixed into the wall-clock set's.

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
BESIDE = {"slow": "wallclock"}  # set -> the set it runs beside, at the lowest priority, when both are asked
NICE = 19


def mkdocs() -> list[str]:
    os.environ.setdefault("NO_MKDOCS_2_WARNING", "1")  # Material's banner about MkDocs 2, at every build
    site = tempfile.mkdtemp(prefix="rowpilot-site-")
    return [PYTHON, "-m", "mkdocs", "build", "--strict", "--quiet", "--site-dir", site]


def _cpu() -> float:
    """CPU seconds (user and system) of every child process that has ended so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def argv_of(name: str, extra: list[str]) -> list[str]:
    return mkdocs() if name == "docs" else SETS[name] + (extra if name != "lint" else [])


def header(name: str, argv: list[str], note: str = "") -> None:
    print(f"\n=== {name}{note}: {' '.join(argv[1:] if argv[0] == PYTHON else argv)}", flush=True)


def outcome(name: str, argv: list[str], status: int) -> int:
    if name == "docs" and status == 0:
        shutil.rmtree(argv[-1], ignore_errors=True)
    if status == 5:  # pytest collected nothing: a set that runs no test is a failure, not a pass
        print(f"=== {name}: no test collected", flush=True)
        status = 1
    return status


def run(name: str, extra: list[str]) -> tuple[int, float, float]:
    argv = argv_of(name, extra)
    header(name, argv)
    start, cpu = time.monotonic(), _cpu()
    status = subprocess.call(argv, cwd=REPO)
    return outcome(name, argv, status), time.monotonic() - start, _cpu() - cpu


class Beside:
    """A set started in the background at the lowest CPU priority, its output kept in a file until it ends."""

    def __init__(self, name: str, extra: list[str], beside: str) -> None:
        self.name, self.argv = name, argv_of(name, extra)
        header(name, self.argv, f" (beside {beside}, nice {NICE}: its output follows when it ends)")
        self.log = tempfile.TemporaryFile(mode="w+b")
        self.start = time.monotonic()
        self.proc = subprocess.Popen(self.argv, cwd=REPO, stdout=self.log, stderr=subprocess.STDOUT,
                                     preexec_fn=lambda: os.nice(NICE))

    def finish(self) -> tuple[int, float, float]:
        # wait4, not wait(): the CPU time of this set's process tree alone, though another set ran beside it
        _, raw, usage = os.wait4(self.proc.pid, 0)
        self.proc.returncode = os.waitstatus_to_exitcode(raw)
        wall = time.monotonic() - self.start
        header(self.name, self.argv, " (ran beside the set above)")
        self.log.seek(0)
        sys.stdout.flush()
        shutil.copyfileobj(self.log, sys.stdout.buffer)
        sys.stdout.buffer.flush()
        self.log.close()
        return outcome(self.name, self.argv, self.proc.returncode), wall, usage.ru_utime + usage.ru_stime


def main(args: list[str]) -> int:
    extra = args[args.index("--") + 1:] if "--" in args else []
    names = args[: args.index("--")] if "--" in args else args
    unknown = [n for n in names if n not in ORDER]
    if unknown:
        print(f"tests/run.py: unknown set {', '.join(unknown)} (sets: {', '.join(ORDER)})", file=sys.stderr)
        return 2
    chosen = [n for n in ORDER if n in (names or ORDER)]
    # Let the sets' processes write bytecode (an environment may forbid it): pytest then caches its rewritten test
    # modules and Python the package's, so the first set pays for compiling them and the others and every
    # `python -m rowpilot` a test starts do not (a collection took 9.3 s of CPU without the caches, 3.0 s with them).
    os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
    results: dict[str, tuple[int, float, float]] = {}
    started = time.monotonic()
    for name in chosen:
        if BESIDE.get(name) in chosen:
            continue  # started beside its partner, below
        partners = [b for b, partner in BESIDE.items() if partner == name and b in chosen]
        background = {b: Beside(b, extra, name) for b in partners}
        results[name] = run(name, extra)  # its CPU: RUSAGE_CHILDREN, which the unwaited background set is not in yet
        for b, job in background.items():
            results[b] = job.finish()
    elapsed = time.monotonic() - started
    # Wall time depends on what else the machine runs; the CPU time the set's processes used does much less,
    # so a figure taken on a busy machine can still be judged (on idle cores, wall >= CPU / cores).
    print("\n=== durations (wall time; CPU time of the set's processes)")
    for name, (status, seconds, cpu) in results.items():
        note = f"  (beside {BESIDE[name]}, nice {NICE})" if BESIDE.get(name) in results else ""
        print(f"  {name:<10} {seconds:7.1f} s wall  {cpu:7.1f} s CPU  {'ok' if status == 0 else f'FAILED (exit {status})'}{note}")
    cpu = sum(r[2] for r in results.values())
    print(f"  {'total':<10} {elapsed:7.1f} s wall  {cpu:7.1f} s CPU  "
          f"(load average {os.getloadavg()[0]:.1f} at the end, {os.cpu_count()} cores)")
    return max(r[0] for r in results.values())


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
