"""``--world mujoco`` as a user gives it: sim (record, trace, replay, metrics), sim serve, and without the extra.

Needs the ``mujoco`` extra (installed with ``.[test]``); without it the module fails, never skips.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import mujoco  # noqa: F401  (the extra: missing, this module fails, as it should)
import pytest

from rowpilot.app.cli import main
from rowpilot.app.commands.sim_serve import SimServer
from rowpilot.app.sessions.sim import Simulation
from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.sim.mujoco import MujocoWorld
from rowpilot.sim.worlds import make_world
from rowpilot.trees import FIELD_MISSION
from tests.support.files import write_file

SHORT = """
beds: {count: 3, width: 0.8, length: 3.0}
aisle_width: 0.9
headland: 2.0
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.01, missed: 0.01}
terrain: {slope_across_deg: 3, bumps: {height: 0.02, wavelength: 0.7}}
flags:
  - {flag: armBusy, from: 1.0, to: 1.5}
"""


def rowpilot(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "rowpilot", *map(str, args)], capture_output=True, text=True, timeout=300)


def test_the_same_run_twice_gives_identical_captures_and_traces_and_replay_agrees(tmp_path: Path) -> None:
    field = write_file(tmp_path, "short.yaml", SHORT)
    outs = []
    for run in ("a", "b"):
        cap, trace, metrics = (tmp_path / f"{run}.{ext}" for ext in ("capture.jsonl", "trace.jsonl", "json"))
        r = rowpilot("sim", field, "--world", "mujoco", "--tree", FIELD_MISSION, "--duration", 8, "--seed", 2,
                     "--record", cap, "--trace", trace, "--metrics", metrics)
        assert r.returncode == 0, r.stderr
        assert "world mujoco" in r.stdout
        outs.append((cap.read_bytes(), trace.read_bytes(), json.loads(metrics.read_text())))
    (cap_a, trace_a, m_a), (cap_b, trace_b, m_b) = outs
    assert cap_a == cap_b and trace_a == trace_b
    drop = ("wall_time", "real_time_factor")
    assert {k: v for k, v in m_a.items() if k not in drop} == {k: v for k, v in m_b.items() if k not in drop}
    assert m_a["world"] == "mujoco" and m_a["distance_m"] > 0.5
    # What the tree read is in the capture: replaying it with the tree writes the run's trace.
    again = tmp_path / "replay.trace.jsonl"
    r = rowpilot("replay", tmp_path / "a.capture.jsonl", "--tree", FIELD_MISSION, "--trace", again)
    assert r.returncode == 0, r.stderr
    assert again.read_bytes() == trace_a
    other = tmp_path / "c.capture.jsonl"
    assert rowpilot("sim", field, "--world", "mujoco", "--duration", 8, "--seed", 3, "--record", other).returncode == 0
    assert other.read_bytes() != cap_a  # another seed, other noise


def test_without_the_extra_world_mujoco_is_one_line_and_exit_2(monkeypatch, capsys) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco now raises ImportError
    for argv in (["sim", "--world", "mujoco", "--duration", "1"], ["sim", "serve", "--world", "mujoco", "--duration", "1"]):
        assert main(argv) == 2
        assert capsys.readouterr().err == ("rowpilot: --world mujoco needs MuJoCo, which is not installed: "
                                           "pip install 'rowpilot[mujoco]' (in a checkout: pip install -e '.[mujoco]')\n")


def test_the_session_metrics_and_views_take_the_mujoco_world() -> None:
    sim = Simulation(load_field(DEFAULT_FIELD), FIELD_MISSION, world="mujoco")
    try:
        assert isinstance(sim.world, MujocoWorld)
        sim.run(3.0)
        r = sim.result()
        assert r["world"] == "mujoco" and r["ticks"] == 300 and r["collisions"] == 0
        assert r["distance_m"] > 0.3 and r["cross_track_cm"]["samples"] > 0
        assert len(sim.timeline) == 300 and sim.world.sample_times  # what the lockstep loop reads
    finally:
        sim.close()
    plain = Simulation(load_field(DEFAULT_FIELD), FIELD_MISSION)
    try:
        plain.run(0.1)
        assert "world" not in plain.result()  # the 2D world's metrics are as they were
    finally:
        plain.close()


@pytest.mark.wallclock
def test_sim_serve_serves_the_mujoco_world(tmp_path: Path) -> None:
    server = SimServer(make_world("mujoco", load_field(DEFAULT_FIELD), seed=0))
    try:
        t = 100.0
        for _ in range(200):  # 2 ms polls, as the serve loop makes them
            server.poll(t)
            t += 0.002
        assert server.world.time == pytest.approx(0.398, abs=1e-6)
        assert server.lidar.path.startswith("/dev/pts/")
    finally:
        server.close()
    proc = rowpilot("sim", "serve", "--world", "mujoco", "--duration", "0.5")
    assert proc.returncode == 0, proc.stderr
    assert "rowpilot run --lidar ascii:/dev/pts/" in proc.stdout


# Flat, two aisles: the field mission's whole job on a small field (an aisle, a headland turn, the next aisle).
TWO_AISLES = """
beds: {count: 3, width: 0.8, length: 3.0}
aisle_width: 0.9
headland: 2.0
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
"""


@pytest.mark.slow  # 75 simulated s in each world: about 6 s CPU for MuJoCo, 1 s for 2D
@pytest.mark.parametrize("world", ["mujoco", "2d"])
def test_the_field_mission_does_both_aisles_of_a_small_field_in_each_world(tmp_path: Path, world: str) -> None:
    sim = Simulation(load_field(write_file(tmp_path, "two.yaml", TWO_AISLES)), FIELD_MISSION, world=world, seed=1)
    try:
        sim.run(75.0)
        r = sim.result()
    finally:
        sim.close()
    assert (r["aisles_completed"], r["aisles"]) == (2, 2), r["aisle_runs"]
    assert r["headland_turns_completed"] >= 1
    assert r["collisions"] == 0 and r["left_field"] is None
    assert r["min_clearance_cm"] > 10.0
    assert r["cross_track_interior_cm"]["rms"] <= 3.0
