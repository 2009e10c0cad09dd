"""``rowpilot run [TREE] --lidar DRIVER:URL --motors DRIVER:URL [--flags URL] ...``: drive a real robot.

Binds the serial drivers of :mod:`rowpilot.hardware` to a tree and ticks it
at a fixed rate with ``clock`` bound to the tick's ``time.monotonic()``. The
motors stop on every fault (README "Safety"): LIDAR stale or unplugged,
motor or flag port lost, a flag controller gone quiet, a tick more than 5
periods late, an exception in a leaf, SIGINT, SIGTERM, and the end of the run.
"""

from __future__ import annotations

import argparse
import gc
import logging
import shutil
import signal
import sys
import time
from pathlib import Path
from typing import Any, Callable

from rowpilot.app.live import view as liveview
from rowpilot.core import keys
from rowpilot.core.capture import CaptureTick, CaptureWriter, LineFile
from rowpilot.app.help_calls import HelpWatch, OnHelpCommand, add_on_help_argument
from rowpilot.app.commands import UsageError
from rowpilot.app.monitor import attach as monitor
from rowpilot.app.loggers import attach as transition_log
from rowpilot.app.commands.signals import StopSignals, Terminated
from rowpilot.engine import DEFAULT_ENGINE, ENGINES
from rowpilot.hardware.flags import FLAG_TIMEOUT_S, KeyboardFlags, SerialFlags, UnionFlags
from rowpilot.hardware.lidar import LIDAR_DRIVERS, SerialLidar
from rowpilot.app.live.terminal import LiveView
from rowpilot.hardware.motors import MOTOR_DRIVERS, Sabertooth, SabertoothSimple, SerialMotors
from rowpilot.hardware.ports import PortError
from rowpilot.hardware.safety import SafeSink, TickSchedule
from rowpilot.app.runner import Runner
from rowpilot.app.provenance import load_recorded
from rowpilot.trees import FIELD_MISSION
from rowpilot.core.wire import flag_line, sabertooth

log = logging.getLogger("rowpilot.run")

DEFAULT_RATE_HZ = 50.0
STATUS_EVERY_S = 10.0

#: Per-driver default baud rates (the ones the devices ship with).
LIDAR_BAUDS = {"ascii": 115200, "rplidar": 115200}
MOTOR_BAUDS = {"servo-bridge": 115200, "sabertooth": sabertooth.DEFAULT_BAUD, "sabertooth-simple": sabertooth.DEFAULT_BAUD}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "run",
        help="drive a robot: a tree bound to serial LIDAR, motor and flag devices",
        description="Drive a robot. DRIVER:URL takes any pyserial URL: /dev/ttyUSB0, socket://127.0.0.1:7000, ...",
        epilog="examples:\n"
               "  rowpilot run --lidar rplidar:/dev/ttyUSB0 --motors sabertooth:/dev/ttyUSB1 --flags /dev/ttyACM0 --live\n"
               "  rowpilot run trees/mission.yaml --lidar ascii:/tmp/robot/lidar --motors servo-bridge:/tmp/robot/motors",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("tree", nargs="?", type=Path, default=FIELD_MISSION,
                   help="tree file (default: the field mission, trees/field_mission.yaml; trees/mission.yaml is the original)")
    p.add_argument("--lidar", required=True, metavar="DRIVER:URL", help=f"LIDAR driver ({', '.join(LIDAR_DRIVERS)}) and port")
    p.add_argument("--motors", required=True, metavar="DRIVER:URL", help=f"motor driver ({', '.join(MOTOR_DRIVERS)}) and port")
    p.add_argument("--flags", metavar="URL", help="port of a controller sending flag lines (docs/reference/wire-protocols.md: the flag line)")
    p.add_argument("--rate", type=float, default=DEFAULT_RATE_HZ, metavar="HZ", help=f"control ticks per second (default {DEFAULT_RATE_HZ:g})")
    p.add_argument("--record", type=Path, metavar="CAPTURE", help="write every tick's inputs as a capture (JSON Lines)")
    p.add_argument("--live", action="store_true", help="redraw the tree as it runs; keys toggle flags")
    add_on_help_argument(p)
    monitor.add_arguments(p)
    transition_log.add_arguments(p)
    monitor.add_watch_argument(p)
    p.add_argument("--lidar-baud", type=int, metavar="BAUD", help="override the LIDAR driver's baud rate")
    p.add_argument("--motors-baud", type=int, metavar="BAUD", help="override the motor driver's baud rate")
    p.add_argument("--flags-baud", type=int, default=flag_line.DEFAULT_BAUD, metavar="BAUD", help="flag port baud rate (default 9600)")
    p.add_argument("--flags-timeout", type=float, default=FLAG_TIMEOUT_S, metavar="S", help="stop when no flag line for S seconds (default 1)")
    p.add_argument("--left-motor", type=int, choices=(1, 2), default=1, help="sabertooth: the motor (1 or 2) driving the left tread")
    p.add_argument("--deadband", type=int, default=sabertooth.DEFAULT_DEADBAND, metavar="DEG", help="sabertooth: servo commands within DEG of 90 stop (default 5)")
    p.add_argument("--sabertooth-address", type=int, default=sabertooth.DEFAULT_ADDRESS, metavar="ADDR", help="sabertooth: Packetized Serial address 128-135 (default 128)")
    p.add_argument("--duration", type=float, metavar="S", help="end the run (motors stopped) after S seconds")
    p.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE,
                   help="tick path: rowpilot's compiled engine (default) or stock py_trees ticking")
    p.add_argument("--verbose", "-v", action="store_true", help="log the devices' handshakes and reconnect attempts")
    p.set_defaults(func=run)


