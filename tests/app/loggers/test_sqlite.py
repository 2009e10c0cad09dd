"""--log: SqliteLogger's tables (and the blackboard's changes), and ``rowpilot log`` reading them back."""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.app.loggers.btlog import read_btlog

REPO = Path(__file__).resolve().parents[3]
NOISE = REPO / "tests" / "data" / "conformance" / "noise.capture.jsonl"
TRACE = [json.loads(line) for line in (REPO / "tests" / "data" / "conformance" / "noise.trace.jsonl").read_text().splitlines()]

#: bt_sqlite_logger.h's schema, column by column.
BTCPP_COLUMNS = {
    "Definitions": ["session_id", "date", "xml_tree"],
    "Nodes": ["session_id", "fullpath", "node_uid"],
    "Transitions": ["timestamp", "session_id", "node_uid", "duration", "state", "extra_data"],
}


@pytest.fixture(scope="module")
def logged(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("logs")
    db, btlog = folder / "run.sqlite", folder / "run.btlog"
    assert main(["replay", str(NOISE), "--log", str(db), "--btlog", str(btlog)]) == 0
    return db, btlog


def test_the_tables_are_sqlite_loggers(logged) -> None:
    db = sqlite3.connect(logged[0])
    for table, columns in BTCPP_COLUMNS.items():
        assert [r[1] for r in db.execute(f"PRAGMA table_info({table})")] == columns
    (xml,) = db.execute("SELECT xml_tree FROM Definitions").fetchone()
    assert xml == read_btlog(logged[1]).xml


def test_transitions_are_the_btlogs_with_unique_timestamps(logged) -> None:
    db = sqlite3.connect(logged[0])
    rows = db.execute("SELECT timestamp, node_uid, state, extra_data FROM Transitions ORDER BY timestamp").fetchall()
    assert [(uid, state) for _, uid, state, _ in rows] == [(t.uid, t.status) for t in read_btlog(logged[1]).transitions]
    stamps = [r[0] for r in rows]
    assert len(set(stamps)) == len(stamps)
    assert all(int(extra) * 20_000 <= stamp for stamp, _, _, extra in rows)  # extra_data: the tick (50 Hz capture)


def test_the_blackboard_history_is_the_traces(logged, capsys) -> None:
    changes, last = [], None
    for line in TRACE:
        if line["module"] != last:
            changes.append((line["tick"], line["module"]))
            last = line["module"]
    assert main(["log", str(logged[0]), "--key", "module"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [(int(ln.split()[3]), ln.split(" = ")[1]) for ln in out] == changes


def test_log_prints_a_window_and_a_nodes_history(logged, capsys) -> None:
    assert main(["log", str(logged[0]), "--from", "15.2", "--to", "15.2"]) == 0
    window = capsys.readouterr().out.splitlines()
    assert window and all(ln.split()[0] == "15.200" for ln in window)
    assert any("/flags = {armBusy}" in ln for ln in window) and any("-> SUCCESS" in ln for ln in window)
    assert main(["log", str(logged[1]), "--node", "Idle"]) == 0
    idle = capsys.readouterr().out.splitlines()
    assert idle and all("/Idle  " in ln for ln in idle)
    assert any(ln.endswith("FAILURE -> SUCCESS") for ln in idle)


@pytest.mark.parametrize("args, message", [
    (["--node", "Idel"], "no node named 'Idel' (did you mean 'Idle'?)"),
    (["--key", "/modul"], "never changed in this log (did you mean '/module'?)"),
])
def test_log_says_what_it_cannot_find(logged, capsys, args, message) -> None:
    assert main(["log", str(logged[0]), *args]) == 2
    assert message in capsys.readouterr().err


def test_a_btlog_has_no_blackboard(logged, capsys) -> None:
    assert main(["log", str(logged[1]), "--key", "module"]) == 2
    assert "SQLite log" in capsys.readouterr().err


def test_runs_appended_are_sessions(tmp_path: Path, capsys) -> None:
    db = tmp_path / "runs.sqlite"
    assert main(["replay", str(NOISE), "--log", str(db)]) == 0
    assert main(["replay", str(NOISE), "--log", str(db), "--log-append"]) == 0
    capsys.readouterr()
    assert main(["log", str(db), "--session", "1", "--key", "module"]) == 0
    first = capsys.readouterr().out
    assert main(["log", str(db), "--key", "module"]) == 0  # the last session
    assert capsys.readouterr().out == first  # the same run, on its own clock
    assert main(["replay", str(NOISE), "--log", str(db)]) == 0  # not appended: one session again
    assert sqlite3.connect(db).execute("SELECT COUNT(*) FROM Definitions").fetchone()[0] == 1


def test_not_a_log(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "x.btlog"
    bad.write_text("hello")
    assert main(["log", str(bad)]) == 2
    assert "neither a .btlog" in capsys.readouterr().err


def test_a_log_a_killed_run_left_mid_flush_is_read_to_its_last_flush(logged, tmp_path: Path, capsys) -> None:
    db = tmp_path / "killed.sqlite"
    db.write_bytes(logged[0].read_bytes())
    (before,) = sqlite3.connect(db).execute("SELECT count(*) FROM Transitions").fetchone()
    # A writer killed inside its flush: the rollback journal is left beside the database, hot.
    killed = subprocess.run([sys.executable, "-c", (
        "import os, sqlite3, sys\n"
        "db = sqlite3.connect(sys.argv[1], isolation_level=None)\n"
        "db.execute('PRAGMA journal_mode=DELETE'); db.execute('PRAGMA cache_size=1')  # pages spill into the file\n"
        "db.execute('BEGIN'); db.execute('DELETE FROM Transitions')\n"
        "os._exit(9)\n"), str(db)])
    assert killed.returncode == 9 and Path(f"{db}-journal").exists()
    assert main(["log", str(db), "--summary"]) == 0, capsys.readouterr().err
    (after,) = sqlite3.connect(f"file:{db}?mode=ro", uri=True).execute("SELECT count(*) FROM Transitions").fetchone()
    assert after == before > 0  # the half-done flush rolled back, every committed transition there
