"""``--web [HOST:]PORT``: the live page, served from the monitor process, pushed over server-sent events.

Routes:

- ``GET /``, ``/static/*``: the page (HTML, CSS and plain JavaScript shipped in
  the package: no build step);
- ``GET /tree``: the tree's structure (node id, name, kind, children);
- ``GET /keys``: the running mission's state keys, every key it uses and the noisy ones
  (:mod:`rowpilot.trees.mission_keys`);
- ``GET /field``: in ``sim``, the field's plant lines, plants, obstacles and home;
- ``GET /events``: server-sent events, 10 a second: statuses, the nodes this
  tick visited, their feedback messages (the guards' reasons), key values,
  flags, the scan, the pose and the timeline of modules and states;
- ``POST /control`` with ``{"token": T, "flag": NAME}``, ``{"token": T,
  "stop": true|false}`` or ``{"token": T, "help": "resolved"}``: toggle a flag,
  hold or release the motors, answer a call for help. Without the token
  printed at start-up the page is read-only and a control gets 403.

This runs in the monitor process (:mod:`rowpilot.app.monitor.child`), never in
the control loop's: a control is a datagram to the tick, which applies it
between two ticks. Every resource a client can take is bounded
(:class:`WebLimits`): connections (the extra ones get 503 at once), event
streams, the time to send a request's headers and its body (a body shorter
than its ``Content-Length`` is a 400 when the time is up), header and body
sizes, and the time a slow reader may take to accept an update. The server
is Tornado's (one event loop, no thread per client): it enforces the header
and body bounds itself.
"""

from __future__ import annotations

import asyncio
import hashlib
import hmac
import json
import logging
import socket
from dataclasses import dataclass
from importlib import resources
from typing import Any, Callable

import numpy as np
import tornado.httpserver
import tornado.iostream
import tornado.netutil
import tornado.web

from rowpilot.core import keys
from rowpilot.core.values import FLAG_NAMES
from rowpilot.app.monitor.snapshot import Snapshot, plain
from rowpilot.app.monitor.views import TreeViews

log = logging.getLogger("rowpilot.app.monitor")

#: Seconds between two pushed updates (10 a second).
PUSH_EVERY = 0.1
#: Timeline entries kept (module and state changes).
TIMELINE_LEN = 500
TRAIL_LEN = 20_000
_STATUS = {1: "R", 2: "S", 3: "F"}
_STATIC = {"index.html": "text/html", "app.js": "text/javascript", "style.css": "text/css"}
_BUSY = b'{"error": "too many connections: try again"}'
_503 = (b"HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nContent-Length: %d\r\n"
        b"Connection: close\r\nRetry-After: 5\r\n\r\n%s" % (len(_BUSY), _BUSY))


@dataclass(frozen=True)
class WebLimits:
    """What any client can take of the monitor process (the defaults, in docs/safety.md)."""

    max_connections: int = 64  # open connections; the next one gets 503 and is closed
    max_event_streams: int = 32  # concurrent GET /events; beyond it 503
    header_timeout: float = 5.0  # s to send a request's line and headers (also an idle keep-alive's life)
    body_timeout: float = 5.0  # s to send the body its Content-Length announces; then 400
    max_header_bytes: int = 8192
    max_body_bytes: int = 4096
    write_timeout: float = 10.0  # s an event stream may take to accept one update; then it is closed
    max_lingering: int = 256  # refused connections held a moment so the 503 is read, not reset


def parse_address(spec: str) -> tuple[str, int]:
    """``PORT`` or ``HOST:PORT`` -> (host, port); 127.0.0.1 unless a host is given."""
    host, _, port = spec.rpartition(":")
    try:
        number = int(port)
    except ValueError:
        raise ValueError(f"--web {spec}: give PORT or HOST:PORT") from None
    if not 0 <= number <= 65535:
        raise ValueError(f"--web {spec}: port out of range")
    return host.strip("[]") or "127.0.0.1", number


