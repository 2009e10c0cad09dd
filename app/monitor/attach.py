"""``--web`` and ``--groot`` for ``sim``, ``run`` and ``replay``: the arguments, and wiring to a runner.

The servers run in a process of their own (:mod:`rowpilot.app.monitor.child`),
so no client, however many, slow or hostile, can take the control loop's
interpreter. What the tick does for them hangs off the runner's
``after_tick`` handlers, between two ticks, and never waits:

- publish a snapshot (:class:`~rowpilot.app.monitor.publish.SnapshotPublisher`,
  at most 20 a second, one datagram, the oldest dropped if the monitor lags);
- apply at most :data:`CONTROLS_PER_TICK` queued controls (flag toggles, the
  operator's stop and release, "help resolved");
- after a hot reload, hand the new tree's views on (a few bytes a tick).

The pacing that lets a person watch a simulation or a replay at ``--speed``
(:class:`Pacer`) is here too.
"""

from __future__ import annotations

import argparse
import logging
import os
import pickle
import select
import socket
import sys
import time
from typing import IO, TYPE_CHECKING, Any, Callable

from rowpilot.app.commands import UsageError

if TYPE_CHECKING:  # the commands import this module for its arguments; the runner only when monitoring
    from rowpilot.app.runner import Runner

log = logging.getLogger("rowpilot.app.monitor")

#: An operator may choose the web view's token; otherwise a random one is printed at start-up.
TOKEN_ENV = "ROWPILOT_WEB_TOKEN"
#: Controls applied per tick at most (the rest wait for the next tick, in a bounded queue).
CONTROLS_PER_TICK = 8
#: Seconds the monitor process may take to start and bind its ports (an interpreter and its imports).
STARTUP_TIMEOUT = 60.0


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--web", metavar="[HOST:]PORT",
                   help="serve a live page of the run (127.0.0.1 unless HOST is given); controls need the printed token")
    p.add_argument("--groot", nargs="?", type=int, const=1667, metavar="PORT",
                   help="serve Groot2's monitor protocol on PORT and PORT+1 (default 1667)")


def add_watch_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--watch", action="store_true",
                   help="reload the tree when one of its files is saved: a valid tree is swapped in between two ticks, "
                        "keeping the blackboard; an invalid one leaves the running tree alone")


