"""Rows: the flattening of ``sim --metrics`` into scalar columns, and the files they go to.

- ``OUT/runs.jsonl``: the journal, one row appended (and flushed) as each
  run finishes, so a sweep that is killed loses only the runs in flight;
  ``--resume`` reads it back.
- ``OUT/runs.csv`` (and ``OUT/runs.parquet`` when pyarrow is installed): the
  spec's runs in the spec's order, written at the end.

Flattening: nested mappings become ``a.b`` columns; a list of numbers of up
to three items becomes ``a.0 .. a.2`` (a point); any other list becomes
``a.count`` and, for a list of mappings (``headland_turns``,
``collision_list``, ``go_home_episodes`` ...), ``a.KEY.max`` for each numeric
key, ``a.KEY.true`` for each true/false key and ``a.KEY.null`` (how many
items have none) for each key that is sometimes null, and ``a.KEY`` for each
text key: its values in order, joined by `` | `` (the reasons of a run's calls
for help, ``interventions.reason``, are then one column a table can count).
Strings stay strings.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, Iterable

if TYPE_CHECKING:
    from rowpilot.app.sweep.spec import Run

#: Columns every row starts with, before the override columns and the metrics.
ID_COLUMNS = ("key", "field", "tree", "seed", "flags", "duration", "rate", "world", "operator", "group")
#: Columns every row ends with.
TAIL_COLUMNS = ("wall_s", "worker", "error")
#: Metric columns that depend on the machine, not on the run (left out when comparing rows).
WALL_COLUMNS = ("wall_time", "real_time_factor", "wall_s", "worker")
#: Metrics that say again what the row's identity columns say.
_REDUNDANT = ("tree", "seed", "rate", "world")


def base_row(run: "Run") -> dict[str, Any]:
    row: dict[str, Any] = {"key": run.key, "field": run.field, "tree": run.tree, "seed": run.seed,
                           "flags": run.flags_text, "duration": run.duration, "rate": run.rate, "world": run.world,
                           "operator": run.operator, "group": run.group or run.field}
    for name, value in run.overrides:
        row[name] = value
    return row


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def flatten_metrics(metrics: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Every scalar of a metrics dict under its dotted name (see the module docstring)."""
    out: dict[str, Any] = {}
    for name, value in metrics.items():
        if not prefix and name in _REDUNDANT:
            continue
        col = f"{prefix}{name}"
        if isinstance(value, dict):
            out.update(flatten_metrics(value, col + "."))
        elif isinstance(value, (list, tuple)):
            out.update(_flatten_list(col, list(value)))
        elif value is None or isinstance(value, (str, bool, int, float)):
            out[col] = value
        else:
            out[col] = str(value)
    if not prefix and "field" in out:
        out["field_name"] = out.pop("field")  # the field file's 'name'; 'field' is the file
    return out


def _flatten_list(col: str, items: list[Any]) -> dict[str, Any]:
    if items and len(items) <= 3 and all(_is_number(v) for v in items) and not col.endswith("_list"):
        return {f"{col}.{i}": v for i, v in enumerate(items)}
    out: dict[str, Any] = {f"{col}.count": len(items)}
    dicts = [v for v in items if isinstance(v, dict)]
    if not dicts:
        return out
    keys: list[str] = []
    for d in dicts:
        keys.extend(k for k in d if k not in keys)
    for k in keys:
        values = [d.get(k) for d in dicts]
        present = [v for v in values if v is not None]
        if any(v is None for v in values):
            out[f"{col}.{k}.null"] = len(values) - len(present)
        if present and all(isinstance(v, bool) for v in present):
            out[f"{col}.{k}.true"] = sum(present)
        elif present and all(_is_number(v) for v in present):
            out[f"{col}.{k}.max"] = max(present)
        elif present and all(isinstance(v, str) for v in present):
            out[f"{col}.{k}"] = " | ".join(present)
    return out


def columns(rows: Iterable[dict[str, Any]], override_names: Iterable[str]) -> list[str]:
    """Identity, overrides, the metrics (in the order first seen), then wall_s, worker, error."""
    head = [*ID_COLUMNS, *override_names]
    seen = dict.fromkeys(head)
    metrics: dict[str, None] = {}
    for row in rows:
        for c in row:
            if c not in seen and c not in TAIL_COLUMNS:
                metrics.setdefault(c)
    return [*head, *metrics, *TAIL_COLUMNS]


def _cell(v: Any) -> Any:
    if v is None:
        return ""
    if isinstance(v, float) and math.isnan(v):
        return ""
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return v


def write_csv(path: Path, rows: list[dict[str, Any]], cols: list[str]) -> None:
    tmp = path.with_suffix(".csv.part")
    with open(tmp, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for row in rows:
            w.writerow({c: _cell(row.get(c)) for c in cols})
    tmp.replace(path)


def parquet_available() -> bool:
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def write_parquet(path: Path, rows: list[dict[str, Any]], cols: list[str]) -> bool:
    """Write ``rows`` as Parquet if pyarrow is installed; False if it is not."""
    if not parquet_available():
        return False
    import pyarrow as pa
    import pyarrow.parquet as pq

    data: dict[str, list[Any]] = {}
    for c in cols:
        values = [row.get(c) for row in rows]
        kinds = {type(v) for v in values if v is not None}
        if kinds == {bool} or kinds <= {int, float} and kinds:
            data[c] = values if kinds != {int, float} else [None if v is None else float(v) for v in values]
        else:
            data[c] = [None if v is None else (v if isinstance(v, str) else json.dumps(v)) for v in values]
    pq.write_table(pa.table(data), path)
    return True


class Journal:
    """``runs.jsonl``: rows appended as runs finish; a torn last line (a kill mid-write) is ignored."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fh: IO[str] | None = None

    def read(self) -> dict[str, dict[str, Any]]:
        """The rows on file, by run key (the last row of a key wins)."""
        out: dict[str, dict[str, Any]] = {}
        if not self.path.exists():
            return out
        with open(self.path, encoding="utf-8") as fh:
            for line in fh:
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if isinstance(row, dict) and "key" in row:
                    out[row["key"]] = row
        return out

    def append(self, rows: Iterable[dict[str, Any]]) -> None:
        if self._fh is None:
            self._terminate_torn_line()
            self._fh = open(self.path, "a", encoding="utf-8")
        for row in rows:
            self._fh.write(json.dumps(row) + "\n")
        self._fh.flush()

    def _terminate_torn_line(self) -> None:
        if self.path.exists() and self.path.stat().st_size:
            with open(self.path, "rb") as fh:
                fh.seek(-1, 2)
                if fh.read(1) != b"\n":
                    with open(self.path, "a", encoding="utf-8") as out:
                        out.write("\n")

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))
