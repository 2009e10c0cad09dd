#!/usr/bin/env python3
"""Rewrite the docs' measured tables from the output of the commands that produce them, never by hand.

    python docs/tables.py [--run] [--out DIR] [NAME ...]

A table in a page sits between ``<!-- table NAME: start -->`` and ``<!-- table NAME: end -->``; NAME
is one of :data:`TABLES`, each the summary of a sweep (``rowpilot sweep SPEC --out DIR/NAME``
writes ``summary.md``). With ``--run`` the sweeps run first (``--resume``: runs already in DIR are
kept; the shipped sweeps take tens of minutes on two cores); without it the summaries already in
DIR are used. The lines between the markers become the summary's table, and the line after the
start marker names the command and the rowpilot version that made it.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Table:
    spec: str  # the sweep spec, from the repository's folder
    page: str  # the page under docs/
    #: The summary's last columns this page's table was measured before (they did not exist then): the
    #: table is that older summary as it was printed, never padded by hand. ``--run`` makes it whole;
    #: then empty this.
    predates: tuple[str, ...] = ()


#: Issue 20's columns (distance and calls for help), newer than the tables below: no recorded results
#: of those sweeps were kept, and the whole sweeps take hours on this machine's two shared cores.
_ISSUE_20 = ("km", "calls", "m per call")

TABLES = {
    "sweep-nav": Table("sweeps/field_mission.yaml", "design/field-mission.md"),
    "sweep-home": Table("sweeps/go_home.yaml", "design/go-home.md", _ISSUE_20),
    # Issue 19's stratified parts (seed 0 of each field), on docs/field-mission.md:
    "field-mission-home": Table("sweeps/go_home_seed0.yaml", "field-mission.md"),
    "field-mission-nav": Table("sweeps/field_mission_seed0.yaml", "field-mission.md"),
    # Issues 19 and 20's field's end (seeds 0-4 of the default field and nav_single_plants):
    "field-end": Table("sweeps/field_end.yaml", "field-mission.md"),
}


def block(name: str) -> re.Pattern[str]:
    return re.compile(rf"(<!-- table {re.escape(name)}: start -->\n)(.*?)(<!-- table {re.escape(name)}: end -->)", re.S)


def table_of(summary: str) -> str:
    """The Markdown table of a sweep's summary.md (its header, rule and rows)."""
    lines = [line for line in summary.splitlines() if line.startswith("|")]
    if len(lines) < 3:
        raise ValueError("the summary holds no table")
    return "\n".join(lines) + "\n"


def rewrite(page_text: str, name: str, table: str, spec: str) -> str:
    pattern = block(name)
    if not pattern.search(page_text):
        raise ValueError(f"no <!-- table {name}: start/end --> markers")
    note = f"<!-- made by: rowpilot sweep {spec} (rowpilot {version('rowpilot')}); python docs/tables.py {name} -->\n"
    return pattern.sub(lambda m: m.group(1) + note + table + m.group(3), page_text)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", metavar="NAME", help=f"tables to rewrite (default all: {', '.join(TABLES)})")
    ap.add_argument("--run", action="store_true", help="run the sweeps first (--resume)")
    ap.add_argument("--out", type=Path, default=REPO / "sweep-results", help="where the sweeps' outputs are")
    args = ap.parse_args(argv)
    names = args.names or list(TABLES)
    for name in names:
        if name not in TABLES:
            ap.error(f"unknown table {name!r} (tables: {', '.join(TABLES)})")
        t = TABLES[name]
        out = args.out / name
        if args.run:
            subprocess.run([sys.executable, "-m", "rowpilot", "sweep", str(REPO / t.spec), "--out", str(out), "--resume",
                            "--dashboard", "none"], check=True)
        page = REPO / "docs" / t.page
        page.write_text(rewrite(page.read_text(encoding="utf-8"), name, table_of((out / "summary.md").read_text()), t.spec),
                        encoding="utf-8")
        print(f"{t.page}: table {name} from {out / 'summary.md'}")
        if t.predates:
            print(f"  (now whole: empty TABLES[{name!r}].predates, {', '.join(t.predates)})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