def watch(args: argparse.Namespace, runner: Runner, path: Any, closers: list[Any],
          next_tick: Callable[[], float | None] | None = None) -> Any:
    """Start watching the tree's files when ``--watch`` was given; the watcher is polled after every tick.

    ``next_tick`` (a run at a fixed rate): when the next tick is due, so a reload is prepared in the idle time.
    """
    if not getattr(args, "watch", False):
        return None
    from rowpilot.app.reload import TreeWatcher

    # The reload process makes the monitors' views of a new tree too, so a swap costs the tick no export.
    views = "groot" if getattr(args, "groot", None) is not None else ("web" if getattr(args, "web", None) else None)
    watcher = TreeWatcher(runner, path, views=views, next_tick=next_tick).start()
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
    """The servers a command asked for, in the monitor process, fed by one runner.

    ``on_flag``, ``on_stop`` and ``on_help`` are the controls this run takes
    (a replay takes none: its page is read-only). They are called in the tick
    thread, between two ticks. ``publish_every`` (s) overrides the snapshot
    rate (0: every tick); ``web_limits`` and ``groot_limits`` the bounds
    (:class:`~rowpilot.app.monitor.web.WebLimits`, :class:`~rowpilot.app.monitor.groot2.GrootLimits`).
    """

    def __init__(
        self,
        args: argparse.Namespace,
        runner: Runner,
        clock: Callable[[], float] | None = None,
        field: dict[str, Any] | None = None,
        pose: Callable[[], tuple[float, float, float] | None] | None = None,
        on_flag: Callable[[str], None] | None = None,
        on_stop: Callable[[bool], None] | None = None,
        on_help: Callable[[str], None] | None = None,
        out: IO[str] = sys.stderr,
        publish_every: float | None = None,
        web_limits: Any = None,
        groot_limits: Any = None,
    ) -> None:
        from rowpilot.app.monitor import channel
        from rowpilot.app.helpers import Helper
        from rowpilot.app.monitor.child import MonitorConfig
        from rowpilot.app.monitor.publish import PUBLISH_EVERY, SnapshotPublisher
        from rowpilot.app.monitor.views import tree_views

        web = getattr(args, "web", None)
        groot = getattr(args, "groot", None)
        web_address = groot_address = None
        if web:
            from rowpilot.app.monitor.web import parse_address

            try:
                web_address = parse_address(web)
            except ValueError as exc:
                raise UsageError(str(exc)) from None
        if groot is not None:
            if not 0 < groot < 65535:
                raise UsageError(f"--groot {groot}: the port (and the next one) must be within 1..65535")
            try:
                import zmq  # noqa: F401
            except ImportError:
                raise UsageError("--groot needs pyzmq and msgpack: pip install 'rowpilot[monitor]'") from None
            groot_address = ("127.0.0.1", groot)
        self.groot = groot is not None
        self.handlers = {k: f for k, f in (("flag", on_flag), ("stop", on_stop), ("help", on_help)) if f is not None}
        self.held = False
        self.token = os.environ.get(TOKEN_ENV) or _new_token()
        self.version = 1
        self.process: Any = None
        self._exit_reported = False
        self._next_check = 0.0
        feed_tick, feed_child = channel.datagram_pair()
        control_tick, control_child = channel.datagram_pair(buffer=64 * channel.MAX_CONTROL_BYTES)
        tree_tick, tree_child = channel.stream_pair()
        # The tick keeps a second handle on the snapshot socket's far end, to drop the oldest snapshot itself.
        self.snapshots = channel.LatestSender(feed_tick, feed_child.dup())
        self.controls = channel.DatagramReceiver(control_tick)
        self.trees = channel.FrameWriter(tree_tick)
        config = MonitorConfig(tree_views(runner.loaded, groot=groot is not None), self.version, web_address,
                               groot_address, self.token, field, frozenset(self.handlers), web_limits, groot_limits)
        try:
            self.process = Helper("rowpilot.app.monitor.child:main", (config,), [feed_child, control_child, tree_child],
                                  "monitor")
            for sock in (feed_child, control_child, tree_child):
                sock.close()  # the child has its own copies
            ready = self._wait_ready(control_tick)
        except BaseException:
            self.close()
            raise
        self.publisher = SnapshotPublisher(runner, self.snapshots.send, clock=clock, pose=pose, held=lambda: self.held,
                                           every=PUBLISH_EVERY if publish_every is None else publish_every)
        runner.after_tick.append(self._after_tick)
        runner.on_swap.append(self._retarget)
        if groot is not None:
            print(f"Groot2: connect to 127.0.0.1 port {groot} (Monitor mode)", file=out)
        if web:
            host, port = ready["web"]
            self.url = f"http://{_url_host(host)}:{port}/"
            print(f"web view: {self.url}  (read-only)", file=out)
            if self.handlers:
                print(f"web view with controls: {self.url}?token={self.token}", file=out)
            if host not in ("127.0.0.1", "::1", "localhost"):
                print(f"web view: listening on {host}, beyond this machine: anyone who can reach it sees the run; "
                      "controls need the token", file=out)
        out.flush()

    def _wait_ready(self, sock: socket.socket) -> dict[str, Any]:
        from rowpilot.app.monitor.channel import loads_control

        deadline = time.monotonic() + STARTUP_TIMEOUT
        while True:
            left = deadline - time.monotonic()
            readable, _, _ = select.select([sock], [], [], max(min(left, 0.2), 0))
            if readable:
                got = loads_control(sock.recv(65536))
                if got is not None and got[0] == "ready":
                    return dict(got[1])
                if got is not None and got[0] == "failed":
                    raise UsageError(str(got[1]))
            elif not self.process.is_alive():
                raise UsageError(f"the monitor process ended at start (exit code {self.process.exitcode})")
            elif left <= 0:
                raise UsageError(f"the monitor process did not start within {STARTUP_TIMEOUT:g} s")

    # -- the tick thread ---------------------------------------------------
    def _after_tick(self, runner: Runner) -> None:
        self.publisher(runner)
        self.apply_controls()
        if self.trees.pending:
            self.trees.flush(256 << 10)  # a new tree's views, a bounded slice a tick
        now = time.monotonic()
        if now >= self._next_check:
            self._next_check = now + 1.0
            self._check_alive()

    def apply_controls(self) -> int:
        """Apply at most CONTROLS_PER_TICK queued controls (between ticks, in the tick thread); how many."""
        from rowpilot.app.monitor.channel import loads_control

        taken = self.controls.take(CONTROLS_PER_TICK)
        for raw in taken:
            got = loads_control(raw)
            if got is None or got[0] not in self.handlers:
                continue
            kind, value = got
            if kind == "stop":
                self.held = bool(value)
                self.handlers["stop"](self.held)
            else:
                self.handlers[kind](value)
        return len(taken)

    def _check_alive(self) -> None:
        if self._exit_reported or self.process is None or self.process.exitcode is None:
            return
        self._exit_reported = True
        log.error("the monitor process ended (exit code %s): no web view or Groot2 from now on; the robot goes on",
                  self.process.exitcode)

    def _retarget(self, runner: Runner) -> None:
        """Hot reload swapped the tree: the publisher follows it and the monitor gets the new tree's views."""
        from rowpilot.app.monitor.views import tree_views

        views = getattr(runner, "tree_views", None)  # pickled by the reload process, or made here
        if views is None:
            views = pickle.dumps(tree_views(runner.loaded, groot=self.groot), protocol=5)
        self.publisher.retarget(runner)
        self.version = self.publisher.version
        if not self.trees.send(pickle.dumps(("views", self.version, views), protocol=5)):
            log.warning("the monitor's queue is full: it keeps showing the old tree")

    def close(self) -> None:
        process, self.process = self.process, None
        for end in ("snapshots", "controls", "trees"):
            channel_end = getattr(self, end, None)
            if channel_end is not None:
                try:
                    channel_end.close()
                except OSError:
                    pass
        if process is not None:
            process.stop()


def _new_token() -> str:
    import secrets

    return secrets.token_urlsafe(12)


def _url_host(host: str) -> str:
    return f"[{host}]" if ":" in host else host


def field_json(field: Any) -> dict[str, Any]:
    """What the page draws of a simulated field."""
    return {
        "name": field.name,
        "bounds": list(field.bounds),
        "segments": [[round(v, 3) for v in s] for s in field.segments.tolist()],
        "circles": [[round(v, 3) for v in c] for c in field.circles.tolist()],
        "home": list(field.home),
    }
