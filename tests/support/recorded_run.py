"""Everything a simulated run records, for the tests that hold a fast path to its plain formulation.

A speed-up must not change one bit of a run: these tests run a mission twice
(as shipped, and with plain references patched in) and compare what
:func:`record_run` returns.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
from dataclasses import dataclass, field as dataclass_field
from pathlib import Path
from typing import Any

from rowpilot.sim.field import Field, FlagWindow, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import FIELD_MISSION


@dataclass
class RecordedRun:
    capture: str  # the capture lines (--record)
    trace: str  # the trace lines (--trace)
    result: dict[str, Any]  # the metrics, but the wall time and what is worked out from it
    timeline: str  # repr of the plot's per-tick series
    statuses: str  # sha256 of every node's status and feedback message at every tick
    messages: set[str] = dataclass_field(default_factory=set)  # every feedback message seen


def record_run(field: Field, tree: Path, seconds: float, seed: int = 3) -> RecordedRun:
    """Run ``tree`` on ``field`` for ``seconds`` at 100 Hz and keep what it recorded."""
    record, trace = io.StringIO(), io.StringIO()
    sim = Simulation(field, tree, seed=seed, record=record, trace=trace)
    nodes = list(sim.runner.root.iterate())
    digest = hashlib.sha256()
    messages: set[str] = set()

    def statuses(_: Simulation) -> None:
        digest.update(repr([(n.status, n.feedback_message) for n in nodes]).encode())
        messages.update(n.feedback_message for n in nodes)

    result = sim.run(seconds, statuses)
    sim.close()
    result = {k: v for k, v in result.items() if k not in ("wall_time", "real_time_factor")}
    return RecordedRun(record.getvalue(), trace.getvalue(), result, repr(sim.timeline), digest.hexdigest(), messages)


def simulate_field_mission(field_file: Path, seconds: float,
                           flags: tuple[FlagWindow, ...] | None) -> tuple[str, str, dict[str, Any], str, set[str]]:
    """The field mission on ``field_file``: the capture, the trace, the metrics, a digest of every node's status
    and message at every tick, and the messages seen. ``flags`` replaces the field's flag windows (None: its own)."""
    field = load_field(field_file)
    if flags is not None:
        field = dataclasses.replace(field, flags=flags)
    run = record_run(field, FIELD_MISSION, seconds)
    return run.capture, run.trace, run.result, run.statuses, run.messages
