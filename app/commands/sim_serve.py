"""``rowpilot sim serve [FIELD]``: the simulated robot as serial devices on pseudo-terminals.

Hardware in the loop: the simulator's LIDAR, motor controller and flag
controller appear as ptys that speak the real protocols (``ascii`` or
``rplidar``; ``servo-bridge``, ``sabertooth`` (Packetized Serial, with its
serial timeout) or ``sabertooth-simple``; flag lines) in real time,
so ``rowpilot run`` drives the simulated robot through real serial I/O,
exactly as it drives the real one. The device side is
:mod:`rowpilot.hardware.emulators`, the same code the hardware tests use.

``app/commands/sim.py`` hooks it under ``rowpilot sim`` (its
``SUBCOMMANDS`` table calls :func:`register_serve`).
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path
from typing import Any

from rowpilot.app.commands import UsageError
from rowpilot.hardware.emulators import AsciiLidarDevice, Emulator, FlagDevice, RplidarDevice, SabertoothDevice, SabertoothSimpleDevice, ServoBridgeDevice
from rowpilot.core.wire import sabertooth as st
from rowpilot.core.wire import sabertooth_simple as sts

MOTOR_DEVICES = ("servo-bridge", "sabertooth", "sabertooth-simple")
POLL_S = 0.002  # the device loop's period: 2 ms keeps LIDAR bytes flowing smoothly at 960 packets/s


def register_serve(sim_sub: argparse._SubParsersAction) -> None:
    p = sim_sub.add_parser(
        "serve",
        help="expose the simulated robot as serial devices on pseudo-terminals (hardware in the loop)",
        description="Print the device paths, then run the field in real time until Ctrl-C.",
        epilog="example:\n  rowpilot sim serve --lidar rplidar --motors sabertooth --link-dir /tmp/robot &\n"
               "  rowpilot run --lidar rplidar:/tmp/robot/lidar --motors sabertooth:/tmp/robot/motors --flags /tmp/robot/flags",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("field", nargs="?", type=Path, help="field file (default: the shipped default field)")
    p.add_argument("--lidar", choices=("ascii", "rplidar"), default="ascii", help="LIDAR protocol (default ascii)")
    p.add_argument("--motors", choices=MOTOR_DEVICES, default="servo-bridge", help="motor controller protocol")
    p.add_argument("--left-motor", type=int, choices=(1, 2), default=1, help="sabertooth: the motor (1 or 2) on the left tread")
    p.add_argument("--sabertooth-address", type=int, choices=st.ADDRESSES, default=st.DEFAULT_ADDRESS, metavar="ADDR", help="sabertooth: Packetized Serial address 128-135 (default 128)")
    p.add_argument("--seed", type=int, default=0, help="random seed of the field's noise")
    p.add_argument("--link-dir", type=Path, metavar="DIR", help="also make stable symlinks DIR/lidar, DIR/motors, DIR/flags (DIR is created)")
    p.add_argument("--duration", type=float, metavar="S", help="stop after S seconds of simulated (= real) time")
    from rowpilot.app.commands.sim import add_world_argument

    add_world_argument(p)
    p.add_argument("--wire-log", type=Path, metavar="FILE",
                   help="write every frame the motor controller receives, with its arrival time (JSON Lines: "
                        "t in time.monotonic() seconds, frame), every second and at exit")
    p.set_defaults(func=serve)


class SimServer:
    """A World behind emulated devices; :meth:`poll` advances it to ``now`` and moves the bytes."""

    def __init__(self, world: Any, lidar: str = "ascii", motors: str = "servo-bridge", link_dir: Path | None = None, left_motor: int = 1, sabertooth_address: int = st.DEFAULT_ADDRESS) -> None:
        self.world = world
        self.left_motor = left_motor
        link = (lambda name: link_dir / name) if link_dir is not None else (lambda name: None)
        self._last: float | None = None
        self.lidar_protocol, self.motor_protocol = lidar, motors
        source = self._measure
        self.lidar: Emulator = AsciiLidarDevice(source, link("lidar")) if lidar == "ascii" else RplidarDevice(source, link("lidar"))
        self.motors: ServoBridgeDevice | SabertoothDevice | SabertoothSimpleDevice
        if motors == "servo-bridge":
            self.motors = ServoBridgeDevice(link("motors"))
        elif motors == "sabertooth":
            self.motors = SabertoothDevice(link("motors"), address=sabertooth_address)
        elif motors == "sabertooth-simple":
            self.motors = SabertoothSimpleDevice(link("motors"))
        else:
            raise ValueError(f"unknown motor controller {motors!r} (known: {', '.join(MOTOR_DEVICES)})")
        self.flags = FlagDevice(lambda: world.flags(), link("flags"))
        self.devices: list[Emulator] = [self.motors, self.lidar, self.flags]

    def servo_commands(self) -> tuple[float, float]:
        """What the motor controller is driving now, as the servo angles the World takes."""
        if isinstance(self.motors, ServoBridgeDevice):
            return float(self.motors.left), float(self.motors.right)
        speed = self.motors.speed
        right_motor = 3 - self.left_motor
        if isinstance(self.motors, SabertoothSimpleDevice):
            return sts.speed_to_servo(speed[self.left_motor], self.left_motor), sts.speed_to_servo(speed[right_motor], right_motor)
        return st.speed_to_servo(speed[self.left_motor]), st.speed_to_servo(speed[right_motor])

    def _measure(self, now: float) -> list[tuple[int, int]]:
        if self._last is None:
            self._last = now
            return []
        dt, self._last = now - self._last, now
        left, right = self.servo_commands()
        return self.world.advance(dt, left, right)

    def poll(self, now: float) -> None:
        for device in self.devices:  # motors first: this step's measurements see this step's command
            device.poll(now)

    def describe(self) -> str:
        return (
            f"lidar  ({self.lidar_protocol}): {self.lidar.path}\n"
            f"motors ({self.motor_protocol}): {self.motors.path}\n"
            f"flags  (flag lines): {self.flags.path}\n"
            f"drive it with:\n  rowpilot run --lidar {self.lidar_protocol}:{self.lidar.path} "
            f"--motors {self.motor_protocol}:{self.motors.path} --flags {self.flags.path}{self._motor_options()}"
        )

    def _motor_options(self) -> str:
        options = ""
        if isinstance(self.motors, (SabertoothDevice, SabertoothSimpleDevice)) and self.left_motor != 1:
            options += f" --left-motor {self.left_motor}"
        if isinstance(self.motors, SabertoothDevice) and self.motors.address != st.DEFAULT_ADDRESS:
            options += f" --sabertooth-address {self.motors.address}"
        return options

    def close(self) -> None:
        for device in self.devices:
            device.close()


def serve(args: argparse.Namespace) -> int:
    from rowpilot.app.commands.sim import require_world
    from rowpilot.sim.field import DEFAULT_FIELD, load_field
    from rowpilot.sim.worlds import make_world

    require_world(args.world)
    field = load_field(args.field or DEFAULT_FIELD)
    if args.link_dir is not None:
        try:
            args.link_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UsageError(f"--link-dir: cannot create {args.link_dir}: {exc.strerror}") from None
    server = SimServer(make_world(args.world, field, seed=args.seed), args.lidar, args.motors, args.link_dir, args.left_motor, args.sabertooth_address)
    wire = _WireLog(server.motors, args.wire_log) if args.wire_log is not None else None
    print(server.describe(), flush=True)
    previous = signal.signal(signal.SIGTERM, _interrupt)
    start = time.monotonic()
    status_at = start + STATUS_EVERY_S
    collisions_shown = 0
    try:
        while args.duration is None or time.monotonic() - start < args.duration:
            now = time.monotonic()
            server.poll(now)
            collisions_shown = _report_collisions(server.world, collisions_shown)
            if now >= status_at:
                status_at = now + STATUS_EVERY_S
                print(_status(server), file=sys.stderr, flush=True)
            if wire is not None and now >= wire.due:
                wire.write(now)
            time.sleep(POLL_S)
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        if wire is not None:
            wire.write(time.monotonic())
            wire.close()
        server.close()
        print(_status(server), file=sys.stderr, flush=True)
    return 0


STATUS_EVERY_S = 5.0


class _WireLog:
    """``--wire-log``: the motor controller's received frames, appended to a file once a second."""

    def __init__(self, motors: Any, path: Path) -> None:
        # The servo bridge lists every line it took (keepalives too); the Sabertooth devices each change of output.
        self.frames = motors.lines if hasattr(motors, "lines") else motors.events
        try:
            self.out = open(path, "w", encoding="utf-8")
        except OSError as exc:
            raise UsageError(f"--wire-log: cannot write {path}: {exc.strerror}") from None
        self.written = 0
        self.due = 0.0

    def write(self, now: float) -> None:
        import json

        self.due = now + 1.0
        new, self.written = self.frames[self.written:], len(self.frames)
        for frame in new:
            t = frame[0] if isinstance(frame, tuple) else frame.t
            self.out.write(json.dumps({"t": t, "frame": str(frame[1] if isinstance(frame, tuple) else frame)}) + "\n")
        self.out.flush()

    def close(self) -> None:
        self.out.close()


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt  # SIGTERM ends the serve loop as Ctrl-C does


def _status(server: SimServer) -> str:
    x, y, _ = _pose(server.world)
    left, right = server.servo_commands()
    return f"t {server.world.time:6.1f} s: x {x:6.2f} m, y {y:6.2f} m, servos {left:.0f}/{right:.0f}, collisions {_count(server.world.collisions)}"


def _report_collisions(world: Any, shown: int) -> int:
    collisions = getattr(world, "collisions", [])
    for c in list(collisions)[shown:]:
        print(f"collision at t {c.time:.1f} s, x {c.x:.2f} m, y {c.y:.2f} m: {c.what}", file=sys.stderr, flush=True)
    return len(collisions)


def _pose(world: Any) -> tuple[float, float, float]:
    pose = world.pose
    try:
        return float(pose[0]), float(pose[1]), float(pose[2])
    except (TypeError, IndexError):
        return float(pose.x), float(pose.y), float(getattr(pose, "heading", 0.0))


def _count(collisions: Any) -> int:
    try:
        return len(collisions)
    except TypeError:
        return int(collisions)
