"""The fast hot paths decide exactly as their plain formulations (tests/plain_paths.py), tick for tick.

A simulated run depends only on its inputs and seed; making the LIDAR path
cheaper must not change one byte of what a run records. Each case runs twice,
once as shipped and once with the plain references patched in, and compares
the capture, the trace, the metrics (all but the wall time) and every node's
status and feedback message at every tick.
"""

from __future__ import annotations

import dataclasses
import io
from pathlib import Path
from typing import Any

import pytest

from rowpilot.app.commands.replay import replay
from rowpilot.sim.field import FlagWindow, load_field
from rowpilot.trees import MISSION
from tests import plain_paths
from tests.support.recorded_run import record_run


def simulate(tree: Path, seconds: float, flags: tuple[FlagWindow, ...]) -> tuple[str, str, dict[str, Any], str]:
    """The capture, the trace, the metrics and a digest of every node's status and message at every tick."""
    run = record_run(dataclasses.replace(load_field(), flags=flags), tree, seconds)
    return run.capture, run.trace, run.result, run.statuses


# The field mission's runs: tests/test_compiled.py's long runs, against every plain reference at once.
@pytest.mark.parametrize("tree,seconds", [(MISSION, 40.0)], ids=["mission"])
def test_a_simulated_run_records_the_same_bytes_on_the_plain_paths(monkeypatch: pytest.MonkeyPatch, tree: Path,
                                                                   seconds: float) -> None:
    flags = (FlagWindow("armBusy", 3.0, 4.0), FlagWindow("basketFull", 25.0, None))
    fast = simulate(tree, seconds, flags)
    with monkeypatch.context() as m:
        plain_paths.patch(m)
        slow = simulate(tree, seconds, flags)
    assert fast[0].count("\n") == int(seconds * 100)
    assert fast[0] == slow[0], "captures differ"
    assert fast[1] == slow[1], "traces differ"
    assert fast[2] == slow[2]
    assert fast[3] == slow[3], "a node's status or feedback message differs"
    assert fast[2]["go_home_episodes"], "the run reached GoHome"


@pytest.mark.parametrize("name", ["noise", "mock"])
def test_a_conformance_replay_writes_the_same_trace_on_the_plain_paths(monkeypatch: pytest.MonkeyPatch,
                                                                       conformance_dir: Path, name: str) -> None:
    def trace() -> str:
        out = io.StringIO()
        replay(conformance_dir / f"{name}.capture.jsonl", MISSION, out=out)
        return out.getvalue()

    fast = trace()
    with monkeypatch.context() as m:
        plain_paths.patch(m)
        assert trace() == fast
