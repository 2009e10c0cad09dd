"""The rowpilot command as a user runs it: exit codes, one-line errors, no tracebacks."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from rowpilot.trees import TREES_DIR


def rowpilot(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "rowpilot", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


def test_validate_ok_and_error(tmp_path: Path) -> None:
    ok = rowpilot("validate", TREES_DIR / "mission.yaml", TREES_DIR / "demo.yaml")
    assert ok.returncode == 0 and "mission.yaml: ok" in ok.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text("tree:\n  leaf: GoalHandler\n  side_goal: wide\n")
    r = rowpilot("validate", bad)
    assert r.returncode == 2
    assert r.stderr.strip() == f"{bad}:3:14: 'side_goal' must be a whole number, not 'wide'"
    assert "Traceback" not in r.stderr


def test_show_draws_the_tree() -> None:
    r = rowpilot("show", TREES_DIR / "mission.yaml")
    assert r.returncode == 0
    for name in ("Mission", "LidarIn", "Idle", "GoHome", "TURNTOHOME", "Picking", "MotorsOut"):
        assert name in r.stdout


def test_show_of_a_missing_file_is_one_line() -> None:
    r = rowpilot("show", "no/such.yaml")
    assert r.returncode == 2 and r.stderr.strip() == "no/such.yaml:1:1: no such file"


def test_schema_command_prints_json() -> None:
    r = rowpilot("schema")
    assert r.returncode == 0 and json.loads(r.stdout)["title"] == "rowpilot tree file"


def test_replay_writes_a_trace_and_renders(tmp_path: Path) -> None:
    cap = tmp_path / "c.jsonl"
    cap.write_text('{"lidar": "A,000,1234,ZA,001,1240,ZA,00", "flags": []}\n{"lidar": "2,1251,Z", "flags": ["armBusy"]}\n')
    trace = tmp_path / "t.jsonl"
    r = rowpilot("replay", cap, "--trace", trace, "--render")
    assert r.returncode == 0, r.stderr
    lines = [json.loads(x) for x in trace.read_text().splitlines()]
    assert [x["module"] for x in lines] == ["Picking", "Idle"]
    assert "tick 1" in r.stdout and "/module" in r.stdout and "Idle" in r.stdout


@pytest.mark.parametrize(
    "line,message",
    [
        ("not json", "c.jsonl:2:1: not JSON"),
        ('["a list"]', "c.jsonl:2:1: a capture line is a JSON object"),
        ('{"lidar": 5}', "c.jsonl:2:2: 'lidar' must be a string"),
        ('{"lidar": "", "flags": ["laser"]}', "c.jsonl:2:15: unknown flag 'laser'"),
    ],
)
def test_malformed_capture_names_the_line(tmp_path: Path, line: str, message: str) -> None:
    cap = tmp_path / "c.jsonl"
    cap.write_text('{"lidar": ""}\n' + line + "\n")
    r = rowpilot("replay", cap)
    assert r.returncode == 2
    assert message in r.stderr and "Traceback" not in r.stderr


def test_help_imports_no_heavy_module() -> None:
    # `rowpilot --help` must start fast: the commands' modules (numpy, py_trees, serial) load only when named.
    code = ("import sys\nfrom rowpilot.app.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('numpy', 'py_trees', 'serial', 'yaml') if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip().splitlines()[-1] == "[]"


def test_replay_render_window_every_and_changed(tmp_path: Path) -> None:
    capture = Path(__file__).parents[1] / "data" / "conformance" / "mock.capture.jsonl"
    n = sum(1 for _ in capture.open())
    ticks = [json.loads(line).get("t") for line in capture.open()]

    def rendered(*extra: str) -> list[str]:
        r = rowpilot("replay", capture, "--render", *extra)
        assert r.returncode == 0, r.stderr
        return [line for line in r.stdout.splitlines() if line.startswith("── tick")]

    every = rendered("--every", "10")
    assert len(every) == -(-n // 10) and every[1].startswith("── tick 10 ")
    lo, hi = ticks[n // 4], ticks[n // 2]
    window = rendered("--from", str(lo), "--to", str(hi))
    assert len(window) == sum(lo <= t <= hi for t in ticks)
    assert window[0] == f"── tick {ticks.index(lo)}  t {lo:.3f} s ──"
    assert 0 < len(rendered("--changed")) < n
    text = rowpilot("replay", capture, "--render", "--every", "50").stdout
    assert "  /module = Picking" in text and "frozenset(" not in text


def test_replay_render_changed_leaves_out_the_mission_s_noisy_keys_whatever_the_mission(tmp_path: Path) -> None:
    # A field mission driving an aisle: the pose, the scan and the lines change every tick (declared noisy),
    # its states and commands seldom. Only the ticks where something that is news changed are drawn.
    capture = tmp_path / "run.capture.jsonl"
    r = rowpilot("sim", "--duration", "20", "--record", capture, "-q")
    assert r.returncode == 0, r.stderr
    out = rowpilot("replay", capture, "--tree", TREES_DIR / "field_mission.yaml", "--render", "--changed",
                   "--from", "5", "--to", "15").stdout
    drawn = [line for line in out.splitlines() if line.startswith("── tick")]
    assert 0 < len(drawn) < 100  # of 1000 ticks in the window (by a fixed list of the original's keys: all 1000)


def test_replay_render_every_must_be_positive(tmp_path: Path) -> None:
    capture = Path(__file__).parents[1] / "data" / "conformance" / "mock.capture.jsonl"
    r = rowpilot("replay", capture, "--render", "--every", "0")
    assert r.returncode == 2 and "--every" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("command", ["sim", "run", "replay", "validate", "show", "schema", "keys", "export", "sweep",
                                     "sim serve", "test", "log", "import"])
def test_every_subcommand_help_has_a_description_and_an_example(command: str) -> None:
    r = rowpilot(*command.split(), "--help")
    assert r.returncode == 0
    usage, _, rest = r.stdout.partition("\n\n")
    assert rest.strip() and not rest.lstrip().startswith(("positional", "options")), f"{command}: no description"
    assert "example" in r.stdout.lower() and f"rowpilot {command}" in r.stdout.split("xample", 1)[1]
