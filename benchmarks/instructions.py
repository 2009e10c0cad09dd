"""Instructions a simulated step costs, counted by Valgrind: a figure the machine's load cannot move.

    python benchmarks/instructions.py [--duration S] [--against PYTHON] [--parts] [--leaves] [--quick]

On a shared machine CPU time moves with the load (caches and cores are
shared, ``benchmarks/sim.py``'s figures at a load of 8 spread by a third);
the number of instructions executed does not. This runs ``rowpilot sim``'s
loop (the field mission on the default field at 100 Hz, seed 0, ``--duration``
simulated seconds, 100 by default: the lanes and the headland turns) under
Valgrind's callgrind and counts the instructions of ``Simulation.run`` alone
(``--toggle-collect`` on its compiled function: no imports, no tree
loading), per 10 ms step: the tree's tick and the world's step. With
``--against PYTHON`` (another checkout's interpreter, as for
``benchmarks/sim.py``) both are counted, at the same time, and the ratio
printed; the world is the same compiled code in both, so the difference is
the tree's.

``--parts`` also says where a step's instructions go, from callgrind's
inclusive counts of the compiled functions (``callgrind_annotate``): the
world (``World.advance``: its rays, its noise and packets, its contact
tests, the rest: kinematics, slots, directions), the metrics (of which the
clearance watch), the LIDAR line's ``push``, and the tree's tick (the rest
of the step: the leaves, the engine, and what they call, the LIDAR line's
``read`` and decoding among it).

``--leaves`` says where the tree's tick goes, node by node: a run of this
build alone (not ``--against``'s) in which every function the engine binds for
a node, and the runner's own hooks, is called through a C function of its own
(``benchmarks/probes.py``), whose inclusive count callgrind reports. What no
probe holds is the engine's own work: its generated code, the checks and sets
it writes out inline, the composites' bookkeeping. The probes add a few dozen
instructions a call (counted outside them), so this run's step counts more
than the plain one's.

Needs Valgrind (``valgrind`` on PATH) and the compiled build (the counted
function is mypyc's ``Simulation.run``). Under Valgrind a run is about fifty
times slower: 100 simulated seconds take a few minutes. It asserts nothing. The child switches
callgrind's instrumentation on (``callgrind_control``, shipped with Valgrind)
only once the simulation is built: that took the quick mode from 20 to 7 s of
CPU and moved the count by under 1 % (over 5 s, 728,298 instructions a step
this way, 726,415 with it on from the start, as figures before 24 December
2026 were counted; two runs of 1 s differ by 0.6 % either way), the same for
both builds of ``--against``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

#: mypyc's C function for Simulation.run (app/sessions/sim.py is compiled: rowpilot/compiled.py).
RUN_SYMBOL = "CPyDef_sim___Simulation___run"

CHILD = """
import os
import subprocess
import sys
from rowpilot import compiled
from rowpilot.app.sessions.sim import Simulation
from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.trees import FIELD_MISSION
if not compiled.status().compiled:
    sys.exit("not the compiled build: " + compiled.status().reason)
sim = Simulation(load_field(DEFAULT_FIELD), FIELD_MISSION, rate=100.0, seed=0)
# Instrument from here on only: the imports and the tree's loading under callgrind were most of the CPU time.
subprocess.run(["callgrind_control", "--instr=on", str(os.getpid())], check=True, capture_output=True)
sim.run(float(sys.argv[1]))
"""


#: --leaves: the same run with each node's bound functions and the runner's hooks probed (benchmarks/probes.py).
CHILD_LEAVES = """
import os
import subprocess
import sys
sys.path.insert(0, sys.argv[3])
import probes
from rowpilot import compiled
from rowpilot.app.sessions.sim import Simulation
from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.trees import FIELD_MISSION
if not compiled.status().compiled:
    sys.exit("not the compiled build: " + compiled.status().reason)
