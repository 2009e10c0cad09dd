"""Every expectation kind: a scenario that must fail, whose failure line names the tick and the values seen.

The ticks and values are not written here: they come from the original
Arduino program's own trace of the conformance capture ``noise`` (which
``trees/mission.yaml`` reproduces tick for tick) and from its capture's flags.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.app.testing.expect import METRICS, Context, ExpressionError, parse_condition, parse_span
from rowpilot.core import keys

from .helpers import lines

TRACE = lines("noise.trace.jsonl")
CAPTURE = lines("noise.capture.jsonl")
HEAD = """
scenario: must fail
tree: {repo}/trees/mission.yaml
world: {capture: {repo}/tests/data/conformance/noise.capture.jsonl}
expect:
"""


def first(pred) -> int:
    return next(i for i, t in enumerate(TRACE) if pred(t, CAPTURE[i]))


def failing(write_scenario, capsys, expect: str) -> str:
    """Run the scenario with ``expect`` (one item); it must fail (exit 1); its failure line."""
    path = write_scenario(HEAD + expect)
    assert main(["test", str(path), "-j", "1"]) == 1
    out = capsys.readouterr().out
    broke = [ln for ln in out.splitlines() if ln.startswith(f"{path}:")]
    assert len(broke) == 1, out
    assert re.match(rf"{re.escape(str(path))}:\d+:\d+: tick \d+ \(t [\d.]+ s\): ", broke[0]), broke[0]
    assert "look: rowpilot replay " in out and "--render --from " in out
    return broke[0]


def test_always_breaks_at_the_first_tick_it_does_not_hold(write_scenario, capsys):
    line = failing(write_scenario, capsys, "  - always: module == Picking\n")
    tick = first(lambda t, c: t["module"] != "Picking")
    assert f"tick {tick} " in line and f"/module = {TRACE[tick]['module']}" in line


def test_always_while_only_judges_the_ticks_its_condition_holds(write_scenario, capsys):
    line = failing(write_scenario, capsys, "  - always: motors stopped while goHomeRequest\n")
    tick = first(lambda t, c: "goHomeRequest" in c["flags"] and t["motors"] != {"left": 95, "right": 95}
                 and not (90 <= t["motors"]["left"] <= 95 and 90 <= t["motors"]["right"] <= 95))
    m = TRACE[tick]["motors"]
    assert f"tick {tick} " in line
    assert f"MotorCommand(left={m['left']}, right={m['right']})" in line and "/flags = {goHomeRequest}" in line


def test_never_breaks_at_the_first_tick_it_holds(write_scenario, capsys):
    line = failing(write_scenario, capsys, "  - never: /module == Idle\n")
    tick = first(lambda t, c: t["module"] == "Idle")
    assert f"tick {tick} " in line and "/module = Idle" in line


def test_never_with_a_window_ignores_the_ticks_outside_it(write_scenario, capsys):
    after = first(lambda t, c: t["module"] == "Idle") / 50 + 1.0  # after armBusy began (50 Hz capture)
    line = failing(write_scenario, capsys, f"  - never: module == Picking\n    from: {after} s\n")
    tick = first(lambda t, c: t["module"] == "Picking" and c["t"] >= after - 1e-9)
    assert f"tick {tick} " in line and "/module = Picking" in line


def test_eventually_breaks_at_the_end_when_it_never_held(write_scenario, capsys):
    line = failing(write_scenario, capsys, "  - eventually: module == Demo\n")
    assert f"tick {len(TRACE) - 1} " in line and "never held" in line and f"/module = {TRACE[-1]['module']}" in line


def test_eventually_before_breaks_at_its_deadline(write_scenario, capsys):
    line = failing(write_scenario, capsys, "  - eventually: module == GoHome\n    before: 2 s\n")
    tick = first(lambda t, c: c["t"] > 2.0 + 1e-9)
    assert f"tick {tick} " in line and "did not hold by 2 s" in line and f"/module = {TRACE[tick]['module']}" in line


def test_within_after_breaks_when_the_span_passes_without_it(write_scenario, capsys):
    line = failing(write_scenario, capsys, "  - within: 0 ticks\n    after: goHomeRequest raised\n    expect: module == Idle\n")
    raised = first(lambda t, c: "goHomeRequest" in c["flags"])
    assert f"tick {raised} " in line and f"after 'goHomeRequest raised' at tick {raised}" in line
    assert f"/module = {TRACE[raised]['module']}" in line


def test_within_seconds_counts_on_the_captures_clock(write_scenario, capsys):
    line = failing(write_scenario, capsys, "  - within: 0.5 s\n    after: armBusy raised\n    expect: module == GoHome\n")
    raised = first(lambda t, c: "armBusy" in c["flags"])
    tick = first(lambda t, c: c["t"] >= CAPTURE[raised]["t"] + 0.5 - 1e-9)
    assert f"tick {tick} " in line and f"/module = {TRACE[tick]['module']}" in line


def test_at_breaks_at_the_first_tick_of_its_time(write_scenario, capsys):
    line = failing(write_scenario, capsys, "  - at: 10 s\n    expect: /direction == 5\n")
    tick = first(lambda t, c: c["t"] >= 10.0 - 1e-9)
    assert f"tick {tick} " in line and f"/direction = {TRACE[tick]['direction']}" in line


def test_at_end_breaks_at_the_last_tick(write_scenario, capsys):
    line = failing(write_scenario, capsys, "  - at_end: rows_picked == 1000\n")
    assert f"tick {len(TRACE) - 1} " in line and f"/rows_picked = {TRACE[-1]['rows_picked']}" in line


def test_at_end_on_a_metric_of_a_simulated_run(write_scenario, capsys):
    path = write_scenario("""
        scenario: must fail
        tree: {repo}/trees/field_mission.yaml
        world: {field: {repo}/sim/fields/default.yaml}
        duration: 3 s
        expect:
          - at_end: aisles_completed == aisles
    """)
    assert main(["test", str(path), "-j", "1", "--out", str(path.parent)]) == 1
    out = capsys.readouterr().out
    assert "tick 299 (t 2.990 s)" in out and "aisles_completed = 0" in out
    assert (path.parent / "s.capture.jsonl").is_file()  # recorded for the replay line
    assert f"look: rowpilot replay {path.parent / 's.capture.jsonl'} --scenario {path}" in out


def test_passing_expectations_of_every_kind_pass(write_scenario, capsys):
    raised = first(lambda t, c: "goHomeRequest" in c["flags"])
    path = write_scenario(HEAD + f"""
  - always: /go_home/state in [INROW, TURNTOHOME, OUTOFROW]
  - never: module == Demo
  - eventually: module == Idle
  - within: 0 ticks
    after: goHomeRequest raised
    expect: module == GoHome
  - at: {CAPTURE[raised]['t']} s
    expect: module == GoHome
  - at_end: rows_picked == {TRACE[-1]['rows_picked']}
