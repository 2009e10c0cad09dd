"""What GoHome costs the simulator: the field mission with and without its GoHome subtree, side by side.

    python benchmarks/go_home.py [--seconds 60] [--repeats 3]

The GoHome subtree runs Localise (dead reckoning and a scan fix every 0.1 s)
on every tick the module selector reaches it, so it costs even when the robot
is picking. Runs alternate between the two trees so both see the same load;
the figures are medians and ranges of the real-time factor (simulated seconds
per wall second) of headless runs in the default field at 100 Hz, and of
Localise's own time per tick.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import tempfile
import time
from pathlib import Path

from rowpilot.behaviours.pose import Localise
from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import load_tree

TREES = Path(__file__).resolve().parents[1] / "trees"


def without_go_home(tmp: Path) -> Path:
    """field_mission.yaml with the GoHome subtree left out, written beside the shipped files' copies."""
    text = (TREES / "field_mission.yaml").read_text()
    lines = [ln for ln in text.splitlines() if "subtree: field_go_home.yaml" not in ln]
    out = tmp / "field_mission_no_home.yaml"
    out.write_text("\n".join(lines) + "\n")
    for source in TREES.glob("*.yaml"):  # every file the mission includes (Picking, the turn, the recovery...)
        if source.name != "field_mission.yaml":
            (tmp / source.name).write_text(source.read_text())
    return out


def run(tree_path: Path, seconds: float) -> tuple[float, float, int]:
    """(real-time factor, Localise seconds, ticks) of one headless run."""
    field = dataclasses.replace(load_field(DEFAULT_FIELD), flags=())
    spent = [0.0]
    inner = Localise.update

    def timed(self):  # the class's method, patched before the engine binds it
        t0 = time.perf_counter()
        try:
            return inner(self)
        finally:
            spent[0] += time.perf_counter() - t0

    Localise.update = timed  # type: ignore[method-assign]
    try:
        sim = Simulation(field, load_tree(tree_path), rate=100.0)
        t0 = time.perf_counter()
        sim.run(seconds)
        wall = time.perf_counter() - t0
        sim.close()
    finally:
        Localise.update = inner  # type: ignore[method-assign]
    return seconds / wall, spent[0], int(seconds * 100)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="a smoke run in seconds (tests/benchmarks/): not figures")
    args = ap.parse_args()
    if args.quick:
        args.seconds, args.repeats = 3.0, 1
    with tempfile.TemporaryDirectory() as tmp:
        bare = without_go_home(Path(tmp))
        with_home, without, per_tick = [], [], []
        for _ in range(args.repeats):
            f, spent, ticks = run(TREES / "field_mission.yaml", args.seconds)
            with_home.append(f)
            per_tick.append(spent / ticks * 1e6)
            without.append(run(bare, args.seconds)[0])
    ratio = [a / b for a, b in zip(with_home, without)]

    def show(xs: list[float], unit: str = "") -> str:
        return f"median {statistics.median(xs):.1f}{unit} (range {min(xs):.1f}-{max(xs):.1f})"

    print(f"field_mission.yaml with GoHome, {args.seconds:.0f} s at 100 Hz: {show(with_home, 'x')} real time")
    print(f"the same without the GoHome subtree:             {show(without, 'x')} real time")
    print(f"ratio with / without:                            {show(ratio)}")
    print(f"Localise per tick (fix every 0.1 s included):    {show(per_tick, ' us')}")


if __name__ == "__main__":
    main()
