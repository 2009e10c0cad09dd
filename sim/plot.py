"""``--plot PNG``: the field, the trajectory by module, collisions and headland turns (matplotlib).

matplotlib is the optional extra ``rowpilot[plot]``; :func:`require` says so
clearly when it is missing.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from rowpilot.app.sessions.sim import Simulation

MODULE_COLOURS = {"Picking": "tab:blue", "GoHome": "tab:orange", "Idle": "0.55", "Demo": "tab:purple"}


class PlotUnavailable(Exception):
    pass


def require() -> None:
    """Raise PlotUnavailable with the install hint if matplotlib cannot be imported."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise PlotUnavailable(
            "--plot needs matplotlib, the optional extra 'plot': pip install 'rowpilot[plot]'"
        ) from None


def plot(sim: "Simulation", result: dict[str, Any], path: str | Path, title: str = "", focus_home: bool = False) -> None:
    """Draw the run into a PNG at ``path``: the whole field, and a close-up of where it went wrong.

    ``focus_home``: the close-up is home, when the run stopped there (a go-home episode), unless it collided.
    """
    require()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    field = sim.field
    m = sim.metrics
    fig = plt.figure(figsize=(16, 11.5), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=[1.25, 1], height_ratios=[2.6, 1])
    ax, zoom = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    series = fig.add_subplot(grid[1, :])
    for a in (ax, zoom):
        _draw_field(a, field)
        _draw_trail(a, m.trail, m.trail_modules)
        _draw_events(a, result, m)
    xmin, ymin, xmax, ymax = field.bounds
    if m.trail:  # the whole trail, if it left the field
        xmin, xmax = min(xmin, min(p[0] for p in m.trail)), max(xmax, max(p[0] for p in m.trail))
        ymin, ymax = min(ymin, min(p[1] for p in m.trail)), max(ymax, max(p[1] for p in m.trail))
    ax.set_xlim(xmin - 0.3, xmax + 0.3)
    ax.set_ylim(ymin - 0.3, ymax + 0.3)
    ax.set_title("the whole run")
    # The close-up: the first collision, else the first headland turn, else the end of the run.
    focus, what = _focus(result, m)
    arrived = [e for e in result.get("go_home_episodes") or [] if e["arrived_s"] is not None]
    if focus_home and arrived and not result["collision_list"]:
        e = arrived[0]
        focus = sim.field.home
        what = (f"home: {e['flag']} at {e['start_s']:.0f} s, stopped {e['stop_error_m'] * 100:.0f} cm from it "
                f"at {e['arrived_s']:.0f} s")
    zx, zy = focus
    zoom.set_xlim(zx - 1.6, zx + 1.6)
    zoom.set_ylim(zy - 1.3, zy + 1.3)
    zoom.set_title(f"close-up: {what}")
    _draw_footprints(zoom, sim, result, focus)
    _draw_series(series, sim, arrived[0]["arrived_s"] if focus_home and arrived and not result["collision_list"]
                 else _focus_time(result, m))
    handles = [plt.Line2D([], [], color=c, lw=2, label=n) for n, c in MODULE_COLOURS.items() if n in m.module_ticks]
    handles += [
        plt.Line2D([], [], color="tab:green", lw=2, label="plant line / plant"),
        plt.Line2D([], [], marker="x", color="red", ls="", ms=10, mew=2, label="collision"),
        plt.Line2D([], [], marker="^", color="k", ls="", label="headland turn begins"),
        plt.Line2D([], [], marker="o", color="tab:green", ls="", label="turn completed"),
        plt.Line2D([], [], marker="o", color="tab:red", ls="", label="turn failed"),
        plt.Line2D([], [], marker="*", color="k", ls="", ms=12, label="home"),
        plt.Line2D([], [], marker="P", color="tab:purple", ls="", ms=10, label="call for help"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=5, fontsize=8, frameon=False)
    for a in (ax, zoom):
        a.set_aspect("equal")
        a.set_xlabel("x (m), along the beds")
        a.set_ylabel("y (m)")
        a.grid(True, alpha=0.25)
    fig.suptitle(title or _title(result), fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _title(r: dict[str, Any]) -> str:
    xt = r["cross_track_interior_cm"]
    return (f"{r['field']}: {r['sim_time']:.0f} s, aisles completed {r['aisles_completed']} of {r['aisles']}, "
            f"headland turns {r['headland_turns_completed']}/{r['headland_turns_attempted']}, collisions {r['collisions']}, "
            f"cross-track (aisle interior) RMS {xt['rms']} cm")


def _draw_field(ax, field) -> None:
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Circle, Polygon

    shapes = field.primitives()  # the same shapes the LIDAR and the collision model see
    for bed in shapes.beds:
        ax.add_patch(Polygon(bed.outline, closed=True, color="tab:green", alpha=0.07, lw=0))
    plant = [k.startswith("plant") for k in field.segment_kinds]
    segs = field.segments.reshape(-1, 2, 2)
    ax.add_collection(LineCollection(segs[plant], colors="tab:green", linewidths=2, capstyle="butt"))
    other = [not p for p in plant]
    if any(other):
        ax.add_collection(LineCollection(segs[other], colors="0.3", linewidths=2.5, capstyle="butt"))
    for i, (x, y, r) in enumerate(field.circles.tolist()):
        plant = field.circle_kinds[i].startswith("plant")
        ax.add_patch(Circle((x, y), r, color="tab:green" if plant else "0.3", alpha=0.5 if plant else 0.8, lw=0))
    for a, line in zip(field.aisles, shapes.centre_lines):
        ax.plot(line[:, 0], line[:, 1], color="0.6", lw=0.6, ls=":")
        x0, y0 = field.from_field(-0.1, a.y)
        ax.text(x0, y0, f"aisle {a.index}", ha="right", va="center", fontsize=7, color="0.4", clip_on=True)
    ax.plot(*field.home, marker="*", color="k", ms=12, ls="")
    ax.plot(field.start[0], field.start[1], marker="s", color="tab:green", ms=6, ls="")


def _draw_trail(ax, trail, modules) -> None:
    if not trail:
        return
    # one polyline per run of the same module
    start = 0
    for i in range(1, len(trail) + 1):
        if i == len(trail) or modules[i] != modules[start]:
            seg = trail[max(start - 1, 0):i]
            ax.plot([p[0] for p in seg], [p[1] for p in seg], color=MODULE_COLOURS.get(modules[start], "k"), lw=1.4)
            start = i


def _draw_events(ax, r, m) -> None:
    for i, c in enumerate(r.get("interventions") or []):
        ax.plot(c["x"], c["y"], marker="P", color="tab:purple", ms=12, ls="")
        if i < 5:
            ax.annotate(f"help {c['t']:.0f} s: {c['reason']}", (c["x"], c["y"]), textcoords="offset points",
                        xytext=(8, -12 - 11 * i), fontsize=8, color="tab:purple", annotation_clip=True, clip_on=True)
    for i, c in enumerate(r["collision_list"]):
        ax.plot(c["x"], c["y"], marker="x", color="red", ms=11, mew=2.5, ls="")
        if i < 5:
            ax.annotate(f"{c['t']:.1f} s", (c["x"], c["y"]), textcoords="offset points", xytext=(8, 8 + 11 * i),
                        fontsize=8, color="red", annotation_clip=True, clip_on=True)
    for a in m.turns:
        ax.plot(a.x, a.y, marker="^", color="k", ms=6, ls="")
        if a.end_at is not None:
            ax.plot(*a.end_at, marker="o", color="tab:green" if a.completed else "tab:red", ms=6, ls="")
    if r["left_field"]:
        lf = r["left_field"]
        ax.plot(lf["x"], lf["y"], marker="D", color="tab:red", ms=6, ls="")
        ax.annotate(f"left the field {lf['t']:.0f} s", (lf["x"], lf["y"]), textcoords="offset points", xytext=(6, -12),
                    fontsize=8, color="tab:red", annotation_clip=True, clip_on=True)


def _focus(r: dict[str, Any], m) -> tuple[tuple[float, float], str]:
    if r["collision_list"]:
        c = r["collision_list"][0]
        return (c["x"], c["y"]), f"first collision, {c['t']:.1f} s, {c['what']}"
    if r.get("interventions"):
        c = r["interventions"][0]
        return (c["x"], c["y"]), f"first call for help, {c['t']:.0f} s: {c['reason']}"
    if m.turns:
        a = m.turns[0]
        return (a.x, a.y), f"first headland turn, {a.start:.1f} s: {a.outcome}"
    x, y = m.trail[-1][:2] if m.trail else (0.0, 0.0)
    return (x, y), "the end of the run"


def _focus_time(r: dict[str, Any], m) -> float:
    if r["collision_list"]:
        return r["collision_list"][0]["t"]
    if r.get("interventions"):
        return r["interventions"][0]["t"]
    if m.turns:
        return m.turns[0].start + 3.0
    return r["sim_time"]


def _draw_series(ax, sim, t_focus: float) -> None:
    """Side-front readings, turning goal, direction and heading over the 8 s before the focus."""
    rows = [row for row in sim.timeline if t_focus - 8.0 <= row[0] <= t_focus + 1.0]
    if not rows:
        return
    t = [row[0] for row in rows]
    ax.plot(t, [row[1] for row in rows], color="tab:green", lw=1.2, label="leftSideFront reading (mm)")
    ax.plot(t, [row[2] for row in rows], color="tab:olive", lw=1.2, ls="--", label="rightSideFront reading (mm)")
    ax.axhline(2000, color="0.5", lw=0.8, ls=":")
    ax.text(t[0], 2030, "in-row threshold 2000 mm", fontsize=7, color="0.4", va="bottom", clip_on=True)
    ax.set_ylabel("reading (mm)")
    ax.set_ylim(0, 3300)
    ax.set_xlabel("simulation time (s)")
    right = ax.twinx()
    right.plot(t, [row[3] for row in rows], color="tab:purple", lw=1.2, label="turning goal (+ = left)")
    right.step(t, [row[4] for row in rows], color="k", lw=1.0, where="post", label="direction (-1 left, +1 right)")
    right.plot(t, [math.degrees(math.remainder(row[6], math.tau)) / 45.0 for row in rows], color="tab:red", lw=1.0,
               alpha=0.8, label="heading (deg / 45)")
    right.set_ylim(-1.6, 1.6)
    right.set_ylabel("goal, direction, heading/45")
    picked = [(row[0], row[5]) for i, row in enumerate(rows) if i and row[5] != rows[i - 1][5]]
    for tt, n in picked:
        ax.axvline(tt, color="tab:blue", lw=0.8, alpha=0.6)
        ax.text(tt, 3150, f"rows picked {n}", fontsize=7, color="tab:blue", rotation=90, va="top", ha="right", clip_on=True)
    ax.axvline(t_focus, color="red", lw=1.2)
    lines = ax.get_legend_handles_labels()
    more = right.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], loc="lower left", fontsize=7, ncol=5, framealpha=0.9)
    ax.set_title("what the tree saw and did before it (red line)", fontsize=10)
    ax.grid(True, alpha=0.25)


def _draw_footprints(ax, sim, r, focus) -> None:
    """The footprint every 0.5 s near the focus, and where it first collided."""
    from matplotlib.patches import Polygon

    robot = sim.field.robot
    hx, hy = robot.length / 2, robot.width / 2

    def outline(x, y, h, **kw):
        c, s = math.cos(h), math.sin(h)
        pts = [(x + c * px - s * py, y + s * px + c * py) for px, py in ((hx, hy), (hx, -hy), (-hx, -hy), (-hx, hy))]
        ax.add_patch(Polygon(pts, closed=True, fill=False, **kw))
        ax.plot([x, x + c * hx], [y, y + s * hx], lw=kw.get("lw", 1), color=kw.get("ec", "k"))

    trail = sim.metrics.trail
    every = max(int(round(0.5 * sim.rate)), 1)
    fx, fy = focus
    for i in range(0, len(trail), every):
        x, y, h = trail[i]
        if abs(x - fx) < 1.6 and abs(y - fy) < 1.3:
            outline(x, y, h, ec="0.45", lw=0.6, alpha=0.6)
    for c in r["collision_list"][:1]:
        outline(c["x"], c["y"], math.radians(c["heading_deg"]), ec="red", lw=1.8)
