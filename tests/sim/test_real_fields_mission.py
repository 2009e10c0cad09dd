"""The field mission in real fields (issue 20's tests): blockages passed or ending in a call for help, any start.

- a permanent crate in the headland lane with room only on one side is passed;
- a pallet that leaves no room: the robot stands still with the motors stopped and calls for help
  (``/mission/help``) within 60 s of simulated time; with ``--operator 60`` the run finishes every
  aisle;
- started in the right-most aisle (or a middle one) it picks every aisle;
- ``--on-help`` runs its command once per call (the field mission, not a test tree).

The fields are in tests/data/fields/. Each run ends once the field is done (``--until-done``).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rowpilot.app.sessions.sim import STOP, Simulation
from rowpilot.app.sessions.until_done import UntilDone
from rowpilot.core import keys
from rowpilot.sim.field import load_field
from rowpilot.trees import FIELD_MISSION

pytestmark = pytest.mark.slow

FIELDS = Path(__file__).resolve().parents[1] / "data" / "fields"
HELP_WITHIN_S = 60.0


PALLET = (10.10, -4.95, 11.95, -3.55)  # crate_no_room.yaml's box: x0, y0, x1, y1


def footprint_to_box(sim: Simulation, box: tuple[float, float, float, float]) -> float:
    """m from the robot's footprint (its outline, sampled every 5 cm) to an axis-aligned box."""
    x, y, h = sim.world.pose
    hx, hy = sim.field.robot.length / 2, sim.field.robot.width / 2
    u = np.linspace(-1.0, 1.0, 21)
    edge = np.concatenate([np.stack([u * hx, np.full_like(u, s * hy)]) for s in (-1, 1)]
                          + [np.stack([np.full_like(u, s * hx), u * hy]) for s in (-1, 1)], axis=1)
    px = x + math.cos(h) * edge[0] - math.sin(h) * edge[1]
    py = y + math.sin(h) * edge[0] + math.cos(h) * edge[1]
    dx = np.maximum.reduce([box[0] - px, np.zeros_like(px), px - box[2]])
    dy = np.maximum.reduce([box[1] - py, np.zeros_like(py), py - box[3]])
    return float(np.hypot(dx, dy).min())


def run(name: str, operator: float | None = None, seed: int = 0) -> tuple[Simulation, dict]:
    field = load_field(FIELDS / f"{name}.yaml")
    sim = Simulation(field, FIELD_MISSION, seed=seed, operator=operator)
    result = sim.run(field.duration or 900.0, on_tick=UntilDone())
    sim.close()
    return sim, result


@pytest.mark.parametrize("seed", [0, 1])
def test_a_crate_with_room_on_one_side_only_is_passed(seed: int) -> None:
    _, r = run("crate_one_side", seed=seed)
    assert r["aisles_covered"] == r["aisles"] == 6
    assert r["collisions"] == 0 and r["left_field"] is None
    assert r["interventions"] == []  # passable: no call for help


def test_a_pallet_that_leaves_no_room_ends_in_a_call_for_help_with_the_motors_stopped() -> None:
    field = load_field(FIELDS / "crate_no_room.yaml")
    sim = Simulation(field, FIELD_MISSION, seed=0)
    blocked_at = None
    calls = []
    for _ in range(int(field.duration * sim.rate)):
        sim.step()
        x, y, _ = sim.world.pose
        # when the robot's footprint first comes within 0.5 m of the pallet
        if blocked_at is None and footprint_to_box(sim, PALLET) < 0.5:
            blocked_at = sim.world.time
        call = sim.runner.get(keys.HELP)
        if call is not None:
            calls.append(call)
            break
    sim.close()
    assert blocked_at is not None and calls, "no call for help"
    assert calls[0].since - blocked_at <= HELP_WITHIN_S
    assert tuple(sim.runner.get(keys.MOTORS)) == (STOP, STOP)
    assert calls[0].reason and calls[0].aisle is not None


@pytest.mark.parametrize("name", ["start_right_most", "start_middle"])
def test_from_any_start_aisle_every_aisle_is_picked(name: str) -> None:
    _, r = run(name)
    assert r["aisles_covered"] == r["aisles"] == 6
    assert r["collisions"] == 0 and r["left_field"] is None and r["interventions"] == []


def test_with_the_operator_the_blocked_field_is_finished_and_on_help_runs_once_per_call(tmp_path: Path) -> None:
    # One run, as a user starts it, for both: the operator's answer and --on-help's command (the same field, seed
    # and operator, so running it twice would test nothing more).
    out, metrics = tmp_path / "calls.txt", tmp_path / "m.json"
    r = subprocess.run([sys.executable, "-m", "rowpilot", "sim", str(FIELDS / "crate_no_room.yaml"), "--operator", "60",
                        "--until-done", "--on-help", f'echo "$ROWPILOT_HELP_REASON|$ROWPILOT_HELP_AISLE" >> {out}',
                        "--metrics", str(metrics), "--quiet"], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    m = json.loads(metrics.read_text())
    assert m["aisles_covered"] == m["aisles"] == 6
    assert m["collisions"] == 0 and m["left_field"] is None
    assert len(m["interventions"]) == 1 and m["operator"][0]["action"] == "removed"
    assert m["interventions"][0]["resolved_s"] == pytest.approx(60.0, abs=1.0)
    calls = m["interventions"]
    lines = out.read_text().splitlines()
    assert len(lines) == len(calls) >= 1
    assert lines[0].split("|")[0] == calls[0]["reason"]


def test_real_field_100_is_picked_each_aisle_once_after_its_calls() -> None:
    # Drawn from sim/fields/generators/realistic.yaml (tests/data/fields/realistic_100.yaml): a stalled
    # turn's answer lost the sweep's side; EnterAisle circled 550 s for a target re-planned a pitch along
    # the lane; put in the aisle left at the field's end, the localiser took the aisle nearest its estimate.
    # (Real field 46, the put-back's sense along the aisle, is tests/estimation/test_localiser.py's: its
    # whole run would add half a minute to the slow set.)
    sim, r = run("realistic_100", operator=60.0, seed=100)
    assert r["aisles_covered"] == r["aisles"] == 8 and r["aisles_completed"] == 8  # every aisle, once
    assert r["mission_end"]["state"] == "END" and r["mission_end"]["help"] is None
    assert len(r["interventions"]) == 2 and r["collisions"] == 0 and r["left_field"] is None


def test_real_field_25_pivots_into_the_aisle_beside_a_crate_where_it_has_room() -> None:
    # tests/data/fields/realistic_25.yaml: a crate 0.74 m beyond an aisle's mouth in the far headland. On the
    # 0.5 m lane the pivot into the aisle swept 1 cm into it and stood held until the call for help; 4 cm
    # nearer the bed ends its corners sweep the aisle's mouth and the crate is clear (PassObstacle's place).
    sim, r = run("realistic_25", operator=60.0, seed=25)
    assert r["aisles_completed"] == r["aisles"] == 6
    assert r["interventions"] == [] and r["collisions"] == 0 and r["left_field"] is None