def parse_device(spec: str, drivers: dict[str, Any], what: str) -> tuple[str, str]:
    driver, sep, url = spec.partition(":")
    if not sep or not url:
        raise UsageError(f"--{what} wants DRIVER:URL (drivers: {', '.join(drivers)}), got {spec!r}")
    if driver not in drivers:
        raise UsageError(f"--{what}: unknown driver {driver!r} (drivers: {', '.join(drivers)})")
    return driver, url


class _Recorded:
    """A source that remembers what it returned this tick, for --record."""

    def __init__(self, source: Any) -> None:
        self.source = source
        self.protocol = getattr(source, "protocol", "ascii")
        self.last: Any = None

    def read(self) -> Any:
        self.last = self.source.read()
        return self.last


class Robot:
    """The opened devices of one run, and the safety wiring between them."""

    def __init__(self, args: argparse.Namespace) -> None:
        lidar_driver, lidar_url = parse_device(args.lidar, LIDAR_DRIVERS, "lidar")
        motor_driver, motor_url = parse_device(args.motors, MOTOR_DRIVERS, "motors")
        if args.rate <= 0:
            raise UsageError(f"--rate must be positive, got {args.rate:g}")
        self.lidar: SerialLidar = LIDAR_DRIVERS[lidar_driver](lidar_url, args.lidar_baud or LIDAR_BAUDS[lidar_driver])
        try:
            baud = args.motors_baud or MOTOR_BAUDS[motor_driver]
            if motor_driver == "sabertooth":
                self.motors: SerialMotors = Sabertooth(motor_url, baud, address=args.sabertooth_address, left_motor=args.left_motor, deadband=args.deadband)
            elif motor_driver == "sabertooth-simple":  # warns at open: no watchdog
                self.motors = SabertoothSimple(motor_url, baud, left_motor=args.left_motor, deadband=args.deadband)
            else:
                self.motors = MOTOR_DRIVERS[motor_driver](motor_url, baud)
        except PortError as exc:
            raise UsageError(str(exc)) from None
        self.serial_flags = SerialFlags(args.flags, args.flags_baud, args.flags_timeout) if args.flags else None
        self.keyboard = KeyboardFlags()
        self.opened: list[Any] = []
        self.safe = SafeSink(self.motors)

    def open(self) -> None:
        """Open every port (motors first, so a stop can be written whatever fails next)."""
        try:
            for device in (self.motors, self.lidar, self.serial_flags):
                if device is not None:
                    device.open()
                    self.opened.append(device)
        except PortError as exc:
            self.close()
            raise UsageError(str(exc)) from None
        self.lidar.on_health.append(self.safe.health_callback("LIDAR port"))
        self.motors.link.on_change.append(self.safe.health_callback("motor port"))
        if self.serial_flags is not None:
            self.serial_flags.on_health.append(self.safe.health_callback("flag controller"))

    def flag_source(self) -> Any:
        sources = [self.keyboard] + ([self.serial_flags] if self.serial_flags is not None else [])
        return UnionFlags(sources)

    def stop(self) -> None:
        """The controller's own stop, bypassing every hold (the port may be gone: that is logged, not raised)."""
        self.motors.stop()

    def close(self) -> None:
        for device in reversed(self.opened):
            device.close()
        self.opened.clear()


