"""The harness behind benchmarks/leaves.py: leaves' CPU a tick, fast paths against plain.

Runs ``trees/field_mission.yaml`` on the default field at 100 Hz for
``--duration`` simulated seconds in a fresh process per run, and times each
named leaf's ``update()`` by the thread's CPU time (``time.thread_time``; the
timer adds about 0.5 us a call), with the shipped fast paths and with the
plain formulations a module's ``patch(monkeypatch)`` puts in (tests/behaviours/plain_leaves.py),
alternately, ``--rounds`` times: median (min-max) in us a tick, and the ratio
of the medians. ``--against PYTHON`` adds a column, another checkout's
interpreter. Prints figures for docs/maintainers/performance.md; asserts nothing. Run it from the
repository root (the plain formulations live with the tests).
"""

from __future__ import annotations

import argparse
import importlib
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def child(leaves: tuple[str, ...], plain_module: str | None, duration: float) -> None:
    """One run in this process: prints {leaf: us a tick, "together": ..., "tick": ...} as JSON."""
    from rowpilot.sim.field import FIELDS_DIR, load_field
    from rowpilot.app.sessions.sim import Simulation
    from rowpilot.trees import FIELD_MISSION
    from rowpilot.trees.loader import load_tree

    if plain_module is not None:
        sys.path.insert(0, str(ROOT))
        import pytest

        importlib.import_module(plain_module).patch(pytest.MonkeyPatch())
    tree = load_tree(FIELD_MISSION)
    spent = dict.fromkeys(leaves, 0.0)
    clock = time.thread_time
    for cls in {type(n) for n in tree.root.iterate()}:
        if cls.__name__ in leaves:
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
    out["together"] = sum(spent.values()) / ticks * 1e6
    out["tick"] = (clock() - start) / ticks * 1e6
    print(json.dumps(out))


def spread(values: list[float]) -> str:
    return f"{statistics.median(values):.1f} ({min(values):.1f}-{max(values):.1f})"


def main(script: str, doc: str, leaves: tuple[str, ...], plain_module: str, duration: float, rounds: int) -> None:
    """The command line of a script that times ``leaves`` against the plain paths of ``plain_module``."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--duration", type=float, default=duration, help=f"simulated seconds a run (default {duration:g})")
    ap.add_argument("--rounds", type=int, default=rounds, help=f"runs of each variant (default {rounds})")
    ap.add_argument("--against", metavar="PYTHON", help="also run another checkout's interpreter, alternately")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--plain", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--quick", action="store_true", help="a smoke run in seconds (tests/benchmarks/): not figures")
    args = ap.parse_args()
    if args.quick and not args.child:
        args.duration, args.rounds = 3.0, 1
    if args.child:
        child(leaves, plain_module if args.plain else None, args.duration)
        return
    variants = {"fast": (sys.executable, False), "plain": (sys.executable, True)}
    if args.against:
        variants["against"] = (args.against, False)
    results: dict[str, list[dict[str, float]]] = {name: [] for name in variants}
    for _ in range(args.rounds):
        for name, (python, plain) in variants.items():
            cmd = [python, script, "--child", "--duration", str(args.duration)] + (["--plain"] if plain else [])
            done = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=ROOT)
            results[name].append(json.loads(done.stdout))
    print(f"field_mission.yaml, default field, {args.duration:g} s at 100 Hz; CPU us a tick, median (min-max) of "
          f"{args.rounds} fresh processes")
    print("| figure | " + " | ".join(variants) + " | fast / plain |")
    print("|---|" + "---|" * (len(variants) + 1))
    for f in [*leaves, "together", "tick"]:
        cells = [spread([r[f] for r in results[name]]) for name in variants]
        slow = statistics.median(r[f] for r in results["plain"])
        ratio = f"{statistics.median(r[f] for r in results['fast']) / slow:.2f}" if slow else "-"  # e.g. no headland turn yet
        print(f"| {f} | " + " | ".join(cells) + f" | {ratio} |")
