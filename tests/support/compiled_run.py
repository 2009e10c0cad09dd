"""One simulated run, hashed, for tests/test_compiled.py (run in a fresh process: the build is chosen at import).

    python tests/support/compiled_run.py TREE FIELD SECONDS [--plain]

Prints JSON: which build ran, and the SHA-256 of everything the run
recorded: the capture, the trace, the metrics (less the wall-clock figures)
and every node's status and feedback message at every tick (and every
message seen). ``--plain``
patches every fast path's plain reference in first (tests/support/all_plain.py).
"""

from __future__ import annotations

import hashlib
import io
import json
import sys
from pathlib import Path


def main(tree: str, field_name: str, seconds: float, plain: bool = False) -> dict:
    from rowpilot import compiled
    from rowpilot.sim.field import FIELDS_DIR, load_field
    from rowpilot.app.sessions.sim import Simulation

    if plain:
        import pytest

        sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository, for tests.*
        from tests.support import all_plain

        all_plain.patch(pytest.MonkeyPatch())  # for the process's life: it ends with the run
    sim = Simulation(load_field(FIELDS_DIR / field_name), tree, seed=3, record=(record := io.StringIO()),
                     trace=(trace := io.StringIO()))
    nodes = list(sim.runner.root.iterate())
    h = hashlib.sha256()
    messages: set[str] = set()

    def statuses(_: Simulation) -> None:
        h.update(repr([(n.status, n.feedback_message) for n in nodes]).encode())
        messages.update(n.feedback_message for n in nodes)

    result = sim.run(seconds, statuses)
    sim.close()
    result = {k: v for k, v in result.items() if k not in ("wall_time", "real_time_factor")}
    for text in (record.getvalue(), trace.getvalue(), json.dumps(result, sort_keys=True, default=repr)):
        h.update(text.encode())
    status = compiled.status()
    return {"compiled": status.compiled, "reason": status.reason, "digest": h.hexdigest(),
            "ticks": len(trace.getvalue().splitlines()),
            "messages": sorted(messages)}


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1], sys.argv[2], float(sys.argv[3]), plain="--plain" in sys.argv[4:])))
