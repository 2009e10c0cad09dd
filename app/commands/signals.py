"""SIGINT and SIGTERM for the commands that run until stopped (``run``, ``sim``).

The first SIGINT raises KeyboardInterrupt (exit 130), the first SIGTERM
:class:`Terminated` (exit 143), in the main thread, where the command's
``finally`` blocks write the stop and close the files. Every signal after the
first is ignored for the rest of the process: an operator pressing Ctrl-C
again and again must not break into that cleanup with a second exception
(a traceback, a stop never written, a capture never flushed).
"""

from __future__ import annotations

import signal
from types import FrameType, TracebackType

from rowpilot.app import deferral

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Terminated(Exception):
    """SIGTERM arrived."""


class StopSignals:
    """``with StopSignals() as s:`` -- the first SIGINT/SIGTERM raises, later ones are ignored.

    ``s.caught`` is the first signal's number, or None. On leaving the block
    with no signal caught the previous handlers come back; after one was
    caught, both signals stay ignored until the process exits.
    """

    def __init__(self) -> None:
        self.caught: int | None = None
        self._previous: dict[int, object] = {}

    def __enter__(self) -> "StopSignals":
        self._previous = {s: signal.signal(s, self._handle) for s in SIGNALS}
        return self

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.caught is not None:
            return  # already stopping: let the cleanup finish
        self.caught = signum

        def stop() -> None:
            if signum == signal.SIGINT:
                raise KeyboardInterrupt
            raise Terminated

        if not deferral.defer(stop):  # inside an atomic section it is raised at the section's end
            stop()

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        if self.caught is None:
            for s, handler in self._previous.items():
                signal.signal(s, handler)  # type: ignore[arg-type]
        else:
            # Ignored by the kernel from here to the exit: Python's finalization puts SIG_DFL back
            # for signals with a Python handler, and a SIGINT then would kill the process (-2, not 130).
            for s in SIGNALS:
                signal.signal(s, signal.SIG_IGN)

    @staticmethod
    def exit_code(exc: BaseException) -> int:
        """130 for KeyboardInterrupt, 143 for Terminated (128 + the signal's number)."""
        return 128 + (signal.SIGINT if isinstance(exc, KeyboardInterrupt) else signal.SIGTERM)
