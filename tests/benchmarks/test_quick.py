"""Every benchmark script runs, in its quick mode (``--quick``): a script nobody runs rots (issue 23:
benchmarks/tick.py crashed at its simulator section for weeks). Figures are not checked: a benchmark
asserts nothing, and a timed test would be a lottery on a shared machine."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
HARNESSES = {"fast_vs_plain.py", "probes.py"}  # run through leaves.py and localise.py; instructions.py --leaves
SCRIPTS = sorted(p.name for p in (REPO / "benchmarks").glob("*.py") if p.name not in HARNESSES)
# Over pseudo-terminals and sockets against the wall clock, mostly waiting: with the wall-clock set.
WALLCLOCK = {"hardware.py", "safety.py"}


def test_every_script_is_here() -> None:
    assert {"tick.py", "sim.py", "hardware.py", "sweep.py", "trees.py"} <= set(SCRIPTS)


@pytest.mark.slow
@pytest.mark.parametrize("script", [pytest.param(s, marks=[pytest.mark.wallclock] if s in WALLCLOCK else [])
                                    for s in SCRIPTS])
def test_the_script_runs_in_its_quick_mode(script: str) -> None:
    proc = subprocess.run([sys.executable, str(REPO / "benchmarks" / script), "--quick"], cwd=REPO,
                          capture_output=True, text=True, timeout=900, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, f"benchmarks/{script} --quick: exit {proc.returncode}\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}"
    assert "Traceback" not in proc.stderr, proc.stderr[-4000:]
    assert proc.stdout.strip(), f"benchmarks/{script} --quick printed nothing"
