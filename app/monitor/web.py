"""``--web [HOST:]PORT``: a page served by the robot itself, pushed live over server-sent events.

Routes:

- ``GET /``, ``/static/*``: the page (HTML, CSS and plain JavaScript shipped in
  the package: no build step);
- ``GET /tree``: the tree's structure, once (node id, name, kind, children);
- ``GET /field``: in ``sim``, the field's plant lines, plants, obstacles and home;
- ``GET /events``: server-sent events, 10 a second: statuses, the nodes this
  tick visited, their feedback messages (the guards' reasons), key values,
  flags, the scan, the pose and the timeline of modules and states;
- ``POST /control`` with ``{"token": T, "flag": NAME}``, ``{"token": T,
  "stop": true|false}`` or ``{"token": T, "resolved": true}``: toggle a flag,
  hold or release the motors, answer the call for help standing (the banner
  the page shows while ``/mission/help`` is raised). Without the token printed
  at start-up the page is read-only and a control gets 403.

The server is the standard library's ``ThreadingHTTPServer``: server-sent
events need nothing more than a long response, and the robot's tick loop stays
the only thread that touches the tree (controls are queued for it and applied
between ticks by :meth:`WebServer.apply_controls`).
"""

from __future__ import annotations

import hmac
import json
import logging
import queue
import secrets
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Any, Callable

import numpy as np
import py_trees

from rowpilot.core import keys
from rowpilot.core.values import FLAG_NAMES
from rowpilot.app.monitor.snapshot import SnapshotTaker

log = logging.getLogger("rowpilot.app.monitor")

#: Seconds between two pushed updates (10 a second).
PUSH_EVERY = 0.1
#: Timeline entries kept (module and state changes).
TIMELINE_LEN = 500
_STATUS = {
    py_trees.common.Status.RUNNING: "R",
    py_trees.common.Status.SUCCESS: "S",
    py_trees.common.Status.FAILURE: "F",
    py_trees.common.Status.INVALID: "-",
}
_STATIC = {"index.html": "text/html", "app.js": "text/javascript", "style.css": "text/css"}


def parse_address(spec: str) -> tuple[str, int]:
    """``PORT`` or ``HOST:PORT`` -> (host, port); 127.0.0.1 unless a host is given."""
    host, _, port = spec.rpartition(":")
    try:
        number = int(port)
    except ValueError:
        raise ValueError(f"--web {spec}: give PORT or HOST:PORT") from None
    if not 0 <= number <= 65535:
        raise ValueError(f"--web {spec}: port out of range")
    return host or "127.0.0.1", number


def tree_json(root: py_trees.behaviour.Behaviour) -> tuple[dict[str, Any], dict[int, int]]:
    """The tree as nested dicts with small ids, and id(node) -> that id."""
    ids: dict[int, int] = {}

    def node(n: py_trees.behaviour.Behaviour) -> dict[str, Any]:
        ids[id(n)] = len(ids)
        origin = getattr(n, "rowpilot_leaf", None)
        kind = origin.type if origin is not None else type(n).__name__
        if isinstance(n, (py_trees.composites.Sequence, py_trees.composites.Selector)) and not n.memory:
            kind += " (reactive)"
        out: dict[str, Any] = {"id": ids[id(n)], "name": n.name, "kind": kind}
        if getattr(n, "rowpilot_subtrees", None):
            out["subtree"] = n.rowpilot_subtrees[-1].id
        if n.children:
            out["children"] = [node(c) for c in n.children]
        return out

    return node(root), ids


