"""``--live``: redraw the run in the terminal, in place, at about 10 frames a second.

A frame shows the key blackboard values (module, direction, readings, goals,
motor commands, flags), the tree with each node's status this tick (py_trees'
own display) and a top-down map of the field: plants ``#``, obstacles
``O``, home ``H``, the trail ``.``, the current scan (the LIDAR table as the
robot now sees it) ``+``, collisions ``X`` and the robot as an arrow.

Keys (when standard input is a terminal): ``1``-``6`` toggle the six flags,
space pauses, ``+``/``-`` double or halve the speed, ``q`` stops the run.
The run stays lockstep: the view only decides how many ticks to run
between frames.
"""

from __future__ import annotations

import math
import os
import re
import select
import shutil
import sys
import time
from typing import IO, TYPE_CHECKING, Any

import numpy as np
import py_trees

from rowpilot.behaviours import keys
from rowpilot.behaviours.values import FEELERS, FLAG_NAMES

if TYPE_CHECKING:
    from rowpilot.sim.session import Simulation

ARROWS = "→↗↑↖←↙↓↘"
_ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")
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
    """A character raster of the field, with the static parts drawn once."""

    def __init__(self, field, cols: int, rows: int) -> None:
        self.field = field
        xmin, ymin, xmax, ymax = field.bounds
        # A terminal cell is about twice as tall as it is wide.
        self.sx = max((xmax - xmin) / max(cols, 10), (ymax - ymin) / (2 * max(rows, 5)))
        self.sy = 2 * self.sx
        self.cols = max(int(math.ceil((xmax - xmin) / self.sx)), 1)
        self.rows = max(int(math.ceil((ymax - ymin) / self.sy)), 1)
        self.x0, self.y1 = xmin, ymax
        self.base = [[" "] * self.cols for _ in range(self.rows)]
        for x0, y0, x1, y1 in field.segments.tolist():
            n = max(int(math.hypot(x1 - x0, y1 - y0) / (self.sx / 2)), 1)
            for i in range(n + 1):
                self._put(self.base, x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n, "#")
        for i, (x, y, r) in enumerate(field.circles.tolist()):
            self._put(self.base, x, y, "#" if field.circle_kinds[i].startswith("plant") else "O")
        self._put(self.base, *field.home, "H")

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
            if cell is not None and grid[cell[0]][cell[1]] == " ":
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
        self._put(grid, x, y, ARROWS[int(round(h / (math.pi / 4))) % 8])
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
        for ch in pressed:
            if ch in "123456":
                self.sim.flags.toggle(FLAG_NAMES[int(ch) - 1])
            elif ch == " ":
                self.paused = not self.paused
            elif ch == "+":
                self.speed = min(self.speed * 2, 64.0) if self.speed > 0 else self.speed
            elif ch == "-":
                self.speed = max(self.speed / 2, 1 / 16) if self.speed > 0 else 1.0
            elif ch in "qQ":
                self.quit = True

    def frame(self, cols: int, rows: int) -> str:
        """One frame as text, for a terminal of ``cols`` x ``rows``."""
        sim = self.sim
        r = sim.runner
        w = sim.world
        x, y, h = w.pose
        g = r.get(keys.GOALS)
        mc = r.get(keys.MOTORS)
        readings = r.get(keys.READINGS) or (0,) * 9
        active = sim.flags.last
        speed = "max" if self.speed <= 0 else f"x{self.speed:g}"
        head = [
            f"rowpilot sim  {sim.field.name}  t {w.time:7.2f} s  {speed}{'  PAUSED' if self.paused else ''}"
            f"   keys: 1-6 flags, space pause, +/- speed, q quit",
            f"module {r.get(keys.MODULE)!s:8} direction {r.get(keys.DIRECTION):+d}  next turn {r.get(keys.NEXT_TURN):+d}  "
            f"rows picked {r.get(keys.ROWS_PICKED)}  picking {r.get(keys.PICKING_STATE)}  go_home {r.get(keys.GO_HOME_STATE)}",
            "readings " + "  ".join(f"{_SHORT[n]} {v}" for n, v in zip(FEELERS, readings)),
            (f"goals turning {g.turning:+.2f} forward {g.forward:.2f}" if g else "goals -")
            + (f"   motors L {mc.left} R {mc.right}" if mc else "")
            + f"   LIDAR {'STALE' if r.get(keys.LIDAR_STALE) else 'ok'}"
            + ("   TREE FAILED: motors stopped" if r.get(keys.TREE_FAILED) else ""),
            "flags " + "  ".join(f"[{i + 1}]{'*' if n in active else ' '}{n}" for i, n in enumerate(FLAG_NAMES)),
            f"pose ({x:6.2f}, {y:6.2f}) {math.degrees(h):6.1f} deg   clearance {w.clearance * 100:5.1f} cm   "
            f"collisions {len(w.collisions)}   aisles completed {len(sim.metrics.aisles_completed)}   "
            f"turns {sum(a.completed for a in sim.metrics.turns)}/{len(sim.metrics.turns)}",
            *(w.status for w in getattr(r, "watchers", ())),  # --watch: the last reload, or why not
            "",
        ]
        body_rows = max(rows - len(head) - 1, 5)
        tree = self._tree(body_rows)
        tree_w = min(max((len(t) for t in tree), default=0), 60)
        map_cols = max(cols - tree_w - 3, 20)
        if self._size != (map_cols, body_rows):
            self._map = FieldMap(sim.field, map_cols, body_rows)
            self._size = (map_cols, body_rows)
        assert self._map is not None
        field = self._map.render(sim.metrics.trail, w.pose, r.get(keys.LIDAR_TABLE), w.collisions)
        body = []
        for i in range(body_rows):
            left = tree[i][:tree_w] if i < len(tree) else ""
            right = field[i] if i < len(field) else ""
            body.append(f"{left:<{tree_w}} | {right}")
        return "\n".join(line[:cols] for line in head + body)

    def _tree(self, rows: int) -> list[str]:
        """The tree with this tick's statuses; only the nodes ticked this tick if the whole does not fit."""
        r = self.sim.runner
        snap = r.snapshot
        visited = snap.visited if snap else {}
        lines: list[str] = []
        for only_visited in (False, True):
            text = py_trees.display.unicode_tree(
                r.root, show_status=True, show_only_visited=only_visited,
                visited=visited, previously_visited=snap.previously_visited if snap else {},
            )
            lines = _ANSI.sub("", text).splitlines()  # py_trees colours statuses; the [✓] [✕] [*] marks stay
            if len(lines) <= rows:
                break
        return lines

    def draw(self) -> None:
        cols, rows = shutil.get_terminal_size((140, 50))
        text = self.frame(cols, rows)
        # home, draw each line clearing its tail, clear below
        self.out.write("\x1b[H" + text.replace("\n", "\x1b[K\n") + "\x1b[K\x1b[J")
        self.out.flush()
