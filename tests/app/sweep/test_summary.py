"""The summary table per field x tree, from rows."""

from __future__ import annotations

from pathlib import Path

from rowpilot.app.sweep import summary


def row(field="f.yaml", tree="t.yaml", flags="field", error="", **metrics):
    base = {"field": field, "tree": tree, "flags": flags, "error": error, "aisles": 6}
    base.update(metrics)
    return base


ROWS = [
    row(aisles_completed=6, collisions=0, **{"cross_track_interior_cm.rms": 0.8}),
    row(aisles_completed=3, collisions=2, **{"cross_track_interior_cm.rms": 1.2, "left_field.t": 80.0}),
    row(aisles_completed=0, collisions=1, **{"cross_track_interior_cm.rms": 3.0, "go_home_episodes.count": 2,
                                             "go_home_episodes.stop_error_m.max": 0.21,
                                             "go_home_episodes.stop_error_m.null": 1,
                                             "go_home_episodes.flag_cleared_s.null": 0,
                                             "go_home_episodes.resumed_in_aisle_left.true": 1}),
    row(error="RuntimeError: boom"),
    row(tree="u.yaml", aisles_completed=6, collisions=0),
]


def test_groups_pool_runs_and_count_failures_apart():
    groups = summary.summarise(ROWS, [])
    assert [(g["field"], g["tree"], g["n"], g["failed"]) for g in groups] == [("f.yaml", "t.yaml", 4, 1),
                                                                             ("f.yaml", "u.yaml", 1, 0)]
    g = groups[0]
    assert g["aisles_pct"] == 50.0  # 9 of 18
    assert (g["contact_runs"], g["contacts"], g["left_runs"]) == (2, 3, 1)
    assert (g["rms_median"], g["rms_max"]) == (1.2, 3.0)
    assert (g["go_home_max"], g["stops"], g["episodes"]) == (0.21, 1, 2)
    assert (g["resumed"], g["cleared"]) == (1, 2)  # one of the two episodes whose flag cleared went back
    assert summary.table_rows(groups) == [
        ("f.yaml", "t.yaml", "4 (1 failed)", "50", "2/3 (3)", "1/3", "1.2 (3.0)", "0.21 (1/2)", "1/2", "0.00", "0 (0/3)", "-"),
        ("f.yaml", "u.yaml", "1", "100", "0/1 (0)", "0/1", "-", "-", "-", "0.00", "0 (0/1)", "-"),
    ]


def test_overrides_and_schedules_split_groups():
    rows = [row(aisles_completed=1, collisions=0, **{"P.q": 1}), row(aisles_completed=2, collisions=0, **{"P.q": 2}),
            row(flags="", aisles_completed=3, collisions=0, **{"P.q": 2})]
    labels = [r[1] for r in summary.table_rows(summary.summarise(rows, ["P.q"]))]
    assert labels == ["t.yaml, flags field, P.q=1", "t.yaml, flags field, P.q=2", "t.yaml, flags none, P.q=2"]


def test_markdown_and_text_tables():
    groups = summary.summarise(ROWS, [])
    md = summary.markdown(groups, "study").splitlines()
    assert md[0] == "# study"
    assert md[2] == "| " + " | ".join(summary.HEADER) + " |"
    assert md[4] == "| f.yaml | t.yaml | 4 (1 failed) | 50 | 2/3 (3) | 1/3 | 1.2 (3.0) | 0.21 (1/2) | 1/2 | 0.00 | 0 (0/3) | - |"
    text = summary.text(groups).splitlines()
    assert text[0].split()[:2] == ["field", "tree"] and len(text) == 4


def test_plots(tmp_path: Path):
    groups = summary.summarise(ROWS, [])
    summary.plot(groups, ROWS, [], tmp_path / "bars.png")
    rows = [row(aisles_completed=k, collisions=0, **{"P.q": k}) for k in (1, 2, 3)]
    summary.plot(summary.summarise(rows, ["P.q"]), rows, ["P.q"], tmp_path / "heat.png")
    for name in ("bars.png", "heat.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
