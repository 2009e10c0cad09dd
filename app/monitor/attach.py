"""``--web`` and ``--groot`` for ``sim``, ``run`` and ``replay``: the arguments, and wiring to a runner.

Everything hangs off the runner's ``after_tick`` handlers, so it runs in the
tick thread between two ticks: the snapshot the servers read, the web
controls (flag toggles, operator stop), and the pacing that lets a person
watch a simulation or a replay at ``--speed``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import IO, TYPE_CHECKING, Any, Callable

from rowpilot.app.commands import UsageError

if TYPE_CHECKING:  # the commands import this module for its arguments; the runner only when monitoring
    from rowpilot.app.runner import Runner


#: An operator may choose the web view's token; otherwise a random one is printed at start-up.
TOKEN_ENV = "ROWPILOT_WEB_TOKEN"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--web", metavar="[HOST:]PORT",
                   help="serve a live page of the run (127.0.0.1 unless HOST is given); controls need the printed token")
    p.add_argument("--groot", nargs="?", type=int, const=1667, metavar="PORT",
                   help="serve Groot2's monitor protocol on PORT and PORT+1 (default 1667)")


def add_watch_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--watch", action="store_true",
                   help="reload the tree when one of its files is saved: a valid tree is swapped in between two ticks, "
                        "keeping the blackboard; an invalid one leaves the running tree alone")


def watch(args: argparse.Namespace, runner: Runner, path: Any, closers: list[Any]) -> Any:
    """Start watching the tree's files when ``--watch`` was given; the watcher is polled after every tick."""
    if not getattr(args, "watch", False):
        return None
    from rowpilot.app.reload import TreeWatcher

    watcher = TreeWatcher(runner, path).start()
    runner.after_tick.append(watcher.poll)
    runner.watchers = [*getattr(runner, "watchers", ()), watcher]  # the live views show their status
    closers.append(watcher)
    return watcher


def wanted(args: argparse.Namespace) -> bool:
    return bool(getattr(args, "web", None)) or getattr(args, "groot", None) is not None


class Pacer:
    """Holds a lockstep run to ``speed`` times real time, so a person can watch it.

    Pacing is the only use of the wall clock here; what the tree decides
    still depends only on the simulated (or captured) clock.
    """

    def __init__(self, clock: Callable[[], float], speed: float) -> None:
        self.clock = clock
        self.speed = speed
        self._start: tuple[float, float] | None = None

    def __call__(self, runner: Runner) -> None:
        if self.speed <= 0:
            return
        now_sim, now_wall = self.clock(), time.perf_counter()
        if self._start is None:
            self._start = (now_sim, now_wall)
            return
        ahead = (now_sim - self._start[0]) / self.speed - (now_wall - self._start[1])
        if ahead > 0:
            time.sleep(min(ahead, 1.0))


class Monitors:
    """The servers a command asked for, fed by one runner."""

    def __init__(
        self,
        args: argparse.Namespace,
        runner: Runner,
        clock: Callable[[], float] | None = None,
        field: dict[str, Any] | None = None,
        pose: Callable[[], tuple[float, float, float] | None] | None = None,
        on_flag: Callable[[str], None] | None = None,
        on_stop: Callable[[bool], None] | None = None,
        out: IO[str] = sys.stderr,
        on_resolve: Callable[[], None] | None = None,
    ) -> None:
        from rowpilot.core import keys
        from rowpilot.app.monitor.snapshot import SnapshotTaker

        self.closers: list[Callable[[], None]] = []
        self.web = None
        self.groot = None
        runner.watch_visits()
        self.snapshots = SnapshotTaker(runner.root, frozenset({keys.LIDAR_TABLE, keys.LIDAR_STAMPS}),
                                       runner.loaded.mission_keys())
        runner.after_tick.append(lambda r: self.snapshots.take(r.count - 1, clock() if clock else None, r.visited()))
        runner.on_swap.append(self._retarget)
        try:
            if getattr(args, "groot", None) is not None:
                self._start_groot(args.groot, runner, out)
            if getattr(args, "web", None):
                self._start_web(args.web, field, pose, on_flag, on_stop, out, on_resolve)
                runner.after_tick.append(lambda r: self.web.apply_controls())
        except BaseException:
            self.close()
            raise

    def _start_groot(self, port: int, runner: Runner, out: IO[str]) -> None:
        import zmq

        from rowpilot.app.monitor.groot2 import Groot2Server
        from rowpilot.trees.btcpp import export

        if not 0 < port < 65535:
            raise UsageError(f"--groot {port}: the port (and the next one) must be within 1..65535")
        try:
            self.groot = Groot2Server(export(runner.loaded, metadata=True), self.snapshots, port).start()
        except zmq.ZMQError as exc:
            raise UsageError(f"--groot {port}: cannot listen on ports {port} and {port + 1}: {exc}") from None
        self.closers.append(self.groot.close)
        print(f"Groot2: connect to 127.0.0.1 port {port} (Monitor mode)", file=out)

    def _start_web(self, spec: str, field: Any, pose: Any, on_flag: Any, on_stop: Any, out: IO[str],
                   on_resolve: Any = None) -> None:
        from rowpilot.app.monitor.web import WebServer, parse_address

        try:
            host, port = parse_address(spec)
            self.web = WebServer(self.snapshots, host, port, field=field, pose=pose, on_flag=on_flag, on_stop=on_stop,
                                 token=os.environ.get(TOKEN_ENV) or None, on_resolve=on_resolve).start()
        except ValueError as exc:
            raise UsageError(str(exc)) from None
        except OSError as exc:
            raise UsageError(f"--web {spec}: cannot listen: {exc.strerror}") from None
        self.closers.append(self.web.close)
        print(f"web view: {self.web.url}  (read-only)", file=out)
        if on_flag is not None or on_stop is not None:
            print(f"web view with controls: {self.web.url}?token={self.web.token}", file=out)
        out.flush()

    def _retarget(self, runner: Runner) -> None:
        """Hot reload swapped the tree: every server follows it."""
        self.snapshots.retarget(runner.root, runner.loaded.mission_keys())
        if self.groot is not None:
            from rowpilot.trees.btcpp import export

            self.groot.retarget(export(runner.loaded, metadata=True))
        if self.web is not None:
            self.web.retarget()

    def close(self) -> None:
        for close in reversed(self.closers):
            try:
                close()
            except Exception:  # noqa: BLE001 - closing a monitor must not mask the run's own end
                pass
        self.closers.clear()


def field_json(field: Any) -> dict[str, Any]:
    """What the page draws of a simulated field."""
    return {
        "name": field.name,
        "bounds": list(field.bounds),
        "segments": [[round(v, 3) for v in s] for s in field.segments.tolist()],
        "circles": [[round(v, 3) for v in c] for c in field.circles.tolist()],
        "home": list(field.home),
    }
