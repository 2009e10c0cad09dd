"""The shipped trees reproduce the original program's traces (replay-format.md, "Conformance")."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest

from rowpilot.app.commands.replay import replay
from rowpilot.trees import DEMO, MISSION

CASES = [("mock", MISSION), ("noise", MISSION), ("demo", DEMO)]
EXACT = ("module", "direction", "next_turn", "rows_picked", "readings", "state")


def conformance_mismatches(got: dict, want: dict) -> list[str]:
    """What differs between one trace line and the original's, by the conformance rule."""
    out = [f"{k}: {got[k]!r} != {want[k]!r}" for k in EXACT if got[k] != want[k]]
    for k in ("turning", "forward"):
        if abs(got["goals"][k] - want["goals"][k]) > 1e-5:
            out.append(f"goals.{k}: {got['goals'][k]} != {want['goals'][k]}")
    for k in ("left", "right"):
        raw = want["motors_raw"][k]
        if got["motors"][k] != want["motors"][k] and abs(raw - round(raw)) > 1e-3:
            out.append(f"motors.{k}: {got['motors'][k]} != {want['motors'][k]} (raw {raw})")
    return out


@pytest.mark.parametrize("name,tree", CASES, ids=[c[0] for c in CASES])
def test_trace_matches_original(conformance_dir: Path, name: str, tree: Path) -> None:
    out = io.StringIO()
    replay(conformance_dir / f"{name}.capture.jsonl", tree, out=out)
    got = [json.loads(line) for line in out.getvalue().splitlines()]
    want = [json.loads(line) for line in (conformance_dir / f"{name}.trace.jsonl").read_text().splitlines()]
    assert len(got) == len(want)
    for g, w in zip(got, want):
        assert g["tick"] == w["tick"]
        problems = conformance_mismatches(g, w)
        assert not problems, f"{name} tick {w['tick']}: " + "; ".join(problems)


def test_rule_catches_a_wrong_trace(conformance_dir: Path) -> None:
    # The comparison itself must be able to fail: perturb one original line.
    want = json.loads((conformance_dir / "noise.trace.jsonl").read_text().splitlines()[100])
    wrong = json.loads(json.dumps(want))
    wrong["readings"][4] += 1
    wrong["goals"]["turning"] += 2e-5
    assert len(conformance_mismatches(wrong, want)) == 2
