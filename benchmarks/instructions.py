"""Instructions a simulated step costs, counted by Valgrind: a figure the machine's load cannot move.

    python benchmarks/instructions.py [--duration S] [--against PYTHON] [--parts] [--quick]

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


def start(python: str, duration: float, out: str) -> subprocess.Popen[str]:
    """callgrind on one run of the loop, counting ``Simulation.run`` only."""
    return subprocess.Popen(
        ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", f"--toggle-collect={RUN_SYMBOL}", "--instr-atstart=no",
         python, "-c", CHILD, str(duration)],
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=100.0, help="simulated seconds (default 100)")
    ap.add_argument("--against", metavar="PYTHON", help="also count another checkout's interpreter, at the same time")
    ap.add_argument("--parts", action="store_true", help="also where a step's instructions go (the world, the metrics, the tree)")
    ap.add_argument("--quick", action="store_true", help="a smoke run of 1 simulated second (tests/benchmarks/): not figures")
    args = ap.parse_args()
    if args.quick:
        args.duration = 1.0
        args.parts = True  # (so the quick run exercises it)
    if shutil.which("valgrind") is None or shutil.which("callgrind_control") is None:
        sys.exit("valgrind (with callgrind_control) is not installed (apt-get install valgrind)")
    pythons = [sys.executable] + ([args.against] if args.against else [])
    steps = round(args.duration * 100)
    print(f"load average {os.getloadavg()[0]:.1f} (it does not move these counts); field_mission.yaml, default field, "
          f"{args.duration:g} s at 100 Hz, instructions of Simulation.run per step (tree tick + world):")
    with tempfile.TemporaryDirectory() as tmp:
        procs = [start(py, args.duration, os.path.join(tmp, f"callgrind.{i}")) for i, py in enumerate(pythons)]
        counts = [collected(p) for p in procs]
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


if __name__ == "__main__":
    main()
