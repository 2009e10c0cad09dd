"""benchmarks/real_fields.py's judging of calls for help by their answers (sim/blockages.py)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def real_fields():
    spec = importlib.util.spec_from_file_location("real_fields", REPO / "benchmarks" / "real_fields.py")
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(mod)
    return mod


def test_each_call_is_judged_by_what_its_answer_took_away() -> None:
    rf = real_fields()
    # Seed 30 of the shipped generator spec: an aisle crate (nothing gets past it) and a headland crate
    # before an aisle's mouth; seed 0's headland crate leaves room. A fourth call was answered by
    # placing the robot back, a fifth never.
    rows = [
        {"seed": "30", "group": "g", "distance_m": "300", "interventions.count": "3",
         "operator.action": "removed | removed", "operator.what": "aisle crate 0 | crate 1"},
        {"seed": "0", "group": "g", "distance_m": "200", "interventions.count": "3",
         "operator.action": "removed | placed", "operator.what": "crate 0 | aisle 2"},
        {"seed": "1", "group": "g", "distance_m": "100", "interventions.count": "0"},
    ]
    assert rf.judge_calls(rows) == {"no way past": 1, "blocks an aisle's end": 1, "room": 1, "placed": 1,
                                    "unanswered": 2}
    spare = [t for t in rf.targets(rows) if t[0].startswith("all: calls where a way past was")]
    assert spare == [("all: calls where a way past was (all calls but those for an obstacle that left none)",
                      "5 of 6: 120 m per such call", False)]
