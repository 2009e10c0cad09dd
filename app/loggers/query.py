"""Reading a transition log back (``rowpilot log``): a ``.btlog`` or a SQLite log, as one kind of record.

Both give the tree's XML, each uid's node path, and the transitions in time
order; a SQLite log gives the blackboard's changes too. A node is named by
its uid, its name or its path (``*`` wildcards), as stand-ins name nodes.
"""

from __future__ import annotations

import fnmatch
import sqlite3
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

from rowpilot.app.errors import UsageError
from rowpilot.app.loggers.btlog import MAGIC, BtlogError, read_btlog
from rowpilot.app.loggers.transitions import NAMES

_SQLITE = b"SQLite format 3\x00"


@dataclass
class Row:
    """One line of the log: a transition (``uid`` set) or a key's new value (``key`` set)."""

    t: float  # s of the run's clock from its first tick
    tick: int | None
    uid: int | None = None
    previous: int | None = None
    status: int | None = None
    key: str | None = None
    value: str | None = None


def node_paths(xml: str) -> dict[int, str]:
    """uid -> the node's path (names from the root, as rowpilot names nodes) from a tree XML with ``_uid``s.

    A ``SubTree`` and the root of its body are one rowpilot node: both get the SubTree's path.
    """
    root = ET.fromstring(xml)
    trees = root.findall("BehaviorTree")
    by_path = {bt.get("_fullpath", ""): bt for bt in trees}
    main = root.get("main_tree_to_execute")
    start = next((bt for bt in trees if bt.get("_fullpath", "") == "" and (main is None or bt.get("ID") == main)),
                 trees[0] if trees else None)
    out: dict[int, str] = {}

    def walk(elem: ET.Element, path: str, same: bool) -> None:
        here = path if same else (f"{path}/{elem.get('name', elem.tag)}" if path else elem.get("name", elem.tag))
        uid = elem.get("_uid")
        if uid is not None:
            out[int(uid)] = here
        if elem.tag == "SubTree":
            body = by_path.get(elem.get("_fullpath", ""))
            if body is not None and len(body):
                walk(body[0], here, True)
            return
        for child in elem:
            walk(child, here, False)

    if start is not None and len(start):
        walk(start[0], "", False)
    return out


def _open(path: Path) -> sqlite3.Connection:
    """The log read-only; read-write only to roll back what a killed writer left half-written.

    A run killed inside a write (SIGKILL, a power cut) leaves a hot rollback journal beside the
    database, and SQLite must roll it back before anyone can read: a read-only connection cannot
    ("attempt to write a readonly database"). That rollback restores the last committed flush.
    """
    if not Path(f"{path}-journal").exists():
        return sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        db = sqlite3.connect(f"file:{path}?mode=rw", uri=True)
        db.execute("SELECT count(*) FROM sqlite_master").fetchone()  # the first read rolls the journal back
        return db
    except sqlite3.DatabaseError as exc:
        raise UsageError(f"{path}: a killed run's half-written flush cannot be rolled back ({exc})") from None