def run(args: argparse.Namespace) -> int:
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO, format="rowpilot: %(message)s", stream=sys.stderr)
    tree, made = load_recorded(args.tree)  # a bad tree file is a FileError (exit 2) before any port opens
    transition_log.check(args)  # and a log that cannot be written
    robot = Robot(args)
    record = None
    if args.record is not None:
        try:
            record = LineFile(args.record)  # whole lines, flushed every 100 ms: a SIGKILL loses at most that
        except OSError as exc:
            raise UsageError(f"--record: cannot write {args.record}: {exc.strerror}") from None
    with StopSignals():  # the first SIGINT/SIGTERM raises; repeats are ignored so the stop and close finish
        try:
            try:
                robot.open()
            except BaseException:  # Ctrl-C or SIGTERM during a handshake: stop what is open, then go
                robot.close()
                raise
            return _drive(args, tree, robot, record, made)
        except KeyboardInterrupt:
            StopSignals.handled()
            return 130
        except Terminated:
            StopSignals.handled()
            return 143
        finally:
            if record is not None:
                record.close()


def _drive(args: argparse.Namespace, tree: Any, robot: Robot, record: Any, made: Any = None) -> int:
    now = [time.monotonic()]
    clock: Callable[[], float] = lambda: now[0]  # one value per tick, so a recorded run replays exactly
    lidar = _Recorded(robot.lidar)
    flags = _Recorded(robot.flag_source())
    writer = CaptureWriter(record, made) if record is not None else None  # its first line names the tree
    live = LiveView() if args.live else None
    schedule = TickSchedule(args.rate)
    code = 0
    runner: Runner | None = None
    monitors: Any = None
    watched: list[Any] = []
    help_watch = HelpWatch()  # calls for help as they start and end (the capture's "help", --on-help)
    start = now[0]
    previous_int = signal.getsignal(signal.SIGINT)
    try:
        runner = Runner(tree, {"lidar": lidar, "flags": flags, "motors": robot.safe, "clock": clock}, render=bool(live),
                        engine=args.engine)
        runner.after_tick.append(help_watch)
        if args.on_help:
            on_help = OnHelpCommand(args.on_help)
            help_watch.listeners.append(on_help)
            watched.append(on_help)
        runner.provenance = made
        if writer is not None:
            runner.on_swap.append(lambda r: writer.stamp(r.provenance, after=1))
        logs = transition_log.attach(args, runner, clock)
        if logs is not None:
            watched.append(logs)  # closed with the watchers, after the stop
        monitor.watch(args, runner, args.tree or FIELD_MISSION, watched, next_tick=lambda: schedule.next)
        if monitor.wanted(args):
            monitors = monitor.Monitors(args, runner, clock=clock, on_flag=robot.keyboard.toggle,
                                        on_stop=lambda held: robot.safe.hold("operator") if held else robot.safe.release("operator"),
                                        on_help=lambda _resolved: runner.resolve_help())
        if live is not None:
            live.start()
        log.info("running %s at %g Hz: LIDAR %s, motors %s%s", args.tree, args.rate, args.lidar, args.motors, f", flags {args.flags}" if args.flags else "")
        # --duration and the capture's t count from the first tick, not from before the monitors started.
        start = now[0] = time.monotonic()
        next_status = start + STATUS_EVERY_S
        overruns_shown, overruns_log_at = 0, start
        # What setup built lives as long as the run: out of the cyclic collector's full passes, whose scan of
        # every long-lived object (hundreds of ms in a large process) would be a stalled tick, so a stop.
        gc.freeze()
        while args.duration is None or now[0] - start < args.duration:
            late = schedule.wait()
            now[0] = time.monotonic()
            runner.set_fault(keys.TICK_LATE, late)
            # The tree sees a failed port too, so no module decides on its stale data.
            runner.set_fault(keys.LINK_DOWN, bool(robot.safe.holds - {"operator"}))
            robot.safe.deadline = now[0] + schedule.late_after  # a stall inside the tick: stop, not drive on old data
            runner.tick()
            if not robot.safe.overdue():  # nor resend an old command as a keepalive
                robot.motors.service()
            if writer is not None:
                set_faults = frozenset(k for k in (keys.TICK_LATE, keys.LINK_DOWN, keys.TREE_FAILED) if runner.get(k))
                writer.write(CaptureTick(lidar.last or b"", flags.last or frozenset(), now[0] - start, now[0], set_faults, lidar.protocol,
                                         resolved=runner.resolved_this_tick, help=help_watch.capture_value()))
            if live is not None and _live_step(live, runner, robot, schedule):
                break
            if schedule.overruns != overruns_shown and now[0] >= overruns_log_at:  # at most one line a second
                log.warning("%d ticks overran the %.0f ms period so far (longest %.0f ms); %d started late", schedule.overruns, schedule.period * 1e3, schedule.longest * 1e3, schedule.late_ticks)
                overruns_shown, overruns_log_at = schedule.overruns, now[0] + 1.0
            if now[0] >= next_status and live is None:
                log.info("%s", _status(runner, robot, schedule))
                next_status = now[0] + STATUS_EVERY_S
            schedule.done()
        log.info("run ended after %.1f s", time.monotonic() - start)
        _ignore_signals()  # a first signal from here on must not cut the stop short
    except KeyboardInterrupt:
        StopSignals.handled()
        code = 130
        log.info("interrupted: motors stopped")
    except Terminated:
        StopSignals.handled()
        code = 143
        log.info("terminated: motors stopped")
    except Exception:
        code = 1
        log.exception("an error in the tree stopped the run; motors stopped")
        _ignore_signals()
    finally:
        # Nothing may interrupt the stop.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        gc.unfreeze()  # (a tree replaced by a hot reload is collected from here on)
        try:
            robot.stop()
            if runner is not None:
                log.info("%s", _status(runner, robot, schedule))
                try:
                    runner.shutdown()
                except Exception:
                    log.exception("tree shutdown failed")
        finally:
            robot.close()
            if monitors is not None:
                monitors.close()
            for watcher in watched:
                watcher.close()
            if live is not None:
                live.close()
            signal.signal(signal.SIGINT, previous_int)
    return code