labels = probes.Labels(probes.build(os.path.dirname(sys.argv[2])))
probes.instrument_engine(labels)
sim = Simulation(load_field(DEFAULT_FIELD), FIELD_MISSION, rate=100.0, seed=0)
probes.instrument_runner(labels, sim.runner)
labels.save(sys.argv[2])
subprocess.run(["callgrind_control", "--instr=on", str(os.getpid())], check=True, capture_output=True)
sim.run(float(sys.argv[1]))
"""


def start(python: str, duration: float, out: str, child: str = CHILD, *extra: str) -> subprocess.Popen[str]:
    """callgrind on one run of the loop, counting ``Simulation.run`` only."""
    return subprocess.Popen(
        ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", f"--toggle-collect={RUN_SYMBOL}", "--instr-atstart=no",
         python, "-c", child, str(duration), *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tempfile.gettempdir())


def collected(proc: subprocess.Popen[str]) -> int:
    """The instructions callgrind counted (its ``Collected :`` line), or exit with why it failed."""
    _, err = proc.communicate()
    found = re.search(r"Collected\s*:\s*(\d+)", err)
    if proc.returncode != 0 or found is None or int(found.group(1)) == 0:
        sys.exit(f"the run failed or counted nothing (exit {proc.returncode}):\n{err[-2000:]}")
    return int(found.group(1))


#: --parts: (label, mypyc's C functions whose inclusive counts make it); indented labels are parts of the one above.
PARTS: list[tuple[str, tuple[str, ...]]] = [
    ("the world (World.advance)", ("CPyDef_world___World___advance",)),
    ("  its rays (RayCaster.cast_few, cast)", ("CPyDef_geometry___RayCaster___cast_few", "CPyDef_geometry___RayCaster___cast")),
    ("  its noise and packets (SpinningLidar.packets)", ("CPyDef_lidar___SpinningLidar___packets",)),
    ("  its contact tests (Footprint.clearance)", ("CPyDef_geometry___Footprint___clearance",)),
    ("the metrics (Metrics.update)", ("CPyDef_metrics___Metrics___update",)),
    ("  the clearance watch (Footprint.at_least)", ("CPyDef_geometry___Footprint___at_least",)),
    ("the LIDAR line's push (LidarByteSource.push)", ("CPyDef_lidar___LidarByteSource___push",)),
]
STEP_SYMBOL = "CPyDef_sim___Simulation___step"


def inclusive(out: str) -> dict[str, int]:
    """Each function's inclusive instructions in a callgrind file (the largest of its entries: a function's
    code inlined from a header is listed again under that header's name, inside the first's count)."""
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", out],
                          capture_output=True, text=True, check=True).stdout
    counts: dict[str, int] = {}
    for m in re.finditer(r"^\s*([\d,]+) \([^)]*\)\s+\S*?:(\w+)\b", text, re.M):
        n = int(m.group(1).replace(",", ""))
        if n > counts.get(m.group(2), 0):
            counts[m.group(2)] = n
    return counts


def parts(counts: dict[str, int], steps: int) -> list[tuple[str, float]]:
    """(label, instructions a step) of each part of --parts, the tree's tick last (the step's rest)."""
    out = [(label, sum(counts.get(f, 0) for f in funcs) / steps) for label, funcs in PARTS]
    outside = sum(n for label, n in out if not label.startswith(" "))
    out.append(("the tree's tick and the step's own (the rest of Simulation.step)", counts.get(STEP_SYMBOL, 0) / steps - outside))
    return out


def leaves(counts: dict[str, int], labels: list[tuple[str, str, int]], steps: int, top: int) -> None:
    """Print the tree's tick node by node (instructions a step, inclusive), from a --leaves run's counts."""
    step = counts.get(STEP_SYMBOL, 0) / steps
    per: dict[str, dict[str, float]] = {}
    instances: dict[str, set[int]] = {}
    tree = 0.0
    hooks: list[tuple[str, float]] = []
    for k, (node, what, which) in enumerate(labels):
        n = counts.get(f"probe_{k}", 0) / steps
        if what == "whole":
            tree = n
        elif what == "hook":
            hooks.append((node, n))
        else:
            per.setdefault(node, {})[what] = per.setdefault(node, {}).get(what, 0.0) + n
            instances.setdefault(node, set()).add(which)
    nodes = sorted(((sum(w.values()), node, w) for node, w in per.items()), reverse=True)
    in_nodes = sum(n for n, _, _ in nodes)
    print(f"the step {step:,.0f} instructions (probed: the probes' own calls included); the tree (engine.tick) "
          f"{tree:,.0f} ({100 * tree / step:.1f} % of the step)")
    print(f"  the nodes' own code (probed, {len(nodes)} nodes) {in_nodes:,.0f} ({100 * in_nodes / tree:.1f} % of the tree)")
    print(f"  the engine's own (generated code, inline checks and sets, composites; the probes' calls) "
          f"{tree - in_nodes:,.0f} ({100 * (tree - in_nodes) / tree:.1f} % of the tree)")
    for node, n in sorted(hooks, key=lambda h: -h[1]):
        print(f"  outside the tree, {node}: {n:,.0f}")
    print(f"the nodes, costliest first (instructions a step, inclusive; % of the tree), the first {top}:")
    for n, node, what in nodes[:top]:
        parts_ = ", ".join(f"{w} {v:,.0f}" for w, v in sorted(what.items(), key=lambda x: -x[1]) if v >= 1)
        many = len(instances[node])
        print(f"  {n:>9,.0f} {100 * n / tree:5.1f} %  {node}{f' x{many} nodes' if many > 1 else ''}  [{parts_}]")
    rest = sum(n for n, _, _ in nodes[top:])
    print(f"  {rest:>9,.0f} {100 * rest / tree:5.1f} %  the other {max(0, len(nodes) - top)} nodes")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=100.0, help="simulated seconds (default 100)")
    ap.add_argument("--against", metavar="PYTHON", help="also count another checkout's interpreter, at the same time")
    ap.add_argument("--parts", action="store_true", help="also where a step's instructions go (the world, the metrics, the tree)")
    ap.add_argument("--leaves", action="store_true", help="also the tree's tick node by node (a probed run of this build)")
    ap.add_argument("--top", type=int, default=30, help="--leaves: how many nodes to list (default 30)")
    ap.add_argument("--keep", metavar="DIR", help="write callgrind's files into DIR (for callgrind_annotate) instead of a temporary folder")
    ap.add_argument("--quick", action="store_true", help="a smoke run of 1 simulated second (tests/benchmarks/): not figures")
    args = ap.parse_args()
    if args.quick:
        args.duration = 1.0
        args.parts = args.leaves = True  # (so the quick run exercises them)
    if shutil.which("valgrind") is None or shutil.which("callgrind_control") is None:
        sys.exit("valgrind (with callgrind_control) is not installed (apt-get install valgrind)")
    pythons = [sys.executable] + ([args.against] if args.against else [])
    steps = round(args.duration * 100)
    print(f"load average {os.getloadavg()[0]:.1f} (it does not move these counts); field_mission.yaml, default field, "
          f"{args.duration:g} s at 100 Hz, instructions of Simulation.run per step (tree tick + world):")
    with (contextlib.nullcontext(os.path.abspath(args.keep)) if args.keep else tempfile.TemporaryDirectory()) as tmp:
        os.makedirs(tmp, exist_ok=True)
        procs = [start(py, args.duration, os.path.join(tmp, f"callgrind.{i}")) for i, py in enumerate(pythons)]
        if args.leaves:
            labels_file = os.path.join(tmp, "labels.json")
            procs.append(start(sys.executable, args.duration, os.path.join(tmp, "callgrind.leaves"), CHILD_LEAVES,
                               labels_file, os.path.dirname(os.path.abspath(__file__))))
        counts = [collected(p) for p in procs]
        if args.leaves:
            counts.pop()
            leaf_counts = inclusive(os.path.join(tmp, "callgrind.leaves"))
            with open(labels_file) as f:
                labels = [(str(a), str(b), int(c)) for a, b, c in json.load(f)]
        split = [parts(inclusive(os.path.join(tmp, f"callgrind.{i}")), steps) for i in range(len(pythons))] if args.parts else []
    for py, n in zip(pythons, counts):
        print(f"  {py}: {n / steps:,.0f} instructions a step ({n:,} in all)")
    if len(counts) == 2:
        print(f"  ratio {counts[0] / counts[1]:.3f}; difference {(counts[0] - counts[1]) / steps:+,.0f} a step")
    if split:
        print("where a step's instructions go (inclusive; indented: part of the line above)"
              + ("; this build, then --against's" if len(split) == 2 else "") + ":")
        for row in zip(*split):
            label = row[0][0]
            figures = "  |  ".join(f"{n:>9,.0f} ({100 * n * steps / c:4.1f} %)" for (_, n), c in zip(row, counts))
            print(f"  {label:<68s} {figures}")
    if args.leaves:
        print("the tree's tick, node by node (this build, a probed run: benchmarks/probes.py):")
        leaves(leaf_counts, labels, steps, args.top)


if __name__ == "__main__":
    main()