""")
    assert main(["test", str(path), "-j", "1"]) == 0
    assert "PASS " in capsys.readouterr().out


CTX = Context(frozenset(keys.KEYS), {k: v.values for k, v in keys.KEYS.items() if v.values}, simulated=True)


@pytest.mark.parametrize("text, message", [
    ("/go_home/phase == AT_HOEM", "not a value of /go_home/phase"),
    ("/go_hom/phase == OUT", "unknown blackboard key '/go_hom/phase'"),
    ("aisles_completed == 6", "only 'at_end' can read it"),
    ("modul == GoHome", "did you mean 'module'"),
    ("module = GoHome", "compare with '=='"),
    ("/rows_picked > many", "is a number"),
    ("armBusy == true", "write it alone"),
    ("/go_home/phase in OUT", "takes a list"),
])
def test_conditions_that_cannot_be_read_say_why(text: str, message: str) -> None:
    with pytest.raises(ExpressionError, match=re.escape(message)):
        parse_condition(text, CTX)


def test_spans_read_seconds_milliseconds_minutes_and_ticks() -> None:
    assert parse_span("2 s").seconds == 2.0 and parse_span("100 ms").seconds == pytest.approx(0.1)
    assert parse_span("1 min").seconds == 60.0 and parse_span("3 ticks").ticks == 3 and parse_span(1.5).seconds == 1.5
    with pytest.raises(ExpressionError):
        parse_span("soon")


def test_the_metric_names_are_those_of_a_simulated_run() -> None:
    from rowpilot.app.sessions.sim import Simulation
    from rowpilot.sim.field import load_field

    sim = Simulation(load_field(), seed=0)
    try:
        result = sim.run(0.05)
    finally:
        sim.close()
    assert set(METRICS) == set(result) - {"wall_time", "real_time_factor"}
