"""The progress line: a bar on a terminal, a line every few seconds otherwise."""

from __future__ import annotations

import io

import pytest

from rowpilot.app.sweep.progress import Progress

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock


class Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_plain_lines_every_few_seconds_with_rate_and_time_left():
    out, clock = io.StringIO(), Clock()
    p = Progress(10, skipped=2, stream=out, tty=False, every=5.0, clock=clock)
    clock.t += 2
    p.update()
    assert out.getvalue() == ""
    clock.t += 4  # 6 s, 2 runs: 20 runs/min, 6 to go
    p.update(failed=1)
    assert out.getvalue() == "4/10 runs, 2 from before, 1 failed, 20.0 runs/min, 18s left\n"
    clock.t += 1
    p.update(5)
    assert out.getvalue().count("\n") == 1
    p.update()
    p.finish()
    assert out.getvalue().splitlines()[-1] == "10/10 runs, 2 from before, 1 failed, 68.6 runs/min, 7s elapsed"  # 8 runs in 7 s


def test_a_bar_redrawn_in_place_on_a_terminal():
    out, clock = io.StringIO(), Clock()
    p = Progress(4, stream=out, tty=True, width=8, clock=clock)
    clock.t += 30
    p.update()
    assert out.getvalue() == "\r\x1b[K[##......] 1/4 runs, 0 failed, 2.0 runs/min, 1m30s left"
    p.finish()
    assert out.getvalue().endswith("\n")


def test_a_line_comes_every_few_seconds_even_without_results():
    out, clock = io.StringIO(), Clock()
    p = Progress(3, stream=out, tty=False, every=5.0, clock=clock)
    for _ in range(12):  # the thread's ticks, one a second
        clock.t += 1
        p.tick()
    assert out.getvalue().splitlines() == ["0/3 runs, 0 failed, -- runs/min, 5s elapsed",
                                           "0/3 runs, 0 failed, -- runs/min, 10s elapsed"]


def test_as_a_context_its_thread_ticks_and_it_finishes():
    out = io.StringIO()
    import time

    with Progress(2, stream=out, tty=False, every=0.0) as p:
        time.sleep(1.5)
        p.update(2)
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("0/2 runs") and lines[-1].startswith("2/2 runs, 0 failed")
    assert not p._thread.is_alive()


def test_the_closing_line_is_not_printed_twice():
    out, clock = io.StringIO(), Clock()
    p = Progress(1, stream=out, tty=False, every=5.0, clock=clock)
    clock.t += 6
    p.update()
    p.finish()
    assert out.getvalue() == "1/1 runs, 0 failed, 10.0 runs/min, 6s elapsed\n"
