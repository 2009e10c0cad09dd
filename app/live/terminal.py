"""The live view of ``rowpilot run --live``: the tree redrawn a few times a second, and flag keys.

Keys (single presses, no Enter) are ``sim --live``'s (``rowpilot.app.live.view``):
a flag's letter or number toggles it, space holds or releases the motors (an
operator stop), ``q`` ends the run (motors stop). The frame is the same
header and fixed-width tree panel, with the run's status line below.
With a terminal on stdin it switches to cbreak mode and restores it on close.
"""

from __future__ import annotations

import os
import select
import sys
import termios
import time
import tty
from typing import IO

from rowpilot.app.live import view as liveview

CLEAR = "\x1b[H\x1b[2J"


def help_line() -> str:
    return liveview.help_line()


class LiveView:
    def __init__(self, out: IO[str] = sys.stdout, inp: IO[str] = sys.stdin, refresh_hz: float = 5.0) -> None:
        self.out = out
        self.inp = inp
        self.min_interval = 1.0 / refresh_hz
        self._last = float("-inf")
        self._saved: list | None = None
        self._fd: int | None = None

    def start(self) -> None:
        try:
            fd = self.inp.fileno()
        except (AttributeError, OSError, ValueError):
            return
        if os.isatty(fd):
            self._fd = fd
            self._saved = termios.tcgetattr(fd)
            tty.setcbreak(fd)

    def keys(self) -> str:
        """Keys pressed since the last call (never blocks)."""
        if self._fd is None:
            return ""
        out = []
        while select.select([self._fd], [], [], 0)[0]:
            ch = os.read(self._fd, 32)
            if not ch:
                break
            out.append(ch.decode("utf-8", "replace"))
        return "".join(out)

    def due(self) -> bool:
        return time.monotonic() - self._last >= self.min_interval

    def show(self, text: str) -> None:
        self._last = time.monotonic()
        self.out.write(CLEAR + text + "\n" + help_line() + "\n")
        self.out.flush()

    def close(self) -> None:
        if self._fd is not None and self._saved is not None:
            termios.tcsetattr(self._fd, termios.TCSADRAIN, self._saved)
        self._fd = None
