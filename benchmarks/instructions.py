"""Instructions a simulated step costs, counted by Valgrind: a figure the machine's load cannot move.

    python benchmarks/instructions.py [--duration S] [--against PYTHON] [--quick]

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=100.0, help="simulated seconds (default 100)")
    ap.add_argument("--against", metavar="PYTHON", help="also count another checkout's interpreter, at the same time")
    ap.add_argument("--quick", action="store_true", help="a smoke run of 1 simulated second (tests/benchmarks/): not figures")
    args = ap.parse_args()
    if args.quick:
        args.duration = 1.0
    if shutil.which("valgrind") is None or shutil.which("callgrind_control") is None:
        sys.exit("valgrind (with callgrind_control) is not installed (apt-get install valgrind)")
    pythons = [sys.executable] + ([args.against] if args.against else [])
    steps = round(args.duration * 100)
    print(f"load average {os.getloadavg()[0]:.1f} (it does not move these counts); field_mission.yaml, default field, "
          f"{args.duration:g} s at 100 Hz, instructions of Simulation.run per step (tree tick + world):")
    with tempfile.TemporaryDirectory() as tmp:
        procs = [start(py, args.duration, os.path.join(tmp, f"callgrind.{i}")) for i, py in enumerate(pythons)]
        counts = [collected(p) for p in procs]
    for py, n in zip(pythons, counts):
        print(f"  {py}: {n / steps:,.0f} instructions a step ({n:,} in all)")
    if len(counts) == 2:
        print(f"  ratio {counts[0] / counts[1]:.3f}; difference {(counts[0] - counts[1]) / steps:+,.0f} a step")


if __name__ == "__main__":
    main()
