"""Sections a stop signal must not split: the capture line and the trace line of one simulated tick.

A signal handler that would raise (``rowpilot.app.commands.signals``) asks
:func:`defer` first; inside an :data:`atomic` section the exception is raised
when the section ends instead, so both files always close on the same tick.
"""

from __future__ import annotations

from typing import Callable

_pending: list[Callable[[], None]] = []


class _Atomic:
    depth = 0

    def __enter__(self) -> None:
        _Atomic.depth += 1

    def __exit__(self, *exc: object) -> None:
        _Atomic.depth -= 1
        if not _Atomic.depth and _pending:
            _pending.pop()()


#: ``with atomic:`` -- a stop signal arriving inside is raised at the end of the block.
atomic = _Atomic()


def defer(raise_it: Callable[[], None]) -> bool:
    """From a signal handler: True if ``raise_it`` will run at the end of the current atomic section."""
    if _Atomic.depth:
        _pending[:] = [raise_it]
        return True
    return False
