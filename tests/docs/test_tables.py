"""The docs' measured tables are a command's output, rewritten by docs/tables.py, never edited by hand."""

from __future__ import annotations

import importlib.util
import re
import sys

import pytest

from rowpilot.app.sweep import summary
from tests.support.doc_blocks import REPO

spec = importlib.util.spec_from_file_location("rowpilot_docs_tables", REPO / "docs" / "tables.py")
tables = importlib.util.module_from_spec(spec)
sys.modules.setdefault(spec.name, tables)  # its dataclass looks its module up
spec.loader.exec_module(tables)


@pytest.mark.parametrize("name", sorted(tables.TABLES))
def test_each_table_is_in_its_page_with_the_columns_the_sweep_prints_now(name: str) -> None:
    t = tables.TABLES[name]
    assert (REPO / t.spec).is_file()
    page = (REPO / "docs" / t.page).read_text(encoding="utf-8")
    found = tables.block(name).search(page)
    assert found, f"docs/{t.page} has no table {name}"
    header = next(line for line in found.group(2).splitlines() if line.startswith("|"))
    # A table measured before the summary's newest columns existed is that older summary, as printed:
    # those columns are the header's last ones, absent, and nothing else differs.
    assert summary.HEADER[len(summary.HEADER) - len(t.predates):] == t.predates
    columns = summary.HEADER[:len(summary.HEADER) - len(t.predates)]
    assert header == "| " + " | ".join(columns) + " |", "the sweep's summary changed: python docs/tables.py --run"
    rows = [line for line in found.group(2).splitlines() if line.startswith("|")][2:]
    assert rows and all(line.count(" | ") == len(columns) - 1 for line in rows)


def test_a_table_is_rewritten_from_a_summary_as_the_sweep_writes_it() -> None:
    rows = [{"field": "f.yaml", "tree": "t.yaml", "flags": "field", "aisles": 6, "aisles_completed": 6, "collisions": 0,
             "cross_track_interior_cm.rms": 0.1, "go_home_episodes.count": 0}]
    written = summary.markdown(summary.summarise(rows, []), title="study")
    page = "text\n<!-- table sweep-nav: start -->\n| old |\n<!-- table sweep-nav: end -->\nmore\n"
    new = tables.rewrite(page, "sweep-nav", tables.table_of(written), "sweeps/field_mission.yaml")
    assert "| old |" not in new and new.endswith("<!-- table sweep-nav: end -->\nmore\n")
    assert re.search(r"<!-- made by: rowpilot sweep sweeps/field_mission\.yaml \(rowpilot [\d.]+\)", new)
    assert "| f.yaml |" in new and "| " + " | ".join(summary.HEADER) + " |" in new
    with pytest.raises(ValueError):
        tables.rewrite("no markers\n", "sweep-nav", "| x |\n", "s.yaml")
