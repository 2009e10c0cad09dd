"""``--live``: redraw the run in the terminal, in place, at about 10 frames a second.

A frame shows the key blackboard values (module, direction, readings, goals,
motor commands, flags), the tree with each node's status this tick (py_trees'
own display, in a panel of fixed width) and a top-down map of the field:
beds ``░``, plants ``#``, obstacles ``O``, home ``H``, the trail ``.``, the current scan (the LIDAR table as the
robot now sees it) ``+``, collisions ``X`` and the robot as an arrow (at the map's edge when it is off it).

Keys (when standard input is a terminal) are ``rowpilot run --live``'s
(``rowpilot.app.live.view``): a flag's letter or number toggles it, space holds the
motors, ``q`` stops the run; and ``p`` pauses, ``+``/``-`` double or halve the
speed. The run stays lockstep: the view only decides how many ticks to run
between frames.
"""

from __future__ import annotations

import math
import os
import select
import shutil
import sys
import time
from typing import IO, TYPE_CHECKING, Any

import numpy as np

from rowpilot.app.live import view as liveview
from rowpilot.core import keys
from rowpilot.core.values import FEELERS

if TYPE_CHECKING:
    from rowpilot.app.sessions.sim import Simulation

ARROWS = "→↗↑↖←↙↓↘"
_SHORT = {"leftSideBack": "LSB", "leftSide": "LS", "leftSideFront": "LSF", "frontLeft": "FL", "front": "F",
          "frontRight": "FR", "rightSideFront": "RSF", "rightSide": "RS", "rightSideBack": "RSB"}


class _Keys:
    """Non-blocking single-key input from a terminal (a no-op otherwise)."""

    def __init__(self, stream: IO[str]) -> None:
        self.fd = None
        self.saved = None
        try:
            if stream.isatty():
                import termios
                import tty

                self.fd = stream.fileno()
                self.saved = termios.tcgetattr(self.fd)
                tty.setcbreak(self.fd)
        except (OSError, ValueError, ImportError):
            self.fd = None

    def read(self) -> str:
        if self.fd is None:
            return ""
        out = ""
        while select.select([self.fd], [], [], 0)[0]:
            ch = os.read(self.fd, 32)
            if not ch:
                break
            out += ch.decode("utf-8", "replace")
        return out

    def close(self) -> None:
        if self.fd is not None and self.saved is not None:
            import termios

            termios.tcsetattr(self.fd, termios.TCSADRAIN, self.saved)


