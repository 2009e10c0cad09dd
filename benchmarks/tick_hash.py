"""Fingerprints of every tick of a simulated run: tell a speed-up that changes nothing from one that does.

    python benchmarks/tick_hash.py [--duration S] [--field FILE] [--seed N] [--against PYTHON] [--quick]

The field mission (``trees/field_mission.yaml``) on ``--field`` (relative to
``sim/fields/``, default ``default.yaml``) at 100 Hz: after each tick, one
SHA-256 over the whole blackboard (arrays by their bytes, everything else by
its ``repr``) and one over every node's status and feedback message. Two
builds whose runs print the same fingerprints made the same decisions, said
the same things and wrote the same values, tick for tick. With ``--against
PYTHON`` (another checkout's interpreter, as for ``benchmarks/sim.py``) both
runs are made and compared. Each run is a fresh process with
``PYTHONHASHSEED=0`` (a set's ``repr`` follows the string hash). It asserts
nothing: it prints the fingerprints and, with ``--against``, whether they agree.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile

QUICK_S = 5.0  # --quick: a smoke run (tests/benchmarks/), not a check


def child(duration: float, field_name: str, seed: int) -> None:
    """One run in this process: prints {"ticks", "blackboard", "nodes"} as JSON."""
    import numpy as np
    import py_trees

    from rowpilot.app.sessions.sim import Simulation
    from rowpilot.sim.field import FIELDS_DIR, load_field
    from rowpilot.trees import FIELD_MISSION

    sim = Simulation(load_field(FIELDS_DIR / field_name), FIELD_MISSION, rate=100.0, seed=seed)
    runner = sim.runner
    nodes = list(runner.tree.root.iterate())
    board, seen, ticks = hashlib.sha256(), hashlib.sha256(), [0]

    def shown(value: object) -> str:
        return hashlib.md5(value.tobytes()).hexdigest() if isinstance(value, np.ndarray) else repr(value)

    def after(_runner: object) -> None:
        ticks[0] += 1
        storage = py_trees.blackboard.Blackboard.storage
        board.update("|".join(f"{k}={shown(storage[k])}" for k in sorted(storage)).encode())
        seen.update("|".join(f"{n.status.name}:{n.feedback_message}" for n in nodes).encode())

    runner.after_tick.append(after)
    sim.run(duration)
    print(json.dumps({"ticks": ticks[0], "blackboard": board.hexdigest()[:16], "nodes": seen.hexdigest()[:16]}))


def run(python: str, duration: float, field_name: str, seed: int) -> dict[str, object]:
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    done = subprocess.run([python, os.path.abspath(__file__), "--child", "--duration", str(duration),
                           "--field", field_name, "--seed", str(seed)],
                          capture_output=True, text=True, check=True, env=env, cwd=tempfile.gettempdir())
    return json.loads(done.stdout.splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=300.0, help="simulated seconds (default 300)")
    ap.add_argument("--field", default="default.yaml", help="field file under sim/fields/ (default default.yaml)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--against", metavar="PYTHON", help="also run another checkout's interpreter and compare")
    ap.add_argument("--quick", action="store_true", help="a smoke run of a few simulated seconds: not a check")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.quick:
        args.duration = min(args.duration, QUICK_S)
    if args.child:
        child(args.duration, args.field, args.seed)
        return
    pythons = [sys.executable] + ([args.against] if args.against else [])
    prints = [run(py, args.duration, args.field, args.seed) for py in pythons]
    print(f"field_mission.yaml, {args.field}, seed {args.seed}, {args.duration:g} s at 100 Hz:")
    for py, p in zip(pythons, prints):
        print(f"  {py}: {p['ticks']} ticks, blackboard {p['blackboard']}, nodes {p['nodes']}")
    if len(prints) == 2:
        print("  the same, tick for tick" if prints[0] == prints[1] else "  DIFFERENT")


if __name__ == "__main__":
    main()