class WebServer:
    """The page, its live feed and its controls, for one runner."""

    def __init__(
        self,
        snapshots: SnapshotTaker,
        host: str = "127.0.0.1",
        port: int = 8080,
        field: dict[str, Any] | None = None,
        pose: Callable[[], tuple[float, float, float] | None] | None = None,
        on_flag: Callable[[str], None] | None = None,
        on_stop: Callable[[bool], None] | None = None,
        token: str | None = None,
        on_resolve: Callable[[], None] | None = None,
    ) -> None:
        self.snapshots = snapshots
        self.tree, self.ids = tree_json(snapshots.root)
        self.field = field
        self.pose = pose
        self.on_flag = on_flag
        self.on_stop = on_stop
        self.on_resolve = on_resolve
        self.token = token or secrets.token_urlsafe(12)
        self.controls: queue.Queue[tuple[str, Any]] = queue.Queue()
        self.held = False
        self.timeline: list[dict[str, Any]] = []
        self._last_states: dict[str, Any] = {}
        self.trail: list[tuple[float, float]] = []
        self._lock = threading.Lock()
        self._state: dict[str, Any] = {}
        self._httpd = ThreadingHTTPServer((host, port), self._handler())
        self._httpd.daemon_threads = True
        self.host, self.port = self._httpd.server_address[:2]
        self._thread = threading.Thread(target=self._httpd.serve_forever, name="web", daemon=True)
        snapshots.after.append(self._after_snapshot)

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}/"

    def retarget(self) -> None:
        """The tree was swapped (hot reload): the page fetches /tree again when ``tree_version`` changes."""
        self.tree, self.ids = tree_json(self.snapshots.root)

    def start(self) -> "WebServer":
        self._thread.start()
        return self

    def close(self) -> None:
        self._httpd.shutdown()
        self._httpd.server_close()

    # -- the tick thread ---------------------------------------------------
    def apply_controls(self) -> None:
        """Apply the queued flag toggles and stops (called between ticks, in the tick thread)."""
        while True:
            try:
                what, value = self.controls.get_nowait()
            except queue.Empty:
                return
            if what == "flag" and self.on_flag is not None:
                self.on_flag(value)
            elif what == "stop" and self.on_stop is not None:
                self.held = bool(value)
                self.on_stop(self.held)
            elif what == "resolved" and self.on_resolve is not None:
                self.on_resolve()

    def _after_snapshot(self) -> None:
        """Build the state the page is sent (in the tick thread, right after the snapshot)."""
        snap = self.snapshots.latest
        board = snap.blackboard
        states = {k: board.get(k) for k in (keys.MODULE, *self.snapshots.keys.states) if k in board}
        if states != self._last_states:
            entry = {"tick": snap.tick, "clock": snap.clock, **{k: v for k, v in states.items() if self._last_states.get(k) != v}}
            self._last_states = states
            self.timeline.append(entry)
            del self.timeline[:-TIMELINE_LEN]
        pose = self.pose() if self.pose is not None else None
        if pose is not None and (not self.trail or abs(self.trail[-1][0] - pose[0]) + abs(self.trail[-1][1] - pose[1]) > 0.05):
            self.trail.append((round(pose[0], 3), round(pose[1], 3)))
        ids = self.ids
        statuses = {ids[n]: _STATUS[s] for n, s in snap.statuses.items() if n in ids}
        feedback = {ids[id(n)]: n.feedback_message for n in self.snapshots.nodes if n.feedback_message and id(n) in ids}
        table = snap.arrays.get(keys.LIDAR_TABLE)
        state = {
            "tick": snap.tick,
            "clock": snap.clock,
            "statuses": statuses,
            "visited": sorted(ids[n] for n in snap.visited if n in ids),
            "feedback": feedback,
            "blackboard": board,
            "flags": board.get(keys.FLAGS, []),
            "flag_names": list(FLAG_NAMES),
            "held": self.held,
            "help": board.get(keys.HELP),
            "can_resolve": self.on_resolve is not None,
            "scan": None if table is None else np.asarray(table).tolist(),
            "pose": pose,
            "trail_len": len(self.trail),
            "tree_version": self.snapshots.version,
        }
        with self._lock:
            self._state = state

    def state(self, trail_from: int = 0) -> dict[str, Any]:
        with self._lock:
            state = dict(self._state)
        state["trail"] = self.trail[trail_from:]
        state["timeline"] = self.timeline[-50:]
        return state

    # -- HTTP --------------------------------------------------------------
    def _handler(self) -> type[BaseHTTPRequestHandler]:
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, fmt: str, *args: Any) -> None:  # the robot's log is not a web log
                log.debug("web: " + fmt, *args)

            def _send(self, code: int, body: bytes, ctype: str = "application/json") -> None:
                self.send_response(code)
                self.send_header("Content-Type", ctype)
                self.send_header("Content-Length", str(len(body)))
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                self.wfile.write(body)

            def _json(self, code: int, obj: Any) -> None:
                self._send(code, json.dumps(obj).encode())

            def do_GET(self) -> None:  # noqa: N802 - http.server's name
                path = self.path.split("?", 1)[0]
                if path in ("/", "/index.html"):
                    return self._static("index.html")
                if path.startswith("/static/"):
                    return self._static(path[len("/static/"):])
                if path == "/tree":
                    return self._json(200, server.tree)
                if path == "/keys":  # the running mission's state keys and the keys it uses
                    return self._json(200, server.snapshots.keys.to_json())
                if path == "/field":
                    return self._json(200, server.field)
                if path == "/events":
                    return self._events()
                self._json(404, {"error": "not found"})

            def _static(self, name: str) -> None:
                if name not in _STATIC:
                    return self._json(404, {"error": "not found"})
                body = resources.files("rowpilot.app.monitor").joinpath("static", name).read_bytes()
                self._send(200, body, _STATIC[name] + "; charset=utf-8")

            def _events(self) -> None:
                self.send_response(200)
                self.send_header("Content-Type", "text/event-stream")
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                trail_from = 0
                try:
                    while True:
                        state = server.state(trail_from)
                        trail_from += len(state["trail"])
                        self.wfile.write(b"data: " + json.dumps(state).encode() + b"\n\n")
                        self.wfile.flush()
                        time.sleep(PUSH_EVERY)
                except (BrokenPipeError, ConnectionResetError):
                    return

            def do_POST(self) -> None:  # noqa: N802
                if self.path != "/control":
                    return self._json(404, {"error": "not found"})
                try:
                    length = min(int(self.headers.get("Content-Length", "0")), 4096)
                    body = json.loads(self.rfile.read(length) or b"{}")
                except (ValueError, json.JSONDecodeError):
                    return self._json(400, {"error": "the body is a JSON object"})
                if not isinstance(body, dict):
                    return self._json(400, {"error": "the body is a JSON object"})
                token = body.get("token")
                if not isinstance(token, str) or not hmac.compare_digest(token, server.token):
                    return self._json(403, {"error": "read-only: controls need the token printed at start-up"})
                if (("flag" in body and server.on_flag is None) or ("stop" in body and server.on_stop is None)
                        or ("resolved" in body and server.on_resolve is None)):
                    return self._json(409, {"error": "this run cannot be steered (a replay plays what was recorded)"})
                if "flag" in body:
                    if body["flag"] not in FLAG_NAMES:
                        return self._json(400, {"error": f"unknown flag {body['flag']!r}"})
                    server.controls.put(("flag", body["flag"]))
                elif "stop" in body:
                    server.controls.put(("stop", bool(body["stop"])))
                elif "resolved" in body:
                    if body["resolved"] is not True:
                        return self._json(400, {"error": "'resolved' is true (the call for help is answered)"})
                    server.controls.put(("resolved", True))
                else:
                    return self._json(400, {"error": "give 'flag', 'stop' or 'resolved'"})
                self._json(200, {"ok": True})

        return Handler
