"""LidarIn, ObstacleStop, HeadlandTurn and FollowRoute: CPU time a tick in the field mission, fast paths against plain.

    python benchmarks/leaves.py [--duration S] [--rounds N] [--against PYTHON]

Runs ``trees/field_mission.yaml`` on the default field at 100 Hz for
``--duration`` simulated seconds (default 300: picking, headland turns, and
the go-home trip from 150 s) in a fresh process per run, and times each of
the four leaves' ``update()`` by the thread's CPU time (``time.thread_time``;
the timer adds about 0.5 us a call), with the shipped fast paths and with the
plain formulations of ``tests/behaviours/plain_leaves.py`` (and the LIDAR
path's older ones, ``tests/plain_paths.py``) patched in, alternately,
``--rounds`` times: median (min-max) in us a tick, and the ratio of the
medians. ``--against PYTHON`` adds a third column, another checkout's
interpreter (say ``/work/main/.venv/bin/python``). Prints figures for the
README; asserts nothing. Run it from the repository root (the plain
formulations live with the tests).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LEAVES = ("LidarIn", "ObstacleStop", "HeadlandTurn", "FollowRoute")


def child(duration: float, plain: bool) -> None:
    from rowpilot.sim.field import FIELDS_DIR, load_field
    from rowpilot.sim.session import Simulation
    from rowpilot.trees import FIELD_MISSION
    from rowpilot.trees.loader import load_tree

    if plain:
        sys.path.insert(0, str(ROOT))
        import pytest

        from tests.behaviours import test_fast_leaves

        test_fast_leaves.plain(pytest.MonkeyPatch())
    tree = load_tree(FIELD_MISSION)
    spent = dict.fromkeys(LEAVES, 0.0)
    clock = time.thread_time
    for cls in {type(n) for n in tree.root.iterate()}:
        if cls.__name__ in LEAVES:
            def timed(self, update=cls.update, name=cls.__name__):
                start = clock()
                status = update(self)
                spent[name] += clock() - start
                return status
            cls.update = timed
    sim = Simulation(load_field(FIELDS_DIR / "default.yaml"), tree, rate=100.0, seed=0)
    start = clock()
    sim.run(duration)
    ticks = duration * 100.0
    out = {name: t / ticks * 1e6 for name, t in spent.items()}
    out["the four"] = sum(spent.values()) / ticks * 1e6
    out["tick"] = (clock() - start) / ticks * 1e6
    print(json.dumps(out))


def run(python: str, duration: float, plain: bool) -> dict[str, float]:
    cmd = [python, str(Path(__file__).resolve()), "--child", "--duration", str(duration)] + (["--plain"] if plain else [])
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=ROOT).stdout)


def spread(values: list[float]) -> str:
    return f"{statistics.median(values):.1f} ({min(values):.1f}-{max(values):.1f})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=300.0, help="simulated seconds a run (default 300)")
    ap.add_argument("--rounds", type=int, default=3, help="runs of each variant (default 3)")
    ap.add_argument("--against", metavar="PYTHON", help="also run another checkout's interpreter, alternately")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--plain", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.duration, args.plain)
        return
    variants = {"fast": (sys.executable, False), "plain": (sys.executable, True)}
    if args.against:
        variants["against"] = (args.against, False)
    results: dict[str, list[dict[str, float]]] = {name: [] for name in variants}
    for _ in range(args.rounds):
        for name, (python, plain) in variants.items():
            results[name].append(run(python, args.duration, plain))
    figures = list(LEAVES) + ["the four", "tick"]
    print(f"field_mission.yaml, default field, {args.duration:g} s at 100 Hz; CPU us a tick, median (min-max) of "
          f"{args.rounds} fresh processes")
    print("| figure | " + " | ".join(variants) + " | fast / plain |")
    print("|---|" + "---|" * (len(variants) + 1))
    for f in figures:
        cells = [spread([r[f] for r in results[name]]) for name in variants]
        slow = statistics.median(r[f] for r in results["plain"])
        ratio = f"{statistics.median(r[f] for r in results['fast']) / slow:.2f}" if slow else "-"  # no headland turn yet
        print(f"| {f} | " + " | ".join(cells) + f" | {ratio} |")


if __name__ == "__main__":
    main()
