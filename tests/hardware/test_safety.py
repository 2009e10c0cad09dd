"""Motor holds and the tick schedule."""

from __future__ import annotations

from rowpilot.core.io import RecordingSink
from rowpilot.hardware.safety import SafeSink, TickSchedule


def test_a_hold_writes_the_stop_at_once_and_swallows_commands_until_released():
    sink = RecordingSink()
    safe = SafeSink(sink)
    safe.command(70, 70)
    safe.hold("LIDAR port")
    assert sink.stops == 1
    safe.command(60, 60)
    safe.hold("motor port")  # a second hold writes nothing more
    assert sink.writes == [(70, 70)] and sink.stops == 1
    safe.release("LIDAR port")
    assert sink.writes == [(70, 70)]  # still held by the motor port
    safe.release("motor port")
    assert sink.writes == [(70, 70), (60, 60)]  # the tree's latest command


def test_release_after_the_tree_itself_stopped_writes_nothing():
    sink = RecordingSink()
    safe = SafeSink(sink)
    safe.hold("flags")
    safe.stop()
    safe.release("flags")
    assert sink.writes == [] and sink.stops == 2


def test_health_callbacks_hold_and_release():
    sink = RecordingSink()
    safe = SafeSink(sink)
    callback = safe.health_callback("x")
    callback(False)
    assert safe.holds == {"x"}
    callback(True)
    assert safe.holds == set()


class FakeTime:
    def __init__(self) -> None:
        self.t = 100.0

    def clock(self) -> float:
        return self.t

    def sleep(self, s: float) -> None:
        self.t += s


def test_ticks_keep_their_slots_and_late_ticks_are_flagged():
    ft = FakeTime()
    s = TickSchedule(20, clock=ft.clock, sleep=ft.sleep)
    starts, lates = [], []
    work = [0.01, 0.01, 0.07, 0.01, 0.35, 0.01, 0.01]  # the 3rd overruns; the 5th makes the 6th start late
    for w in work:
        lates.append(s.wait())
        starts.append(round(ft.t, 4))
        ft.t += w
        s.done()
    assert starts[:3] == [100.0, 100.05, 100.1]
    assert s.overruns == 2
    assert lates == [False, False, False, False, False, True, False]
    assert s.late_ticks == 1
    # After the late tick the schedule skips the missed slots instead of bursting.
    assert starts[6] - starts[5] > 0.02


def test_a_tick_a_little_late_is_not_a_fault():
    ft = FakeTime()
    s = TickSchedule(20, clock=ft.clock, sleep=ft.sleep)
    s.wait()
    ft.t += 0.2  # four periods
    s.done()
    assert s.wait() is False


def test_a_command_after_the_ticks_deadline_is_written_as_the_stop():
    ft = FakeTime()
    sink = RecordingSink()
    safe = SafeSink(sink, clock=ft.clock)
    safe.deadline = ft.t + 0.1
    safe.command(70, 70)
    assert sink.writes == [(70, 70)] and not safe.overdue()
    ft.t += 1.5  # SIGSTOP between the LIDAR read and the motor write
    safe.command(60, 60)
    assert sink.writes == [(70, 70)] and sink.stops == 1 and safe.late_writes == 1 and safe.overdue()
    safe.hold("LIDAR port")
    safe.deadline = ft.t + 0.1  # the next tick, on time
    safe.release("LIDAR port")
    assert sink.writes[-1] == (60, 60)


def test_the_tick_after_one_that_stalled_inside_is_late():
    ft = FakeTime()
    s = TickSchedule(50, clock=ft.clock, sleep=ft.sleep)
    s.wait()
    ft.t += 0.11  # the tick itself ran 5.5 periods: the next slot is only 4.5 periods behind
    s.done()
    assert s.wait() is True
    s.done()
    assert s.wait() is False
