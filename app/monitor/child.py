"""The monitor process: the web page and Groot2, fed by the tick's snapshots, on one event loop of its own.

Started by :class:`rowpilot.app.monitor.attach.Monitors` as a helper
(:mod:`rowpilot.app.helpers`: a fresh interpreter, nothing of the control
process's threads or memory). It talks to the control process over three sockets only:

- snapshots in (a datagram each, the newest kept: :mod:`.channel`);
- controls out (a datagram each; the first one says ``ready`` with the bound
  addresses, or ``failed`` with the reason, e.g. a port in use);
- tree views in (frames, when a hot reload swapped the tree).

It ends when the control process ends (it checks its parent twice a second),
on SIGTERM, or on its own error, which the control process reports once; the
robot goes on without its monitors either way.
"""

from __future__ import annotations

import asyncio
import logging
import os
import pickle
import signal
import socket
import sys
from dataclasses import dataclass, field
from typing import Any

from rowpilot.app.monitor.channel import DatagramSender, FrameError, FrameReader, LatestReceiver, dumps_control
from rowpilot.app.monitor.snapshot import Snapshot, decode
from rowpilot.app.monitor.views import TreeViews

log = logging.getLogger("rowpilot.app.monitor")

PARENT_CHECK_S = 0.5


@dataclass
class MonitorConfig:
    """What the monitor process is started with (picklable)."""

    views: TreeViews
    version: int = 1  # the publisher's tree version these views are for
    web: tuple[str, int] | None = None  # (host, port)
    groot: tuple[str, int] | None = None  # (host, port)
    token: str = ""
    field_shape: dict[str, Any] | None = None  # sim: what the page draws of the field
    controls: frozenset[str] = frozenset()  # which of flag, stop, help the run takes
    web_limits: Any = None  # WebLimits (None: the defaults)
    groot_limits: Any = None  # GrootLimits
    parent: int = field(default_factory=os.getpid)  # made in the control process: its pid


class Latest:
    """The newest snapshot for the current tree version, decoded once, when first asked for."""

    def __init__(self, receiver: LatestReceiver, version: int) -> None:
        self.receiver = receiver
        self.version = version
        self._raw: bytes | None = None
        self._decoded: Snapshot | None = None
        self._current: Snapshot | None = None
        self.bad = 0

    def take(self) -> None:
        raw = self.receiver.latest()
        if raw is not None:
            self._raw, self._decoded = raw, None

    def __call__(self) -> Snapshot | None:
        self.take()  # what came since, so a reply follows the tick just before the request
        if self._raw is not None and self._decoded is None:
            try:
                self._decoded = decode(self._raw)
            except Exception:  # noqa: BLE001 - a snapshot that cannot be read is skipped, never fatal
                self.bad += 1
                self._raw = None
        if self._decoded is not None and self._decoded.version == self.version:
            self._current = self._decoded
        return self._current

    def retarget(self, version: int) -> None:
        self.version = version
        self._current = None


def main(config: MonitorConfig, feed: socket.socket, controls: socket.socket, trees: socket.socket) -> None:
    """The process's entry point (:func:`rowpilot.app.helpers.serve` calls it)."""
    for sock in (feed, controls, trees):
        sock.setblocking(False)
    logging.basicConfig(level=logging.WARNING, format="rowpilot: %(message)s", stream=sys.stderr)
    for name in ("tornado.access", "tornado.general", "tornado.application"):
        logging.getLogger(name).setLevel(logging.CRITICAL)  # what strangers send is not the robot's log
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the control process's to handle; it ends us
    out = DatagramSender(controls)
    try:
        asyncio.run(_serve(config, feed, out, trees))
    except _Failed as exc:
        out.send(dumps_control("failed", str(exc)))
        sys.exit(2)


class _Failed(Exception):
    pass


async def _serve(config: MonitorConfig, feed: socket.socket, out: DatagramSender, trees: socket.socket) -> None:
    loop = asyncio.get_running_loop()
    stop = asyncio.Event()

    def on_term(signum: int, frame: Any) -> None:
        # Not loop.add_signal_handler: its wakeup fd is written from C, and a SIGTERM that comes while the loop
        # closes (the control process closes our sockets, then terminates us) printed a traceback to the
        # run's terminal. This handler runs in Python, between two of our own steps.
        try:
            loop.call_soon_threadsafe(stop.set)
        except RuntimeError:  # the loop has closed: we are ending anyway
            pass

    signal.signal(signal.SIGTERM, on_term)
    latest = Latest(LatestReceiver(feed), config.version)
    loop.add_reader(feed.fileno(), latest.take)
    web_app = groot = None
    tasks: list[asyncio.Task[Any]] = []
    ready: dict[str, Any] = {}
    if config.web is not None:
        from rowpilot.app.monitor.web import PUSH_EVERY, PageFeed, WebApp, WebLimits

        page = PageFeed(config.views, config.field_shape, latest, can_resolve="help" in config.controls)
        web_app = WebApp(page, config.token, lambda kind, value: out.send(dumps_control(kind, value)), config.controls,
                         config.web_limits or WebLimits())
        try:
            ready["web"] = web_app.listen(*config.web)
        except OSError as exc:
            raise _Failed(f"--web {config.web[0]}:{config.web[1]}: cannot listen: {exc.strerror}") from None

        async def push() -> None:
            while True:
                page.update()
                await asyncio.sleep(PUSH_EVERY)

        tasks.append(asyncio.ensure_future(push()))
    if config.groot is not None:
        import zmq

        from rowpilot.app.monitor.groot2 import GrootAnswers, GrootLimits, Groot2Server

        answers = GrootAnswers(config.views, latest)
        host, port = config.groot
        try:
            groot = Groot2Server(answers, port, host, config.groot_limits or GrootLimits())
        except zmq.ZMQError as exc:
            raise _Failed(f"--groot {port}: cannot listen on ports {port} and {port + 1}: {exc}") from None
        ready["groot"] = port
        tasks.append(asyncio.ensure_future(groot.serve()))

    reader = FrameReader(trees)

    def tree_frames() -> None:
        try:
            frames = reader.read()
        except FrameError as exc:
            log.warning("monitor: the control process sent a bad frame (%s); ending", exc)
            stop.set()
            return
        for frame in frames:
            kind, version, views = pickle.loads(frame)
            if kind == "views":
                views = pickle.loads(views)
                latest.retarget(version)
                if web_app is not None:
                    web_app.feed.retarget(views)
                if groot is not None:
                    groot.answers.retarget(views)
        if reader.eof:
            stop.set()  # the control process closed its end: it is ending

    loop.add_reader(trees.fileno(), tree_frames)

    async def watch_parent() -> None:
        while os.getppid() == config.parent:
            await asyncio.sleep(PARENT_CHECK_S)
        stop.set()

    tasks.append(asyncio.ensure_future(watch_parent()))
    out.send(dumps_control("ready", ready))
    await stop.wait()
    for task in tasks:
        task.cancel()
    if web_app is not None:
        web_app.stop()
    if groot is not None:
        groot.close()

