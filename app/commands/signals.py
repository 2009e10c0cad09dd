"""SIGINT and SIGTERM for the commands that run until stopped (``run``, ``sim``).

The first SIGINT raises KeyboardInterrupt (exit 130), the first SIGTERM
:class:`Terminated` (exit 143), in the main thread, where the command's
``finally`` blocks write the stop and close the files. Every signal after the
first is ignored for the rest of the process: an operator pressing Ctrl-C
again and again must not break into that cleanup with a second exception
(a traceback, a stop never written, a capture never flushed).
"""

from __future__ import annotations

import os
import signal
import threading
from types import FrameType, TracebackType

from rowpilot.app import deferral

SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: A first signal whose exception no command caught within this many seconds was lost (raised inside a
#: ``__del__`` or a callback, where Python prints "Exception ignored" and goes on): it is delivered again.
LOST_AFTER_S = 5.0


#: SIGINTs raised as KeyboardInterrupt by :func:`interrupt_before_the_run` (cli.main's handler while the command
#: starts). A command that reaches its StopSignals block after one lost it (raised inside a ``__del__`` or a
#: callback, where Python prints "Exception ignored" and goes on) stops there.
EARLY_SIGINTS: list[int] = []


def interrupt_before_the_run(signum: int, frame: FrameType | None) -> None:
    """Python's own SIGINT handler (KeyboardInterrupt), remembering that it ran: see :data:`EARLY_SIGINTS`."""
    EARLY_SIGINTS.append(signum)
    raise KeyboardInterrupt


class Terminated(Exception):
    """SIGTERM arrived."""


class StopSignals:
    """``with StopSignals() as s:`` -- the first SIGINT/SIGTERM raises, later ones are ignored.

    ``s.caught`` is the first signal's number, or None. On leaving the block
    with no signal caught the previous handlers come back; after one was
    caught, both signals stay ignored until the process exits.
    """

    #: The block now running (one at a time: a command's main thread), for :meth:`handled`.
    active: "StopSignals | None" = None

    def __init__(self) -> None:
        self.caught: int | None = None
        self.seen = False  # a command's ``except`` caught the exception (:meth:`handled`)
        self._again = False
        self._watch: threading.Timer | None = None
        self._previous: dict[int, object] = {}

    def __enter__(self) -> "StopSignals":
        if EARLY_SIGINTS:  # a Ctrl-C during the start-up was swallowed: the command must not run on
            EARLY_SIGINTS.clear()
            raise KeyboardInterrupt
        self._previous = {s: signal.signal(s, self._handle) for s in SIGNALS}
        StopSignals.active = self
        return self

    @classmethod
    def handled(cls) -> None:
        """Called where a command catches the stop: from here repeats are surely the cleanup's to ignore."""
        if cls.active is not None:
            cls.active.seen = True

    def _lost(self, signum: int) -> None:
        if not self.seen and self.caught is not None:
            self._again = True
            os.kill(os.getpid(), signum)

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.caught is not None and not self._again:
            return  # already stopping: let the cleanup finish
        self._again = False
        self.caught = signum
        if self._watch is None:
            # Ignoring every repeat is only safe once the first one's exception surely propagates: a
            # Ctrl-C swallowed as "Exception ignored" would leave a robot that no Ctrl-C can stop.
            self._watch = threading.Timer(LOST_AFTER_S, self._lost, args=(signum,))
            self._watch.daemon = True
            self._watch.start()

        def stop() -> None:
            if signum == signal.SIGINT:
                raise KeyboardInterrupt
            raise Terminated

        if not deferral.defer(stop):  # inside an atomic section it is raised at the section's end
            stop()

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        if self._watch is not None:
            self._watch.cancel()
        self.seen = True
        StopSignals.active = None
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
        StopSignals.handled()
        return 128 + (signal.SIGINT if isinstance(exc, KeyboardInterrupt) else signal.SIGTERM)
