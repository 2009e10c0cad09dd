"""``rowpilot sim`` as a user runs it: record -> replay, metrics, plot, live, sub-commands."""

from __future__ import annotations

import io
import json
import subprocess
import sys
import types
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.app.commands import sim as sim_command
from rowpilot.app.commands.replay import replay
from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.app.live.sim import LiveView
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import MISSION

# A short field whose schedule raises flags within the run, so the capture carries them.
FLAGGED = """
beds: {count: 3, width: 0.8, length: 3.0}
aisle_width: 0.9
headland: 2.0
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.01, missed: 0.01}
flags:
  - {flag: armBusy, from: 1.0, to: 1.5}
  - {flag: basketFull, from: 3.0}
"""


def rowpilot(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "rowpilot", *map(str, args)], capture_output=True, text=True, timeout=120)


def test_record_then_replay_gives_the_identical_trace(write_field, tmp_path: Path) -> None:
    field = write_field(FLAGGED)
    cap, trace, again = tmp_path / "run.capture.jsonl", tmp_path / "sim.trace.jsonl", tmp_path / "replay.trace.jsonl"
    r = rowpilot("sim", field, "--tree", MISSION, "--duration", 6, "--seed", 3, "--record", cap, "--trace", trace)
    assert r.returncode == 0, r.stderr
    lines = [json.loads(x) for x in cap.read_text().splitlines()]
    assert len(lines) == 600
    assert all(set(x) >= {"t", "lidar", "flags", "clock"} for x in lines)
    assert lines[120]["flags"] == ["armBusy"] and lines[150]["flags"] == [] and lines[-1]["flags"] == ["basketFull"]
    # the CLI
    r = rowpilot("replay", cap, "--tree", MISSION, "--trace", again)
    assert r.returncode == 0, r.stderr
    assert again.read_text() == trace.read_text()
    # and the function the CLI calls
    out = io.StringIO()
    replay(cap, MISSION, out=out)
    assert out.getvalue() == trace.read_text()
    modules = {json.loads(x)["module"] for x in trace.read_text().splitlines()}
    assert modules == {"Idle", "Picking", "GoHome"}


def test_metrics_and_summary(tmp_path: Path) -> None:
    metrics = tmp_path / "m.json"
    r = rowpilot("sim", "--tree", MISSION, "--duration", 20, "--metrics", metrics)
    assert r.returncode == 0, r.stderr
    m = json.loads(metrics.read_text())
    for key in ("aisles_completed", "headland_turns_attempted", "headland_turns_completed", "collisions",
                "min_clearance_cm", "cross_track_cm", "heading_error_deg", "distance_m", "sim_time", "wall_time"):
        assert key in m
    assert m["sim_time"] == 20.0 and m["collisions"] == 0
    assert 3.3 < m["distance_m"] < 3.58  # 20 s at 0.179 m/s, less the start-up (stopped until the LIDAR's first turn)
    assert m["cross_track_cm"]["rms"] < 3
    assert r.stdout.startswith("rowpilot sim: default strawberry field (default.yaml), tree mission.yaml, 20 s at 100 Hz")
    assert "aisles completed       0 of 6" in r.stdout and "wall time" in r.stdout
    r = rowpilot("sim", "--duration", 1, "--metrics", "-", "-q")
    assert json.loads(r.stdout)["ticks"] == 100


def test_bad_arguments_exit_2() -> None:
    for args in (["--rate", "0"], ["--duration", "-1"], ["--flag", "basketful@3"], ["--flag", "armBusy@4-2"],
                 ["--flag", "armBusy@soon"], ["--operator", "60", "--world", "mujoco"]):
        r = rowpilot("sim", *args)
        assert r.returncode == 2 and r.stderr.startswith("rowpilot: --") and "Traceback" not in r.stderr


def test_flags_on_the_command_line_replace_the_schedule(tmp_path: Path) -> None:
    cap = tmp_path / "c.jsonl"
    r = rowpilot("sim", "--duration", 2, "--flag", "goHomeRequest@0.5", "--flag", "armBusy@1-1.5", "--record", cap, "-q")
    assert r.returncode == 0, r.stderr
    flags = [json.loads(x)["flags"] for x in cap.read_text().splitlines()]
    assert flags[49] == [] and flags[50] == ["goHomeRequest"] and flags[120] == ["armBusy", "goHomeRequest"]
    assert flags[150] == ["goHomeRequest"]


def test_plot_writes_a_png(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    png = tmp_path / "run.png"
    r = rowpilot("sim", "--duration", 3, "--plot", png, "-q")
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_without_matplotlib_is_a_clear_error(monkeypatch, capsys, tmp_path: Path) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib now raises ImportError
    assert main(["sim", "--duration", "1", "--plot", str(tmp_path / "x.png")]) == 2
    assert capsys.readouterr().err == (
        "rowpilot: --plot needs matplotlib, the optional extra 'plot': pip install 'rowpilot[plot]'\n"
    )


def test_live_view_frame_and_a_live_run() -> None:
    sim = Simulation(load_field(DEFAULT_FIELD), render=True)
    view = LiveView(sim, out=io.StringIO(), keys_in=io.StringIO())
    for _ in range(150):
        sim.step()
    frame = view.frame(150, 60)
    lines = frame.splitlines()
    assert len(lines) <= 60 and max(len(x) for x in lines) <= 150
    assert "module Picking" in frame and " LSB " in frame and "motors L" in frame
    assert "LidarIn" in frame and "GoalHandler" in frame  # the tree
    assert "#" in frame and "+" in frame and "→" in frame  # plants, the scan, the robot heading +x
    view._keys("3")
    sim.step()
    assert "armBusy" in sim.flags.last
    out = io.StringIO()
    result = LiveView(sim, out=out, speed=0, keys_in=io.StringIO()).run(0.5)
    assert result["ticks"] == 201 and "\x1b[H" in out.getvalue()


def test_live_from_the_command_line() -> None:
    r = rowpilot("sim", "--live", "--speed", "0", "--duration", "0.3")
    assert r.returncode == 0, r.stderr
    assert "\x1b[H" in r.stdout and "module" in r.stdout
    assert "aisles completed" in r.stderr  # the summary goes to stderr under --live


def test_sub_commands_are_handed_the_rest(monkeypatch, capsys) -> None:
    seen = {}
    fake = types.ModuleType("fake_sim_sub")

    def register_fake(sub) -> None:
        p = sub.add_parser("fake")
        p.add_argument("--level", type=int)
        p.set_defaults(func=lambda args: seen.setdefault("level", args.level) and 0)

    fake.register_fake = register_fake
    monkeypatch.setitem(sys.modules, "fake_sim_sub", fake)
    monkeypatch.setitem(sim_command.SUBCOMMANDS, "fake", ("fake_sim_sub", "register_fake", "a test"))
    monkeypatch.setitem(sim_command.SUBCOMMANDS, "gone", ("no_such_module_here", "register", "missing"))
    assert main(["sim", "fake", "--level", "7"]) == 0 and seen == {"level": 7}
    assert main(["sim", "gone"]) == 2
    assert capsys.readouterr().err == "rowpilot: 'rowpilot sim gone' is not available in this installation\n"


def test_a_tree_given_where_the_field_goes_suggests_tree(capsys) -> None:
    assert main(["sim", str(MISSION), "--duration", "1"]) == 2
    assert f"did you mean --tree {MISSION}" in capsys.readouterr().err
