"""``rowpilot log FILE [--from S] [--to S] [--node NODE]... [--key KEY]...``: print a transition log.

``FILE`` is a ``.btlog`` (``--btlog``; BehaviorTree.CPP's FileLogger2 files
too) or a SQLite log (``--log``). With no ``--node`` or ``--key`` it prints
every transition (and, for SQLite, every key change) in the time window;
``--node`` prints that node's history (a uid, a name, or a path with ``*``),
``--key`` that key's. Times are seconds of the run's clock from its first tick.
"""

from __future__ import annotations

import argparse
import heapq
import sys
from pathlib import Path

from rowpilot.app.errors import UsageError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "log",
        help="print a transition log (.btlog or SQLite): a time window, a node's or a key's history",
        description="Print a transition log written by --btlog or --log: every transition and key change in a "
                    "time window, or one node's or one key's history.",
        epilog="examples:\n  rowpilot log run.sqlite --from 150 --to 152\n  rowpilot log run.sqlite --node FollowRoute\n"
               "  rowpilot log run.sqlite --key /go_home/phase\n  rowpilot log run.btlog --summary",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", type=Path, metavar="FILE", help="a .btlog or a SQLite log")
    p.add_argument("--from", dest="start", type=float, metavar="S", help="from S seconds")
    p.add_argument("--to", dest="end", type=float, metavar="S", help="up to S seconds")
    p.add_argument("--node", action="append", metavar="NODE", help="a node's transitions (uid, name or path; repeatable)")
    p.add_argument("--key", action="append", metavar="KEY", help="a key's changes (SQLite logs; repeatable)")
    p.add_argument("--session", type=int, metavar="N", help="the session of a SQLite log (default: the last)")
    p.add_argument("--summary", action="store_true", help="what the file holds: session, nodes, transitions, keys")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from rowpilot.app.loggers.query import Log, line

    if not args.file.is_file():
        raise UsageError(f"{args.file}: no such file")
    log = Log(args.file, args.session)
    out = sys.stdout
    if args.summary:
        print(log.describe(), file=out)
        keys = log.keys()
        if keys:
            print(f"  keys logged ({len(keys)}): {', '.join(keys)}", file=out)
        return 0
    keys = [k if k.startswith("/") else "/" + k for k in (args.key or [])]
    if keys and not log.has_board:
        raise UsageError(f"{args.file}: a .btlog holds transitions only; the blackboard is in a SQLite log (--log)")
    known = set(log.keys())
    for k in keys:
        if k not in known:
            import difflib

            close = difflib.get_close_matches(k, sorted(known), n=1)
            raise UsageError(f"key {k} never changed in this log" + (f" (did you mean {close[0]!r}?)" if close else ""))
    uids = {u for n in (args.node or []) for u in log.uids(n)}
    streams = []
    if uids or not keys:
        streams.append(r for r in log.transitions() if not uids or r.uid in uids)
    if keys:
        streams.extend(log.board(k) for k in keys)
    elif not uids:
        streams.append(log.board())
    shown = 0
    # Half a millisecond of slack: SQLite's transitions of one tick are a microsecond apart (a unique key).
    slack = 5e-4
    for row in heapq.merge(*streams, key=lambda r: r.t):
        if args.start is not None and row.t < args.start - slack:
            continue
        if args.end is not None and row.t > args.end + slack:
            break
        print(line(row, log.paths), file=out)
        shown += 1
    if shown == 0:
        print("(nothing in this window)", file=sys.stderr)
    return 0
