"""Localise, FitRows and ScanPoints: CPU time a tick in the field mission, fast paths against their plain formulations.

    python benchmarks/localise.py [--duration S] [--rounds N] [--against PYTHON]

Runs ``trees/field_mission.yaml`` on the default field at 100 Hz for
``--duration`` simulated seconds (default 100: picking, headland turns, no
GoHome) in a fresh process per run, and times each of the three leaves'
``update()`` by the thread's CPU time (``time.thread_time``; the timer adds
about 0.5 us a call), with the shipped fast paths and with the plain
formulations of ``tests/behaviours/plain_pose.py`` patched in, alternately,
``--rounds`` times: median (min-max) in us a tick, and the ratio of the
medians. ``--against PYTHON`` adds a third column, another checkout's
interpreter (say ``/work/main/.venv/bin/python``). Prints figures for the
README; asserts nothing. Run it from the repository root (the plain
formulations live with the tests).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fast_vs_plain import main  # noqa: E402  (the shared harness, next to this script)

if __name__ == "__main__":
    main(str(Path(__file__).resolve()), __doc__, ("Localise", "FitRows", "ScanPoints"), "tests.behaviours.test_fast_pose", duration=100.0, rounds=5)
