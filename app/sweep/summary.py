"""The table a sweep ends with: one line per field x tree (x flag schedule x override values).

| column | what |
|---|---|
| runs | runs in the group; ``(n failed)`` when some raised (their rows hold the error) |
| aisles % | aisles completed (each aisle once: ``aisles_covered``) over aisles in the field, all runs pooled |
| contacts | runs with a collision / runs, and collisions in all |
| left field | runs that left the field / runs |
| cross-track RMS cm | the interior cross-track RMS: median over runs (worst run) |
| go-home error m | the worst distance from home at a go-home stop (``go_home_episodes``), stops / episodes; ``-`` when no run had one |
| resumed | go-home episodes that resumed in the aisle they left / episodes whose flag cleared; ``-`` when none cleared |
| km | distance driven, all runs pooled |
| calls | calls for help (interventions) in all, and the runs with one / runs |
| m per call | metres driven per call for help, pooled (``-`` with no call) |

Runs of generated fields (``fields: [{generate: SPEC, count: N}]``) are
grouped by the generator and the field's profile (``SPEC [curved plants]``),
with one more line per generator pooling all its profiles (``SPEC [all]``).

Failed runs count only in ``runs``. ``--plot`` draws ``summary.png``: per
field, bars of aisles %, contacts and cross-track RMS for each tree, or, when
one override takes several values (and the flag schedule does not vary), a
heatmap of aisles % over its values per tree.
"""

from __future__ import annotations

import statistics
from pathlib import Path
from typing import Any

HEADER = ("field", "tree", "runs", "aisles %", "contacts", "left field", "cross-track RMS cm", "go-home error m", "resumed",
          "km", "calls", "m per call")


def _num(row: dict[str, Any], col: str) -> float | None:
    v = row.get(col)
    if v is None or v == "" or isinstance(v, bool):
        return None
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def group_key(row: dict[str, Any], override_names: list[str], several_flags: bool,
              several_worlds: bool = False) -> tuple[Any, ...]:
    # The group (a field, or a generator's profile) first: the generator's pooled line replaces key[0] only.
    return (row.get("group") or row["field"], *((row.get("world"),) if several_worlds else ()), row["tree"],
            *((row["flags"],) if several_flags else ()), *(row.get(n) for n in override_names))


def _covered(row: dict[str, Any]) -> float:
    """The distinct aisles a run completed (``aisles_covered``; rows written before it: ``aisles_completed``)."""
    v = _num(row, "aisles_covered")
    return v if v is not None else (_num(row, "aisles_completed") or 0.0)


def _generator(row: dict[str, Any]) -> str | None:
    """The generator spec a row's field was drawn from (its group "SPEC [profile]"), or None for a field file."""
    group = row.get("group") or ""
    if group and group != row["field"] and group.endswith("]") and " [" in group:
        return group.rsplit(" [", 1)[0]
    return None


def summarise(rows: list[dict[str, Any]], override_names: list[str]) -> list[dict[str, Any]]:
    """One dict per group, in the rows' order: the header's columns plus the numbers behind them."""
    several_flags = len({r["flags"] for r in rows}) > 1
    several_worlds = len({r.get("world") or "2d" for r in rows}) > 1
    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    pooled: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for row in rows:
        key = group_key(row, override_names, several_flags, several_worlds)
        groups.setdefault(key, []).append(row)
        gen = _generator(row)
        if gen is not None:
            pooled.setdefault((f"{gen} [all]", *key[1:]), []).append(row)
    for pkey, members in pooled.items():  # a line pooling a generator's profiles, when it drew several
        gen = pkey[0][:-len(" [all]")]
        if sum(1 for k in list(groups) if k[1:] == pkey[1:] and str(k[0]).startswith(gen + " [")) > 1:
            groups[pkey] = members
    out = []
    for key, members in groups.items():
        ok = [r for r in members if not r.get("error")]
        failed = len(members) - len(ok)
        aisles = sum(_num(r, "aisles") or 0 for r in ok)
        completed = sum(_covered(r) for r in ok)
        contact_runs = sum(1 for r in ok if (_num(r, "collisions") or 0) > 0)
        contacts = int(sum(_num(r, "collisions") or 0 for r in ok))
        left = sum(1 for r in ok if _num(r, "left_field.t") is not None)
        rms = [v for r in ok if (v := _num(r, "cross_track_interior_cm.rms")) is not None]
        episodes = sum(_num(r, "go_home_episodes.count") or 0 for r in ok)
        no_stop = sum(_num(r, "go_home_episodes.stop_error_m.null") or 0 for r in ok)
        errors = [v for r in ok if (v := _num(r, "go_home_episodes.stop_error_m.max")) is not None]
        never_cleared = sum(_num(r, "go_home_episodes.flag_cleared_s.null") or 0 for r in ok)
        resumed = sum(_num(r, "go_home_episodes.resumed_in_aisle_left.true") or 0 for r in ok)
        distance = sum(_num(r, "distance_m") or 0 for r in ok)
        calls = int(sum(_num(r, "interventions.count") or 0 for r in ok))
        call_runs = sum(1 for r in ok if (_num(r, "interventions.count") or 0) > 0)
        g: dict[str, Any] = {
            "field": key[0], "tree": members[0]["tree"],
            "flags": members[0]["flags"] if several_flags else None,
            "world": (members[0].get("world") or "2d") if several_worlds else None,
            "overrides": {n: members[0].get(n) for n in override_names},
            "n": len(members), "failed": failed,
            "aisles_pct": 100.0 * completed / aisles if aisles else None,
            "contact_runs": contact_runs, "contacts": contacts, "left_runs": left,
            "rms_median": statistics.median(rms) if rms else None, "rms_max": max(rms) if rms else None,
            "go_home_max": max(errors) if errors else None, "episodes": int(episodes),
            "stops": int(episodes - no_stop),
            "cleared": int(episodes - never_cleared), "resumed": int(resumed),
            "distance_m": distance, "calls": calls, "call_runs": call_runs,
            "m_per_call": distance / calls if calls else None,
        }
        out.append(g)
    return out


