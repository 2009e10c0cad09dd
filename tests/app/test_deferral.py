"""app/deferral.py: a stop signal that lands in an atomic section is raised when the section ends."""

from __future__ import annotations

import os
import signal

import pytest

from rowpilot.app.commands.signals import StopSignals
from rowpilot.app.deferral import atomic


def test_a_sigint_inside_an_atomic_section_is_raised_after_it() -> None:
    done = []
    with pytest.raises(KeyboardInterrupt):
        with StopSignals():
            with atomic:
                os.kill(os.getpid(), signal.SIGINT)
                done.append("first write")
                done.append("second write")  # the pair is never split
            done.append("never")
    assert done == ["first write", "second write"]


def test_outside_a_section_the_signal_raises_at_once() -> None:
    done = []
    with pytest.raises(KeyboardInterrupt):
        with StopSignals():
            os.kill(os.getpid(), signal.SIGINT)
            done.append("never")
    assert done == []