class FieldMap:
    """A character raster of the field, with the static parts drawn once.

    A terminal cell is about twice as tall as it is wide, which sets the scale; on a small terminal
    the rows are coarser than a bed. Where a row cannot hold a bed's two plant lines apart, the
    plants are not drawn (they would fill every row): each row is shaded ``░`` when beds cover most
    of it and left blank for an aisle, so beds and aisles stay apart at 80 x 24.
    """

    def __init__(self, field, cols: int, rows: int) -> None:
        self.field = field
        xmin, ymin, xmax, ymax = field.bounds
        self.sx = max((xmax - xmin) / max(cols, 10), (ymax - ymin) / (2 * max(rows, 5)))
        self.sy = 2 * self.sx
        if (ymax - ymin) / self.sy < rows * 0.8 and field.bed_count:
            self.sy = (ymax - ymin) / rows  # rows to spare: spend them on telling beds from aisles
        self.cols = max(int(math.ceil((xmax - xmin) / self.sx)), 1)
        self.rows = max(int(math.ceil((ymax - ymin) / self.sy)), 1)
        self.x0, self.y1 = xmin, ymax
        self.base = [[" "] * self.cols for _ in range(self.rows)]
        self._shade_beds(field)
        coarse = field.bed_count > 0 and self.sy > field.bed_width / 2
        if not coarse:
            for x0, y0, x1, y1 in field.segments.tolist():
                n = max(int(math.hypot(x1 - x0, y1 - y0) / (self.sx / 2)), 1)
                for i in range(n + 1):
                    self._put(self.base, x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n, "#")
        for i, (x, y, r) in enumerate(field.circles.tolist()):
            plant = field.circle_kinds[i].startswith("plant")
            if not (plant and coarse):
                self._put(self.base, x, y, "#" if plant else "O")
        self._put(self.base, *field.home, "H")

    def _shade_beds(self, field) -> None:
        """Beds ``░`` where they cover at least half a cell's height, so beds and aisles differ."""
        if not field.bend.straight or field.bed_ends:  # curved beds or ragged ends: cell by cell
            for r in range(self.rows):
                cy = self.y1 - (r + 0.5) * self.sy
                for c in range(self.cols):
                    if field.bed_at(self.x0 + (c + 0.5) * self.sx, cy) is not None:
                        self.base[r][c] = "░"
            return
        beds = [(field.aisle_width / 2 - k * field.pitch, field.aisle_width / 2 - k * field.pitch + field.bed_width)
                for k in range(field.bed_count)]
        for r in range(self.rows):
            top = self.y1 - r * self.sy
            bottom = top - self.sy
            covered = sum(max(0.0, min(top, b1) - max(bottom, b0)) for b0, b1 in beds)
            if covered < self.sy / 2:
                continue
            for c in range(self.cols):
                if 0.0 <= self.x0 + (c + 0.5) * self.sx <= field.bed_length:
                    self.base[r][c] = "░"

    def _edge_cell(self, x: float, y: float) -> tuple[int, int]:
        """The cell of (x, y), or the nearest one on the map's edge when it is off the map."""
        c = min(max(int((x - self.x0) / self.sx), 0), self.cols - 1)
        r = min(max(int((self.y1 - y) / self.sy), 0), self.rows - 1)
        return r, c

    def _cell(self, x: float, y: float) -> tuple[int, int] | None:
        c = int((x - self.x0) / self.sx)
        r = int((self.y1 - y) / self.sy)
        if 0 <= r < self.rows and 0 <= c < self.cols:
            return r, c
        return None

    def _put(self, grid, x: float, y: float, ch: str) -> None:
        cell = self._cell(x, y)
        if cell is not None:
            grid[cell[0]][cell[1]] = ch

    def render(self, trail, pose, table, collisions) -> list[str]:
        grid = [row[:] for row in self.base]
        step = max(len(trail) // 2000, 1)
        for x, y, _ in trail[::step]:
            cell = self._cell(x, y)
            if cell is not None and grid[cell[0]][cell[1]] in " ░":
                grid[cell[0]][cell[1]] = "."
        x, y, h = pose
        if table is not None:
            d = np.asarray(table, dtype=float) / 1000.0
            hit = (d > 0) & (d < 2.999)
            a = h + np.radians(np.arange(360))[hit]
            for px, py in zip((x + d[hit] * np.cos(a)).tolist(), (y + d[hit] * np.sin(a)).tolist()):
                self._put(grid, px, py, "+")
        for c in collisions:
            self._put(grid, c.x, c.y, "X")
        r, c = self._edge_cell(x, y)  # a robot off the map is drawn at its edge
        grid[r][c] = ARROWS[int(round(h / (math.pi / 4))) % 8]
        return ["".join(row) for row in grid]


class LiveView:
    def __init__(self, sim: "Simulation", out: IO[str] = sys.stdout, speed: float = 1.0, fps: float = 10.0,
                 keys_in: IO[str] = sys.stdin) -> None:
        self.sim = sim
        self.out = out
        self.speed = speed
        self.frame_time = 1.0 / fps
        self.keys_in = keys_in
        self.paused = False
        self.quit = False
        self._map: FieldMap | None = None
        self._size: tuple[int, int] | None = None

    def run(self, duration: float) -> dict[str, Any]:
        sim = self.sim
        total = int(round(duration * sim.rate))
        done = 0
        keyboard = _Keys(self.keys_in)
        self.out.write("\x1b[?25l\x1b[2J")  # hide the cursor, clear once
        wall_start = time.perf_counter()
        sim_clock = 0.0  # simulation seconds the view has let run
        last = wall_start
        try:
            while done < total and not self.quit:
                now = time.perf_counter()
                if not self.paused:
                    sim_clock += (now - last) * self.speed if self.speed > 0 else math.inf
                last = now
                frame_end = now + self.frame_time
                while done < total and sim.world.time < sim_clock and time.perf_counter() < frame_end:
                    sim.step()
                    done += 1
                self._keys(keyboard.read())
                self.draw()
                pause = frame_end - time.perf_counter()
                if pause > 0:
                    time.sleep(pause)
            self.draw()
        finally:
            keyboard.close()
            self.out.write("\x1b[?25h\n")
            self.out.flush()
        sim.wall += time.perf_counter() - wall_start
        return sim.result()

    def _keys(self, pressed: str) -> None:
        sim = self.sim

        def other(ch: str) -> None:
            if ch in "pP":
                self.paused = not self.paused
            elif ch == "+":
                self.speed = min(self.speed * 2, 64.0) if self.speed > 0 else self.speed
            elif ch == "-":
                self.speed = max(self.speed / 2, 1 / 16) if self.speed > 0 else 1.0

        if liveview.handle_keys(pressed, sim.flags.toggle, lambda: sim.hold(not sim.motors.held), other,
                                resolve=sim.resolve_help):
            self.quit = True

    def frame(self, cols: int, rows: int) -> str:
        """One frame as text, for a terminal of ``cols`` x ``rows`` (80 x 24 fits)."""
        sim = self.sim
        r = sim.runner
        w = sim.world
        x, y, h = w.pose
        readings = r.get(keys.READINGS) or (0,) * 9
        speed = "max" if self.speed <= 0 else f"x{self.speed:g}"
        title = f"rowpilot sim  {sim.field.name}  t {w.time:7.2f} s  {speed}{'  PAUSED' if self.paused else ''}"
        where = [f"pose {x:.2f}, {y:.2f} m {math.degrees(h):.0f} deg", f"clearance {w.clearance * 100:.1f} cm",
                 f"collisions {len(w.collisions)}", f"aisles {len(sim.metrics.aisles_completed)}",
                 f"turns {sum(a.completed for a in sim.metrics.turns)}/{len(sim.metrics.turns)}"]
        feelers = " ".join(f"{_SHORT[n]} {v}" for n, v in zip(FEELERS, readings))
        keys_line = liveview.help_line(", p pauses, +/- speed", cols)
        head = [
            title + ("   " + keys_line if cols >= len(title) + 3 + len(keys_line) else ""),
            *liveview.header(r.get, sim.flags.last, sim.motors.held, cols, liveview.state_keys(r.loaded)),
            *liveview._wrap([*where, *([feelers] if cols >= 110 else [])], cols),  # the feelers: the original's view
            *([] if cols >= len(title) + 3 + len(keys_line) else [keys_line]),
            *(wt.status for wt in getattr(r, "watchers", ())),  # --watch: the last reload, or why not
        ]
        head = [line[:cols] for line in head]
        body_rows = max(rows - len(head) - 1, 5)
        tree_w = liveview.tree_width(cols)
        tree = liveview.tree_panel(r.root, r.snapshot, tree_w, body_rows)
        map_cols = max(cols - tree_w - 3, 20)
        if self._size != (map_cols, body_rows):
            self._map = FieldMap(sim.field, map_cols, body_rows)
            self._size = (map_cols, body_rows)
        assert self._map is not None
        field = self._map.render(sim.metrics.trail, w.pose, r.get(keys.LIDAR_TABLE), w.collisions)
        body = [f"{tree[i]} | {field[i] if i < len(field) else ''}" for i in range(body_rows)]
        return "\n".join(line[:cols] for line in head + body)

    def draw(self) -> None:
        cols, rows = shutil.get_terminal_size((140, 50))
        text = self.frame(cols, rows)
        # home, draw each line clearing its tail, clear below
        self.out.write("\x1b[H" + text.replace("\n", "\x1b[K\n") + "\x1b[K\x1b[J")
        self.out.flush()