def _ignore_signals() -> None:
    # Called at the end of the try and of the error branch, not first in the finally: a signal
    # landing before these calls raises where the except clauses (or the finally) still stop.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def _live_step(live: LiveView, runner: Runner, robot: Robot, schedule: TickSchedule) -> bool:
    """Handle keys and redraw; True when the operator asked to quit."""

    def hold() -> None:
        if "operator" in robot.safe.holds:
            robot.safe.release("operator")
        else:
            robot.safe.hold("operator")

    if liveview.handle_keys(live.keys(), robot.keyboard.toggle, hold, resolve=lambda: runner.resolve_help()):
        return True
    if live.due():
        live.show(_frame(runner, robot, schedule, *shutil.get_terminal_size((100, 30))))
    return False


def _frame(runner: Runner, robot: Robot, schedule: TickSchedule, cols: int, rows: int) -> str:
    """The live frame: sim --live's header and tree panel, the run's status line below."""
    head = liveview.header(runner.get, runner.get(keys.FLAGS) or frozenset(), "operator" in robot.safe.holds, cols,
                           liveview.state_keys(runner.loaded))
    tail = [_status(runner, robot, schedule)[:cols], *(w.status[:cols] for w in getattr(runner, "watchers", ()))]
    tree = liveview.tree_panel(runner.root, runner.snapshot, cols, max(rows - len(head) - len(tail) - 2, 5))
    return "\n".join([*head, *(t.rstrip() for t in tree), *tail])


def _status(runner: Runner, robot: Robot, schedule: TickSchedule) -> str:
    motors = runner.get(keys.MOTORS)
    faults = sorted(k.rsplit("/", 1)[-1] for k in runner.faults()) + sorted(robot.safe.holds)
    return (
        f"tick {runner.count}: {runner.get(keys.MODULE)}, motors {motors.left if motors else '-'}/{motors.right if motors else '-'}, "
        f"rows {runner.get(keys.ROWS_PICKED)}, LIDAR {runner.get(keys.LIDAR_ACCEPTED)} packets ({runner.get(keys.LIDAR_DROPPED)} dropped), "
        f"overruns {schedule.overruns}, late {schedule.late_ticks}, faults: {', '.join(faults) or 'none'}"
    )
