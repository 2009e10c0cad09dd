"""Progress of a sweep: runs done of total, failures, rate and time left.

On a terminal one line redrawn in place (a bar), every second and at each
result; otherwise (a log, CI) a plain line every ``every`` seconds and one at
the end. Used as a context manager, a thread keeps the line coming while
long runs produce no result. Written by hand
because the line carries the sweep's own counts (failures, runs skipped by
``--resume``), which Dask's progress bar, counting tasks, does not know; the
wall clock is right here: this is about the people waiting, not the runs.
"""

from __future__ import annotations

import sys
import threading
import time
from typing import IO, Callable


def _duration(s: float) -> str:
    s = int(round(s))
    if s >= 3600:
        return f"{s // 3600}h{s % 3600 // 60:02d}m"
    if s >= 60:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s}s"


class Progress:
    def __init__(self, total: int, skipped: int = 0, stream: IO[str] | None = None, tty: bool | None = None,
                 every: float = 5.0, width: int = 24, clock: Callable[[], float] = time.monotonic) -> None:
        self.total = total
        self.skipped = skipped
        self.done = 0  # run in this invocation
        self.failed = 0
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty() if tty is None else tty
        self.every = every
        self.width = width
        self.clock = clock
        self.start = clock()
        self._last = self.start
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._printed = ""

    @property
    def todo(self) -> int:
        return self.total - self.skipped

    def line(self) -> str:
        elapsed = self.clock() - self.start
        finished = self.skipped + self.done
        rate = self.done / elapsed if elapsed > 0 and self.done else 0.0
        left = (self.todo - self.done) / rate if rate else None
        parts = [f"{finished}/{self.total} runs"]
        if self.skipped:
            parts.append(f"{self.skipped} from before")
        parts.append(f"{self.failed} failed")
        parts.append(f"{rate * 60:.1f} runs/min" if rate else "-- runs/min")
        parts.append(f"{_duration(left)} left" if left is not None and self.done < self.todo else
                     f"{_duration(elapsed)} elapsed")
        text = ", ".join(parts)
        if self.tty:
            filled = int(self.width * finished / self.total) if self.total else self.width
            text = f"[{'#' * filled}{'.' * (self.width - filled)}] {text}"
        return text

    def update(self, done: int = 1, failed: int = 0) -> None:
        """Count finished runs and show them (at once on a terminal, when a line is due otherwise)."""
        with self._lock:
            self.done += done
            self.failed += failed
            self._show(force=self.tty)

    def tick(self) -> None:
        """Called every second or so while runs go on: the bar's clock moves, a plain line comes when due."""
        with self._lock:
            self._show(force=False)

    def _show(self, force: bool) -> None:
        now = self.clock()
        if self.tty:
            if force or now - self._last >= 1.0:
                self._last = now
                self.stream.write("\r\x1b[K" + self.line())
                self.stream.flush()
        elif now - self._last >= self.every:
            self._last = now
            self._print(self.line())

    def _print(self, line: str) -> None:
        if line != self._printed:  # the closing line may say what the last one said
            self._printed = line
            print(line, file=self.stream, flush=True)

    def __enter__(self) -> "Progress":
        """Start a thread that calls :meth:`tick` every second (runs can take minutes between results)."""
        def loop() -> None:
            while not self._stop.wait(1.0):
                self.tick()

        self._thread = threading.Thread(target=loop, name="sweep-progress", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        self.finish()

    def finish(self) -> None:
        if self.tty:
            self.stream.write("\r\x1b[K" + self.line() + "\n")
            self.stream.flush()
        else:
            with self._lock:
                self._print(self.line())
