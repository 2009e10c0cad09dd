"""A run's transitions and blackboard changes in SQLite, in BehaviorTree.CPP's SqliteLogger tables and one more.

BehaviorTree.CPP's ``SqliteLogger`` (``loggers/bt_sqlite_logger.h``) writes
three tables; rowpilot writes the same, with the same columns:

- ``Definitions(session_id, date, xml_tree)``: one row per run (a session),
  the tree as ``rowpilot export --uids`` writes it;
- ``Nodes(session_id, fullpath, node_uid)``: each uid and its node's path
  (rowpilot's: the names from the root joined by ``/``, as stand-ins and
  coverage name nodes);
- ``Transitions(timestamp, session_id, node_uid, duration, state, extra_data)``:
  every status change; ``timestamp`` is µs of the run's clock from its first
  tick, made unique as SqliteLogger does (one more than the last if equal),
  ``duration`` the µs since the node started RUNNING when it stops,
  ``extra_data`` the tick number;

and rowpilot's own ``Blackboard(timestamp, session_id, tick, key, value)``:
each key's value (as ``rowpilot replay --render`` shows it) whenever it
changed, numpy arrays left out; and ``Sessions(session_id, base)``: the
timestamp of the session's clock zero (0, or past the sessions before it:
the primary key is unique across sessions), so its times are
``(timestamp - base) / 1e6`` s.

A file written before is appended to as a new session only with
``append=True`` (as SqliteLogger's ``append``); otherwise its rows are
deleted first. Rows are committed by a writer thread every
:data:`FLUSH_S` s, so a killed run leaves a readable database lacking at
most the last 100 ms (SQLite's journal rolls back a half-written commit).
"""

from __future__ import annotations

import sqlite3
import threading
from collections import deque
from pathlib import Path
from typing import Any

from rowpilot.app.runner import show_value

FLUSH_S = 0.05

SCHEMA = (
    "CREATE TABLE IF NOT EXISTS Transitions (timestamp INTEGER PRIMARY KEY NOT NULL, session_id INTEGER NOT NULL, "
    "node_uid INTEGER NOT NULL, duration INTEGER, state INTEGER NOT NULL, extra_data VARCHAR);",
    "CREATE TABLE IF NOT EXISTS Nodes (session_id INTEGER NOT NULL, fullpath VARCHAR, node_uid INTEGER NOT NULL);",
    "CREATE TABLE IF NOT EXISTS Definitions (session_id INTEGER PRIMARY KEY AUTOINCREMENT, date TEXT NOT NULL, "
    "xml_tree TEXT NOT NULL);",
    "CREATE TABLE IF NOT EXISTS Blackboard (timestamp INTEGER NOT NULL, session_id INTEGER NOT NULL, "
    "tick INTEGER NOT NULL, key TEXT NOT NULL, value TEXT);",
    "CREATE INDEX IF NOT EXISTS BlackboardKey ON Blackboard (session_id, key, timestamp);",
    "CREATE TABLE IF NOT EXISTS Sessions (session_id INTEGER PRIMARY KEY, base INTEGER NOT NULL);",
)


class SqliteWriter:
    """Opens (or creates) the database and a session, then writes each tick's changes from a thread of its own."""

    def __init__(self, path: str | Path, xml: str, nodes: list[tuple[str, int]], append: bool = False,
                 flush_every: float = FLUSH_S) -> None:
        self.path = str(path)
        # The writer thread alone uses the connection once __init__ returns.
        self.db = sqlite3.connect(self.path, check_same_thread=False, isolation_level=None)
        db = self.db
        db.execute("PRAGMA journal_mode=DELETE")
        for statement in SCHEMA:
            db.execute(statement)
        db.execute("BEGIN")
        if not append:
            for table in ("Transitions", "Definitions", "Nodes", "Blackboard", "Sessions"):
                db.execute(f"DELETE FROM {table}")
        db.execute("INSERT INTO Definitions (date, xml_tree) VALUES (datetime('now','localtime'), ?)", (xml,))
        self.session = int(db.execute("SELECT MAX(session_id) FROM Definitions").fetchone()[0])
        db.executemany("INSERT INTO Nodes VALUES (?, ?, ?)", [(self.session, p, uid) for p, uid in nodes])
        last = db.execute("SELECT MAX(timestamp) FROM Transitions").fetchone()[0]
        last_b = db.execute("SELECT MAX(timestamp) FROM Blackboard").fetchone()[0]
        self.base = 0 if last is None and last_b is None else max(int(last or 0), int(last_b or 0)) + 1
        db.execute("INSERT INTO Sessions VALUES (?, ?)", (self.session, self.base))
        db.execute("COMMIT")
        self._stamp = self.base - 1  # the primary key stays unique across sessions
        self._running: dict[int, int] = {}  # uid -> timestamp it started RUNNING
        self.queue: deque[tuple[int, int, list[tuple[int, int, int]], list[tuple[str, Any]]]] = deque()
        self.flush_every = flush_every
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="sqlite log writer", daemon=True)
        self._thread.start()

    def add(self, t_us: int, tick: int, changes: list[tuple[int, int, int]], board: list[tuple[str, Any]]) -> None:
        """Queue one tick: its transitions ``(uid, previous, status)`` and its changed keys ``(key, value)``."""
        if changes or board:
            self.queue.append((t_us, tick, changes, board))

    def _loop(self) -> None:
        while not self._stop.wait(self.flush_every):
            self._drain()
        self._drain()

    def _drain(self) -> None:
        queue = self.queue
        if not queue:
            return
        rows, values = [], []
        session = self.session
        while queue:
            t_us, tick, changes, board = queue.popleft()
            t_us += self.base
            for uid, previous, status in changes:
                stamp = self._stamp = max(self._stamp + 1, t_us)
                duration = 0
                if status == 1 and previous != 1:
                    self._running[uid] = stamp
                elif previous == 1 and status != 1:
                    duration = stamp - self._running.pop(uid, stamp)
                rows.append((stamp, session, uid, duration, status, str(tick)))
            for key, value in board:
                values.append((t_us, session, tick, key, show_value(value)))
        db = self.db
        db.execute("BEGIN")
        db.executemany("INSERT INTO Transitions VALUES (?, ?, ?, ?, ?, ?)", rows)
        db.executemany("INSERT INTO Blackboard VALUES (?, ?, ?, ?, ?)", values)
        db.execute("COMMIT")

    def close(self) -> None:
        if self._stop.is_set():
            return
        self._stop.set()
        self._thread.join()
        self.db.close()


__all__ = ["SqliteWriter", "SCHEMA"]
