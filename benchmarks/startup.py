"""Start-up time of the command line: ``rowpilot --help`` against a bare interpreter, side by side.

Prints medians and spread of wall time over interleaved rounds (this machine
is shared: the ratio to ``python -c pass`` is the figure to compare). Asserts
nothing.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

ROUNDS = 2 if "--quick" in sys.argv[1:] else 15  # --quick: a smoke run (tests/benchmarks/), not figures
MISSION = str(Path(__file__).resolve().parents[1] / "trees" / "mission.yaml")
CASES = {
    "python -c pass": [sys.executable, "-c", "pass"],
    "rowpilot --help": [sys.executable, "-m", "rowpilot", "--help"],
    "rowpilot sim --help": [sys.executable, "-m", "rowpilot", "sim", "--help"],
    "rowpilot validate trees/mission.yaml": [sys.executable, "-m", "rowpilot", "validate", MISSION],
}


def main() -> None:
    times: dict[str, list[float]] = {name: [] for name in CASES}
    for _ in range(ROUNDS):
        for name, cmd in CASES.items():
            start = time.perf_counter()
            subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
            times[name].append(time.perf_counter() - start)
    base = statistics.median(times["python -c pass"])
    print(f"{'command':40} {'median ms':>10} {'min..max ms':>16} {'over bare python':>17}")
    for name, t in times.items():
        med = statistics.median(t)
        print(f"{name:40} {med * 1e3:10.1f} {min(t) * 1e3:7.1f}..{max(t) * 1e3:<7.1f} {(med - base) * 1e3:+14.1f} ms")


if __name__ == "__main__":
    main()