def token_matches(given: Any, token: str) -> bool:
    """Constant-time comparison of any JSON value with the token: a non-string, any length, any character is safe."""
    if not isinstance(given, str):
        return False
    # Digests of the UTF-8 bytes (lone surrogates kept as they came): equal length, no exception, no timing.
    a = hashlib.sha256(given.encode("utf-8", "surrogatepass")).digest()
    b = hashlib.sha256(token.encode("utf-8", "surrogatepass")).digest()
    return hmac.compare_digest(a, b)


class PageFeed:
    """The page's state, made from the latest snapshot once per push and shared by every event stream."""

    def __init__(self, views: TreeViews, field: dict[str, Any] | None, latest: Callable[[], Snapshot | None],
                 can_resolve: bool = False) -> None:
        self.views = views
        self.field = field
        self.latest = latest
        self.can_resolve = can_resolve  # the run takes {"help": "resolved"}: the banner's button is live
        self.timeline: list[dict[str, Any]] = []
        self.trail: list[tuple[float, float]] = []
        self._seen_tick: tuple[int, int] | None = None
        self._base: bytes | None = None  # the state as JSON, without "trail"
        self._trail_sent = 0
        self.version = 0  # counts pushes, so a stream knows what it has sent
        self._changed = asyncio.Event()

    def retarget(self, views: TreeViews) -> None:
        self.views = views

    def update(self) -> None:
        """Take the latest snapshot, if a new one came, into the shared state (called every PUSH_EVERY)."""
        snap = self.latest()
        if snap is None or (snap.version, snap.tick) == self._seen_tick:
            return
        self._seen_tick = (snap.version, snap.tick)
        for entry in snap.changes:
            self.timeline.append({k: plain(v) for k, v in entry.items()})
        del self.timeline[:-TIMELINE_LEN]
        pose = snap.pose
        if pose is not None:
            pose = [float(v) for v in pose]
            if not self.trail or abs(self.trail[-1][0] - pose[0]) + abs(self.trail[-1][1] - pose[1]) > 0.05:
                self.trail.append((round(pose[0], 3), round(pose[1], 3)))
                if len(self.trail) > TRAIL_LEN:  # keep every other point of the oldest half
                    self.trail[: TRAIL_LEN // 2] = self.trail[: TRAIL_LEN // 2: 2]
                    self._trail_sent = 0
        board = {k: plain(v) for k, v in snap.blackboard.items() if k not in (keys.LIDAR_TABLE, keys.LIDAR_STAMPS)}
        table = snap.blackboard.get(keys.LIDAR_TABLE)
        codes = snap.codes
        state = {
            "tick": snap.tick,
            "clock": snap.clock,
            "statuses": {i: _STATUS[c] for i, c in enumerate(codes) if c in _STATUS},
            "visited": [i for i, c in enumerate(codes) if c],
            "feedback": {i: m for i, m in snap.feedback},
            "blackboard": board,
            "flags": board.get(keys.FLAGS, []),
            "flag_names": list(FLAG_NAMES),
            "held": snap.held,
            "help": board.get(keys.HELP),  # the call for help standing (/mission/help), the page's banner
            "can_resolve": self.can_resolve,
            "scan": None if table is None else np.asarray(table).tolist(),
            "pose": pose,
            "trail_len": len(self.trail),
            "tree_version": snap.version,
            "timeline": self.timeline[-50:],
        }
        self._base = json.dumps(state).encode()
        self.version += 1
        self._changed.set()
        self._changed = asyncio.Event()

    def message(self, trail_from: int) -> tuple[bytes, int]:
        """One event: the shared state plus the trail points from ``trail_from``; the next trail index."""
        if self._base is None:
            return b"data: {}\n\n", trail_from
        trail = self.trail[trail_from:] if trail_from <= len(self.trail) else self.trail
        return b'data: {"trail": ' + json.dumps(trail).encode() + b", " + self._base[1:] + b"\n\n", len(self.trail)

    async def changed(self) -> None:
        await self._changed.wait()


class BoundedHTTPServer(tornado.httpserver.HTTPServer):
    """Tornado's server with a cap on open connections: the one over it gets 503 and is closed."""

    max_connections = 64
    max_lingering = 256

    def initialize(self, *args: Any, **kwargs: Any) -> None:  # tornado's Configurable constructor
        super().initialize(*args, **kwargs)
        self.open_connections = 0
        self.refused = 0
        self._lingering = 0

    def handle_stream(self, stream: tornado.iostream.IOStream, address: tuple) -> None:
        if self.open_connections >= self.max_connections:
            self.refused += 1
            self._refuse(stream)
            return
        self.open_connections += 1
        super().handle_stream(stream, address)

    def on_close(self, server_conn: object) -> None:
        self.open_connections -= 1
        super().on_close(server_conn)

    def _refuse(self, stream: tornado.iostream.IOStream) -> None:
        try:
            stream.socket.send(_503)  # a few bytes into an empty socket buffer: never waits
            # Closed a moment later, not at once: a close with the request unread resets the connection,
            # and the client may never read its 503. Held for 1 s, and only so many at a time.
            stream.socket.shutdown(socket.SHUT_WR)
        except OSError:
            stream.close()
            return
        if self._lingering >= self.max_lingering:
            stream.close()
            return
        self._lingering += 1

        def done() -> None:
            self._lingering -= 1
            stream.close()

        asyncio.get_event_loop().call_later(1.0, done)


class WebApp:
    """The Tornado application: routes, the event streams and the controls (see the module docstring)."""

    def __init__(self, feed: PageFeed, token: str, send_control: Callable[[str, Any], bool],
                 controls: frozenset[str], limits: WebLimits = WebLimits()) -> None:
        self.feed = feed
        self.token = token
        self.send_control = send_control
        self.controls = controls  # which of flag, stop, help this run takes
        self.limits = limits
        self.streams = 0
        self.application = tornado.web.Application(
            [
                (r"/", _Static, {"app": self, "name": "index.html"}),
                (r"/index.html", _Static, {"app": self, "name": "index.html"}),
                (r"/static/([^/]+)", _Static, {"app": self}),
                (r"/tree", _Json, {"app": self, "what": "tree"}),
                (r"/field", _Json, {"app": self, "what": "field"}),
                (r"/keys", _Json, {"app": self, "what": "keys"}),
                (r"/events", _Events, {"app": self}),
                (r"/control", _Control, {"app": self}),
            ],
            default_handler_class=_NotFound,
            default_handler_args={"app": self},
            compress_response=False,
        )
        self.server: BoundedHTTPServer | None = None

    def listen(self, host: str, port: int) -> tuple[str, int]:
        """Bind and serve (in the running event loop); the address actually bound."""
        limits = self.limits
        server = BoundedHTTPServer(
            self.application,
            idle_connection_timeout=limits.header_timeout,  # Tornado's header timeout is this one
            body_timeout=limits.body_timeout + 1.0,  # a backstop: _Control answers 400 first
            max_header_size=limits.max_header_bytes,
            max_body_size=limits.max_body_bytes,
            max_buffer_size=max(limits.max_header_bytes, limits.max_body_bytes) * 4,
            no_keep_alive=False,
        )
        server.max_connections = limits.max_connections
        server.max_lingering = limits.max_lingering
        sockets = tornado.netutil.bind_sockets(port, host, backlog=128)
        server.add_sockets(sockets)
        self.server = server
        bound = sockets[0].getsockname()
        return bound[0], bound[1]

    def stop(self) -> None:
        if self.server is not None:
            self.server.stop()


class _Base(tornado.web.RequestHandler):
    def initialize(self, app: WebApp, **kwargs: Any) -> None:
        self.app = app

    def set_default_headers(self) -> None:
        self.set_header("Cache-Control", "no-store")
        self.clear_header("Server")

    def write_error(self, status_code: int, **kwargs: Any) -> None:
        self.set_header("Content-Type", "application/json")
        self.finish(json.dumps({"error": self._reason}))

    def json(self, code: int, obj: Any) -> None:
        self.set_status(code)
        self.set_header("Content-Type", "application/json")
        self.finish(json.dumps(obj))

    def log_exception(self, typ: Any, value: Any, tb: Any) -> None:  # one line, never a traceback on the robot's stderr
        if not isinstance(value, tornado.web.HTTPError):
            log.warning("web: %s: %s", type(value).__name__, value)


class _NotFound(_Base):
    def prepare(self) -> None:
        self.json(404, {"error": "not found"})


class _Static(_Base):
    def initialize(self, app: WebApp, name: str | None = None) -> None:  # type: ignore[override]
        self.app = app
        self.name = name

    def get(self, name: str | None = None) -> None:
        name = self.name or name
        if name not in _STATIC:
            return self.json(404, {"error": "not found"})
        body = resources.files("rowpilot.app.monitor").joinpath("static", name).read_bytes()
        self.set_header("Content-Type", _STATIC[name] + "; charset=utf-8")
        self.finish(body)


class _Json(_Base):
    def initialize(self, app: WebApp, what: str) -> None:  # type: ignore[override]
        self.app = app
        self.what = what

    def get(self) -> None:
        feed = self.app.feed
        self.json(200, feed.views.web_tree if self.what == "tree" else feed.views.keys if self.what == "keys" else feed.field)


class _Events(_Base):
    async def get(self) -> None:
        app = self.app
        if app.streams >= app.limits.max_event_streams:
            return self.json(503, {"error": f"at most {app.limits.max_event_streams} live views at once: try again"})
        app.streams += 1
        try:
            self.set_header("Content-Type", "text/event-stream")
            trail_from = 0
            while True:
                message, trail_from = app.feed.message(trail_from)
                self.write(message)
                # A reader that takes no more: closed after write_timeout, holding one message meanwhile.
                await asyncio.wait_for(self.flush(), app.limits.write_timeout)
                await app.feed.changed()
        except (tornado.iostream.StreamClosedError, asyncio.TimeoutError):
            stream = getattr(self.request.connection, "stream", None)
            if stream is not None:
                stream.close()  # a reader that stopped reading gives its place back
        finally:
            app.streams -= 1


@tornado.web.stream_request_body
class _Control(_Base):
    """``POST /control``: the body is read as it comes, and must be whole within ``body_timeout``."""

    def prepare(self) -> None:
        self.body = bytearray()
        if self.request.method != "POST":
            return self.json(405, {"error": "POST a JSON object"})
        self._timer = asyncio.get_event_loop().call_later(self.app.limits.body_timeout, self._too_slow)

    def _too_slow(self) -> None:
        if not self._finished:
            self.json(400, {"error": f"the body did not arrive within {self.app.limits.body_timeout:g} s"})

    def data_received(self, chunk: bytes) -> None:
        if not self._finished:
            self.body += chunk

    def on_finish(self) -> None:
        timer = getattr(self, "_timer", None)
        if timer is not None:
            timer.cancel()

    def post(self) -> None:
        if self._finished:
            return
        app = self.app
        try:
            body = json.loads(bytes(self.body) or b"{}")
        except ValueError:
            return self.json(400, {"error": "the body is a JSON object"})
        if not isinstance(body, dict):
            return self.json(400, {"error": "the body is a JSON object"})
        if not token_matches(body.get("token"), app.token):
            return self.json(403, {"error": "read-only: controls need the token printed at start-up"})
        kind = next((k for k in ("flag", "stop", "help") if k in body), None)
        if kind is None:
            return self.json(400, {"error": "give 'flag', 'stop' or 'help'"})
        if kind not in app.controls:
            return self.json(409, {"error": "this run cannot be steered (a replay plays what was recorded)"
                                   if not app.controls else f"this run takes no {kind!r} control"})
        value = body[kind]
        if kind == "flag" and value not in FLAG_NAMES:
            return self.json(400, {"error": f"unknown flag {str(value)[:40]!r}"})
        if kind == "stop":
            value = bool(value)
        if kind == "help" and value != "resolved":
            return self.json(400, {"error": "'help' takes \"resolved\""})
        if not app.send_control(kind, value):
            return self.json(503, {"error": "the robot is not taking controls this moment: try again"})
        self.json(200, {"ok": True})

    def get(self) -> None:
        self.json(405, {"error": "POST a JSON object"})