def _label(g: dict[str, Any], short: bool = False) -> str:
    parts = [Path(g["tree"]).stem if short else g["tree"]]
    if g.get("world") is not None:
        parts.append(f"world {g['world']}")
    if g["flags"] is not None:
        parts.append(f"flags {g['flags'] or 'none'}")
    parts.extend(f"{n}={v}" for n, v in g["overrides"].items() if v not in (None, ""))
    return ", ".join(parts)


def table_rows(groups: list[dict[str, Any]]) -> list[tuple[str, ...]]:
    out = []
    for g in groups:
        ok = g["n"] - g["failed"]
        runs = f"{g['n']}" + (f" ({g['failed']} failed)" if g["failed"] else "")
        aisles = "-" if g["aisles_pct"] is None else f"{g['aisles_pct']:.0f}"
        contacts = f"{g['contact_runs']}/{ok} ({g['contacts']})" if ok else "-"
        left = f"{g['left_runs']}/{ok}" if ok else "-"
        rms = "-" if g["rms_median"] is None else f"{g['rms_median']:.1f} ({g['rms_max']:.1f})"
        home = "-" if not g["episodes"] else (
            f"{g['go_home_max']:.2f} ({g['stops']}/{g['episodes']})" if g["go_home_max"] is not None
            else f"- (0/{g['episodes']})")
        resumed = f"{g['resumed']}/{g['cleared']}" if g["cleared"] else "-"
        km = f"{g['distance_m'] / 1000:.2f}" if ok else "-"
        calls = f"{g['calls']} ({g['call_runs']}/{ok})" if ok else "-"
        per_call = "-" if g["m_per_call"] is None else f"{g['m_per_call']:.0f}"
        out.append((g["field"], _label(g), runs, aisles, contacts, left, rms, home, resumed, km, calls, per_call))
    return out


def markdown(groups: list[dict[str, Any]], title: str | None = None) -> str:
    lines = [f"# {title}", ""] if title else []
    lines.append("| " + " | ".join(HEADER) + " |")
    lines.append("|" + "|".join("---" for _ in HEADER) + "|")
    for r in table_rows(groups):
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in r) + " |")
    return "\n".join(lines) + "\n"


def text(groups: list[dict[str, Any]]) -> str:
    """The same table aligned for a terminal."""
    rows = [HEADER, *table_rows(groups)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(HEADER))]
    fmt = lambda r: "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip()  # noqa: E731
    return "\n".join([fmt(rows[0]), "  ".join("-" * w for w in widths), *(fmt(r) for r in rows[1:])])


def plot(groups: list[dict[str, Any]], rows: list[dict[str, Any]], override_names: list[str], path: Path) -> None:
    """Per-field bars, or a heatmap over the one override with several values (needs matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fields = list(dict.fromkeys(g["field"] for g in groups))
    varied = [n for n in override_names if len({str(r.get(n)) for r in rows}) > 1]
    if len(varied) == 1 and all(g["flags"] is None for g in groups):  # one cell per field, value and tree
        name = varied[0]
        values = list(dict.fromkeys(str(g["overrides"][name]) for g in groups))
        trees = list(dict.fromkeys(g["tree"] for g in groups))
        fig, axes = plt.subplots(1, len(trees), figsize=(2.5 + 1.2 * len(values) * len(trees), 1.8 + 0.5 * len(fields)),
                                 squeeze=False)
        for ax, tree in zip(axes[0], trees):
            grid = [[float("nan")] * len(values) for _ in fields]
            for g in groups:
                if g["tree"] == tree and g["aisles_pct"] is not None:
                    grid[fields.index(g["field"])][values.index(str(g["overrides"][name]))] = g["aisles_pct"]
            im = ax.imshow(grid, vmin=0, vmax=100, cmap="viridis", aspect="auto")
            ax.set_xticks(range(len(values)), values)
            ax.set_yticks(range(len(fields)), [Path(f).name for f in fields])
            ax.set_xlabel(name)
            ax.set_title(Path(tree).stem, fontsize=9)
            for i, line in enumerate(grid):
                for j, v in enumerate(line):
                    if v == v:
                        ax.text(j, i, f"{v:.0f}", ha="center", va="center", color="w" if v < 60 else "k", fontsize=8)
        fig.colorbar(im, ax=axes[0].tolist(), label="aisles %")
    else:
        metrics = (("aisles_pct", "aisles %"), ("contact_runs", "runs with contact"), ("rms_median", "cross-track RMS cm"))
        width = max(3.2, 0.5 * max(sum(g["field"] == f for g in groups) for f in fields) + 1.5)
        fig, axes = plt.subplots(len(metrics), len(fields), figsize=(width * len(fields) + 1, 8), squeeze=False)
        for j, fname in enumerate(fields):
            mine = [g for g in groups if g["field"] == fname]
            labels = [_label(g, short=True) for g in mine]
            for i, (key, title) in enumerate(metrics):
                ax = axes[i][j]
                ax.bar(range(len(mine)), [g[key] or 0 for g in mine], color=[f"C{k}" for k in range(len(mine))])
                ax.set_xticks(range(len(mine)), labels, rotation=30, ha="right", fontsize=7)
                if j == 0:
                    ax.set_ylabel(title)
                if i == 0:
                    ax.set_title(Path(fname).name, fontsize=9)
        fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
