"""StopSignals: the first SIGINT/SIGTERM raises, every later one is ignored while the cleanup runs."""

from __future__ import annotations

import signal
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import pytest

from rowpilot.app.commands.signals import StopSignals, Terminated

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock

# A stand-in for a command: a loop, then a slow cleanup (the stop, the close) that must run to the end.
SCRIPT = textwrap.dedent("""
    import sys, time
    from rowpilot.app.commands.signals import StopSignals, Terminated
    with StopSignals():
        try:
            print("ready", flush=True)
            while True:
                time.sleep(0.001)
        except (KeyboardInterrupt, Terminated) as exc:
            code = StopSignals.exit_code(exc)
        finally:
            for _ in range(100):   # 0.3 s of cleanup under a hail of signals
                time.sleep(0.003)
            print("cleaned up", flush=True)
    sys.exit(code)
""")


@pytest.mark.parametrize("first, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_repeated_signals_during_the_cleanup_are_ignored(first, code) -> None:
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline() == "ready\n"
        proc.send_signal(first)
        for i in range(40):
            time.sleep(0.005)
            if proc.poll() is not None:
                break
            proc.send_signal(signal.SIGINT if i % 2 else signal.SIGTERM)
        out, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == code
    assert out == "cleaned up\n" and err == ""


def test_with_no_signal_the_previous_handlers_come_back() -> None:
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    with StopSignals() as s:
        assert signal.getsignal(signal.SIGINT) != before[0]
    assert s.caught is None
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before


def test_exit_codes() -> None:
    assert StopSignals.exit_code(KeyboardInterrupt()) == 130
    assert StopSignals.exit_code(Terminated()) == 143


@pytest.mark.xfail(strict=False, reason="known, not yet understood: with the wall-clock set on two workers, CI saw "
                   "`rowpilot sim` go on after ten SIGINTs sent during its start-up (3 of 4 runs; never reproduced "
                   "alone in 20 tries at load 2, nor with the lost-signal redelivery); the hang is reported with the "
                   "process's stderr")
def test_ctrl_c_while_the_command_starts_up_is_exit_130_without_a_traceback() -> None:
    """SIGINTs from the moment the process starts: during the imports, the tree's loading, the run."""
    # The delays count from the moment the interpreter's own start-up (site, the editable install's
    # finder) is over and the rowpilot package is imported (its start-up SIGINT handler set, as the
    # `rowpilot` script has it): a SIGINT before that is Python's, not ours, and on a loaded machine
    # that start-up alone can take longer than the first delay.
    started = ("import runpy, sys; sys.argv = ['rowpilot', 'sim', '--duration', '3000']; import rowpilot; "
               "sys.stderr.write('up\\n'); sys.stderr.flush(); runpy.run_module('rowpilot', run_name='__main__')")
    for delay in (0.0, 0.2, 0.4, 0.6, 0.8):
        proc = subprocess.Popen([sys.executable, "-X", "faulthandler", "-c", started],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        try:
            assert proc.stderr is not None and proc.stderr.readline() == "up\n"
            time.sleep(delay)
            for _ in range(10):
                if proc.poll() is not None:
                    break
                proc.send_signal(signal.SIGINT)
                time.sleep(0.01)
            try:
                err = proc.communicate(timeout=20)[1]
            except subprocess.TimeoutExpired:
                proc.send_signal(signal.SIGABRT)  # -X faulthandler: every thread's stack, to find where it hangs
                try:
                    err = proc.communicate(timeout=10)[1]
                except subprocess.TimeoutExpired:
                    proc.kill()
                    err = proc.communicate()[1]
                report = Path(tempfile.gettempdir()) / "rowpilot-ctrl-c-hang.txt"  # an xfail's message is not shown
                report.write_text(f"after {delay} s: still running 20 s after the SIGINTs; its stderr:\n{err}")
                raise AssertionError(f"after {delay} s: still running 20 s after the SIGINTs (stacks in {report}); "
                                     f"its stderr:\n{err[-3000:]}") from None
        finally:
            if proc.poll() is None:
                proc.kill()
        assert "Traceback" not in err, f"after {delay} s: {err}"
        assert proc.returncode in (130, -signal.SIGINT), (delay, proc.returncode, err)  # -2: before Python's own handler


LOST = r'''
import sys, time
from rowpilot.app.commands.signals import StopSignals
class SlowToGo:
    def __del__(self):
        time.sleep(0.5)  # the SIGINT arrives here: Python prints "Exception ignored" and goes on
with StopSignals():
    try:
        gone = SlowToGo(); print("ready", flush=True); del gone
        time.sleep(60)
        sys.exit(0)
    except KeyboardInterrupt as exc:
        sys.exit(StopSignals.exit_code(exc))
'''


def test_a_first_ctrl_c_lost_in_a_destructor_is_delivered_again() -> None:
    """Repeats are ignored while the cleanup runs; a first signal whose exception Python dropped (raised
    inside a ``__del__``) must not leave a process no Ctrl-C can stop."""
    from rowpilot.app.commands.signals import LOST_AFTER_S

    proc = subprocess.Popen([sys.executable, "-c", LOST], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline() == "ready\n"
        time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        start = time.monotonic()
        err = proc.communicate(timeout=LOST_AFTER_S + 15)[1]
    finally:
        if proc.poll() is None:
            proc.kill()
    assert "Exception ignored" in err  # the first one was indeed lost
    assert proc.returncode == 130 and time.monotonic() - start >= LOST_AFTER_S - 0.5, (proc.returncode, err)


LOST_BEFORE = r'''
import signal, sys, time
from rowpilot.app.commands.signals import StopSignals, interrupt_before_the_run
signal.signal(signal.SIGINT, interrupt_before_the_run)  # as rowpilot.app.cli.main installs it
class SlowToGo:
    def __del__(self):
        time.sleep(0.5)  # the SIGINT arrives here, during the start-up: "Exception ignored", and it goes on
gone = SlowToGo(); print("ready", flush=True); del gone
try:
    with StopSignals():
        time.sleep(60)
        sys.exit(0)
except KeyboardInterrupt as exc:
    sys.exit(StopSignals.exit_code(exc))
'''


def test_a_ctrl_c_lost_before_the_run_stops_the_command_when_its_run_begins() -> None:
    """A Ctrl-C during the command's start-up (before its StopSignals block) whose KeyboardInterrupt Python dropped
    stops the command as soon as the block begins, not after its run."""
    proc = subprocess.Popen([sys.executable, "-c", LOST_BEFORE], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline() == "ready\n"
        time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        err = proc.communicate(timeout=30)[1]  # 60 s if the run went on
    finally:
        if proc.poll() is None:
            proc.kill()
    assert "Exception ignored" in err  # it was indeed lost
    assert proc.returncode == 130, (proc.returncode, err)


def test_the_command_remembers_a_ctrl_c_its_start_up_swallowed(monkeypatch: pytest.MonkeyPatch) -> None:
    import rowpilot
    from rowpilot.app.cli import main

    monkeypatch.setattr(rowpilot, "interrupted_while_starting", True)
    assert main(["validate", "trees/mission.yaml"]) == 130
    monkeypatch.setattr(rowpilot, "interrupted_while_starting", False)
    assert main(["validate", str(Path(__file__).resolve().parents[3] / "trees" / "mission.yaml")]) == 0