class Log:
    """A log file opened for reading."""

    def __init__(self, path: Path, session: int | None = None) -> None:
        self.path = path
        try:
            head = path.read_bytes()[:len(MAGIC)]
        except OSError as exc:
            raise UsageError(f"{path}: cannot read: {exc.strerror}") from None
        self.db: sqlite3.Connection | None = None
        if head.startswith(MAGIC):
            try:
                self.btlog = read_btlog(path)
            except BtlogError as exc:
                raise UsageError(str(exc)) from None
            self.xml = self.btlog.xml
            self.session = 1
            self.date = ""
            self.base = 0
        elif head.startswith(_SQLITE[:len(head)]) and len(head) >= 16:
            self.db = _open(path)
            try:
                sessions = [r[0] for r in self.db.execute("SELECT session_id FROM Definitions ORDER BY session_id")]
            except sqlite3.DatabaseError as exc:
                raise UsageError(f"{path}: not a transition log ({exc})") from None
            if not sessions:
                raise UsageError(f"{path}: the log holds no session")
            if session is not None and session not in sessions:
                raise UsageError(f"{path}: no session {session} (sessions: {', '.join(map(str, sessions))})")
            self.session = session if session is not None else sessions[-1]
            self.sessions = sessions
            self.date, self.xml = self.db.execute("SELECT date, xml_tree FROM Definitions WHERE session_id = ?",
                                                  (self.session,)).fetchone()
            base = self._one("SELECT base FROM Sessions WHERE session_id = ?")
            self.base = int(base) if base is not None else 0
        else:
            raise UsageError(f"{path}: neither a .btlog (FileLogger2) nor a SQLite log")
        self.paths = node_paths(self.xml)
        if self.db is not None:  # the Nodes table's paths, where the writer gave them
            for p, uid in self.db.execute("SELECT fullpath, node_uid FROM Nodes WHERE session_id = ?", (self.session,)):
                self.paths[int(uid)] = p

    def _one(self, sql: str) -> object:
        assert self.db is not None
        try:
            row = self.db.execute(sql, (self.session,)).fetchone()
        except sqlite3.OperationalError:  # a log BehaviorTree.CPP wrote has no Sessions table
            return None
        return row[0] if row else None

    @property
    def has_board(self) -> bool:
        return self.db is not None

    def uids(self, what: str) -> list[int]:
        """The uids a ``--node`` names: a number, a name or a path pattern."""
        if what.isdigit():
            if int(what) not in self.paths:
                raise UsageError(f"no node has uid {what} (uids 1 to {max(self.paths, default=0)})")
            return [int(what)]
        found = [u for u, p in self.paths.items()
                 if fnmatch.fnmatchcase(p, what) or fnmatch.fnmatchcase(p.rsplit("/", 1)[-1], what)]
        if not found:
            import difflib

            names = sorted({p.rsplit("/", 1)[-1] for p in self.paths.values()})
            close = difflib.get_close_matches(what, names, n=1)
            raise UsageError(f"no node named {what!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
        return sorted(found)

    def transitions(self) -> Iterator[Row]:
        """Every transition in time order, with the status each node had before."""
        last: dict[int, int] = {}
        if self.db is None:
            for tr in self.btlog.transitions:
                yield Row(tr.t_us / 1e6, None, tr.uid, last.get(tr.uid, 0), tr.status)
                last[tr.uid] = tr.status
            return
        rows = self.db.execute("SELECT timestamp, node_uid, state, extra_data FROM Transitions WHERE session_id = ? "
                               "ORDER BY timestamp", (self.session,))
        for stamp, uid, state, extra in rows:
            tick = int(extra) if isinstance(extra, str) and extra.isdigit() else None
            yield Row((stamp - self.base) / 1e6, tick, uid, last.get(uid, 0), state)
            last[uid] = state

    def board(self, key: str | None = None) -> Iterator[Row]:
        if self.db is None:
            return
        sql = "SELECT timestamp, tick, key, value FROM Blackboard WHERE session_id = ?"
        args: tuple = (self.session,)
        if key is not None:
            sql += " AND key = ?"
            args += (key,)
        for stamp, tick, k, value in self.db.execute(sql + " ORDER BY timestamp, rowid", args):
            yield Row((stamp - self.base) / 1e6, tick, key=k, value=value)

    def keys(self) -> list[str]:
        if self.db is None:
            return []
        return [r[0] for r in self.db.execute("SELECT DISTINCT key FROM Blackboard WHERE session_id = ? ORDER BY key",
                                              (self.session,))]

    def describe(self) -> str:
        n = sum(1 for _ in self.transitions())
        kind = "FileLogger2 log" if self.db is None else f"SQLite log, session {self.session} of {len(self.sessions)}"
        when = f", written {self.date}" if self.date else ""
        return f"{self.path}: {kind}{when}; {len(self.paths)} node uids, {n} transitions"


def line(row: Row, paths: dict[int, str]) -> str:
    tick = f"tick {row.tick:<6d} " if row.tick is not None else ""
    if row.uid is not None:
        return (f"{row.t:10.3f} s  {tick}[{row.uid}] {paths.get(row.uid, '?')}  "
                f"{NAMES.get(row.previous or 0, '?')} -> {NAMES.get(row.status or 0, '?')}")
    return f"{row.t:10.3f} s  {tick}{row.key} = {row.value}"


__all__ = ["Log", "Row", "line", "node_paths"]
