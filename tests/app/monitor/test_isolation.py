"""Issue 18 end to end: ``rowpilot run --web --groot`` against ``sim serve`` at 50 Hz, loaded by hostile clients.

The scenario is benchmarks/safety.py's ``watch`` phase, in a shorter window
(30 s, load from 8 to 22 s, instead of the benchmark's 70 s and 15 to 45 s, so
the test's wall time stays under a minute): ``run --watch`` loaded by 150 SSE
readers, 200 half-open connections and one 64 MB Groot2 request, with a 50 MB
tree file saved over the mission at 9 s and a valid edit at 13.5 s. The load
without ``--watch`` is the same load, so the benchmark alone runs it apart. The issue's bounds must hold: no tick interval over 2.5 periods, no
``tick_late`` fault, no gap over 150 ms on the motor wire, measured from the
capture's clocks and from the frames ``sim serve --wire-log`` saw.

Wall-clock bound: a machine so loaded that the run itself is not scheduled
for 50 ms fails it whatever rowpilot does (rerun it alone before believing it).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

BENCHMARK = Path(__file__).resolve().parents[3] / "benchmarks" / "safety.py"

pytestmark = [pytest.mark.slow, pytest.mark.wallclock, pytest.mark.timeout(600)]


def benchmark():
    name = "rowpilot_safety_benchmark"
    if name not in sys.modules:  # dataclasses look their module up in sys.modules
        spec = importlib.util.spec_from_file_location(name, BENCHMARK)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


def test_hostile_clients_and_a_huge_tree_file_do_not_delay_a_tick(tmp_path: Path) -> None:
    safety = benchmark()
    phase = safety.run_phase("watch", tmp_path, duration=30.0, window=(8.0, 22.0), watch=True)
    assert len(phase.intervals) > 30 * safety.RATE * 0.95, "the run did not tick at its rate"
    assert phase.in_window, "no tick inside the load window"
    load = phase.load
    # The load was real: streams served up to the bound, the rest refused; half-open ones held; Groot2 answered.
    assert load["sse"]["streams"] >= 32 and load["sse"]["503"] > 100 and load["sse"]["bytes"] > 1_000_000
    assert load["half_open"]["opened"] >= 200
    assert load["groot"]["groot 64 MB sent"] == 1 and load["groot"]["groot polls unanswered"] == 0
    assert load["groot"]["groot polls answered"] > 50
    assert safety.verdict(phase) == [], safety.report([phase])
    said = "\n".join(phase.notes)
    assert "a tree file may have at most 1,048,576" in said  # the 50 MB file, refused unread
    assert "reloaded " in said  # and the valid edit swapped in
