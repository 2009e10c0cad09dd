"""Localise, FitRows and ScanPoints: CPU time a tick in the field mission, fast paths against their plain formulations.

    python benchmarks/localise.py [--duration S] [--rounds N] [--against PYTHON]

100 simulated s by default (picking, headland turns, no GoHome); the plain
formulations are those of ``tests/behaviours/plain_pose.py``. How it runs and
what it prints: ``benchmarks/fast_vs_plain.py``. Run it from the repository root.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fast_vs_plain import main  # noqa: E402  (the shared harness, next to this script)

if __name__ == "__main__":
    main(str(Path(__file__).resolve()), __doc__, ("Localise", "FitRows", "ScanPoints"), "tests.behaviours.test_fast_pose", duration=100.0, rounds=5)
