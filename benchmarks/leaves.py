"""LidarIn, ObstacleStop and FollowRoute: CPU time a tick in the field mission, fast paths against plain.

    python benchmarks/leaves.py [--duration S] [--rounds N] [--against PYTHON]

300 simulated s by default (picking, headland turns, the go-home trip from
150 s); the plain formulations are those of ``tests/behaviours/plain_leaves.py``
(and the LIDAR path's older ones, ``tests/plain_paths.py``). How it runs and
what it prints: ``benchmarks/fast_vs_plain.py``. Run it from the repository root.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fast_vs_plain import main  # noqa: E402  (the shared harness, next to this script)

if __name__ == "__main__":
    main(str(Path(__file__).resolve()), __doc__, ("LidarIn", "ObstacleStop", "FollowRoute"), "tests.behaviours.plain_leaves", duration=300.0, rounds=3)
