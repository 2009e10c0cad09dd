"""Issue 18: nothing outside the control loop can delay a tick. ``rowpilot run --web --groot`` against ``sim serve``.

    .venv/bin/python benchmarks/safety.py            # the issue's figures: 3 phases of 70 s, load from 15 to 45 s
    .venv/bin/python benchmarks/safety.py --quick    # a smoke run: the watch phase only, 8 s, load from 2 to 5 s

Each phase runs ``rowpilot sim serve --wire-log W`` (the simulated robot on
pseudo-terminals, logging every frame its motor controller receives) and
``rowpilot run --web --groot --record C`` at 50 Hz against it, as a user
would, and measures from the capture's clocks (the tick intervals, the
``/faults/tick_late`` faults) and from the motor wire (the longest silence
between two frames while the robot drives):

1. ``quiet``: no client at all;
2. ``load``: from 15 to 45 s a separate process runs 150 SSE readers
   (``GET /events``, reconnecting a second after a 503), 200 half-open
   connections (a request line never finished, reopened when the server
   closes them) and one 64 MB Groot2 request, while a Groot2 poller asks
   for the statuses 10 times a second;
3. ``watch``: the same load with ``run --watch``; at 20 s a 50 MB tree file
   is saved over the mission (refused unread), at 30 s a valid edit of a
   subtree (swapped in).

The issue's bounds: no tick interval over 2.5 periods (50 ms), no
``tick_late`` fault, no gap over 150 ms on the motor wire. The table prints
the tick interval's p50/p99/max without and with the load, and the machine's
load average (figures taken on a busy machine are provisional).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import re
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

BIN = Path(sys.executable).parent
ROWPILOT = [str(BIN / "rowpilot")] if (BIN / "rowpilot").exists() else [sys.executable, "-m", "rowpilot"]
TREES = Path(__file__).resolve().parents[1] / "trees"
RATE = 50.0
TOKEN = "benchmark-token"


def free_port(pair: bool = False) -> int:
    while True:
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        if not pair or port >= 65534:
            return port
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port + 1))
                return port
            except OSError:
                continue


# -- the load: a process of its own, so it takes nothing of the benchmark's interpreter -------------------

async def _sse_reader(port: int, until: float, stats: dict[str, int]) -> None:
    while time.monotonic() < until:
        try:
            reader, writer = await asyncio.open_connection("127.0.0.1", port)
        except OSError:
            stats["refused"] += 1
            await asyncio.sleep(1.0)
            continue
        try:
            writer.write(b"GET /events HTTP/1.1\r\nHost: robot\r\nAccept: text/event-stream\r\n\r\n")
            head = await asyncio.wait_for(reader.readuntil(b"\r\n\r\n"), 5)
            if head.startswith(b"HTTP/1.1 200"):
                stats["streams"] += 1
                while time.monotonic() < until:
                    chunk = await asyncio.wait_for(reader.read(65536), max(until - time.monotonic(), 0.01))
                    if not chunk:
                        break
                    stats["bytes"] += len(chunk)
            else:
                stats["503" if b" 503 " in head[:20] else "other"] += 1
        except (asyncio.TimeoutError, asyncio.IncompleteReadError, OSError):
            stats["dropped"] += 1
        finally:
            writer.close()
        await asyncio.sleep(1.0)  # as a browser's EventSource waits before it reconnects


async def _half_open(port: int, until: float, stats: dict[str, int]) -> None:
    while time.monotonic() < until:
        try:
            reader, writer = await asyncio.open_connection("127.0.0.1", port)
        except OSError:
            await asyncio.sleep(0.5)
            continue
        try:
            writer.write(b"GET /events HTTP/1.1\r\nHost: ro")  # never finished
            stats["opened"] += 1
            data = await asyncio.wait_for(reader.read(4096), max(until - time.monotonic(), 0.01))
            stats["closed by the server" if not data else "answered"] += 1
        except (asyncio.TimeoutError, OSError):
            pass
        finally:
            writer.close()
        await asyncio.sleep(0.2)


def _groot_big(port: int, stats: dict[str, Any]) -> None:
    import zmq

    context = zmq.Context()
    sock = context.socket(zmq.REQ)
    sock.setsockopt(zmq.LINGER, 0)
    sock.connect(f"tcp://127.0.0.1:{port}")
    sock.send_multipart([bytes([2, ord("S"), 0, 0, 0, 0]), b"\0" * (64 << 20)])
    stats["groot 64 MB sent"] = 1
    time.sleep(3.0)
    sock.close()
    context.term()


def _groot_poller(port: int, until: float, stats: dict[str, Any]) -> None:
    import zmq

    context = zmq.Context()
    sock = None
    latencies: list[float] = []
    unanswered = 0
    while time.monotonic() < until:
        if sock is None:
            sock = context.socket(zmq.REQ)
            sock.setsockopt(zmq.LINGER, 0)
            sock.setsockopt(zmq.RCVTIMEO, 2000)
            sock.connect(f"tcp://127.0.0.1:{port}")
        start = time.monotonic()
        sock.send_multipart([bytes([2, ord("S"), 1, 0, 0, 0])])
        try:
            sock.recv_multipart()
            latencies.append(time.monotonic() - start)
        except zmq.Again:
            unanswered += 1
            sock.close()
            sock = None
        time.sleep(0.1)
    if sock is not None:
        sock.close()
    context.term()
    stats["groot polls answered"] = len(latencies)
    stats["groot polls unanswered"] = unanswered
    stats["groot poll max ms"] = round(max(latencies) * 1e3, 1) if latencies else None


def load_main(web: int, groot: int, start: float, end: float, readers: int, half_open: int) -> None:
    """The load process (``--load``): waits for ``start`` (time.monotonic()), loads until ``end``, prints JSON."""
    time.sleep(max(0.0, start - time.monotonic()))
    sse = {"streams": 0, "503": 0, "other": 0, "dropped": 0, "refused": 0, "bytes": 0}
    held = {"opened": 0, "closed by the server": 0, "answered": 0}
    groot_stats: dict[str, Any] = {}
    threads = [threading.Thread(target=_groot_big, args=(groot, groot_stats)),
               threading.Thread(target=_groot_poller, args=(groot, end, groot_stats))]
    for t in threads:
        t.start()

    async def everything() -> None:
        await asyncio.gather(*(_sse_reader(web, end, sse) for _ in range(readers)),
                             *(_half_open(web, end, held) for _ in range(half_open)))

    asyncio.run(everything())
    for t in threads:
        t.join()
    print(json.dumps({"window": [start, time.monotonic()], "sse": sse, "half_open": held, "groot": groot_stats}),
          flush=True)


# -- one phase ---------------------------------------------------------------------------------------------

@dataclass
class Phase:
    name: str
    intervals: list[float] = field(default_factory=list)  # s between consecutive ticks (capture clocks)
    in_window: list[float] = field(default_factory=list)
    late_faults: int = 0
    wire_gap: float = 0.0  # the longest silence on the motor wire while driving (s)
    wire_gap_window: float = 0.0
    load: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    loadavg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    worst_at: list[tuple[float, float]] = field(default_factory=list)  # (s after the first tick, interval)
    swaps: list[tuple[float, float]] = field(default_factory=list)  # (s after the first tick, longest interval +-0.5 s)

    def worst(self) -> float:
        return max(self.intervals) if self.intervals else float("nan")


def _percentile(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def _fat_tree(path: Path, size: int) -> None:
    """A valid tree file padded with a comment to ``size`` bytes (the loader must refuse it unread)."""
    text = (TREES / "field_mission.yaml").read_text()
    with path.open("w") as fh:
        fh.write(text)
        line = "#" + "x" * 1022 + "\n"
        for _ in range(size // len(line) + 1):
            fh.write(line)


def run_phase(name: str, work: Path, duration: float, window: tuple[float, float] | None, watch: bool = False,
              readers: int = 150, half_open: int = 200, echo: bool = False) -> Phase:
    """One phase (see the module docstring); ``window`` is (from, to) s after the first tick, None for no load."""
    phase = Phase(name)
    here = work / name
    here.mkdir(parents=True)
    trees = here / "trees"
    shutil.copytree(TREES, trees)
    tree = trees / "field_mission.yaml"
    links, capture, wire = here / "robot", here / "run.capture.jsonl", here / "wire.jsonl"
    serve = subprocess.Popen([*ROWPILOT, "sim", "serve", "--link-dir", str(links), "--wire-log", str(wire)],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, start_new_session=True)
    run = loader = None
    try:
        deadline = time.monotonic() + 60
        while not all((links / n).exists() for n in ("lidar", "motors", "flags")):
            if time.monotonic() > deadline or serve.poll() is not None:
                raise RuntimeError("sim serve did not start")
            time.sleep(0.1)
        web, groot = free_port(), free_port(pair=True)
        cmd = [*ROWPILOT, "run", str(tree), "--lidar", f"ascii:{links / 'lidar'}", "--motors", f"servo-bridge:{links / 'motors'}",
               "--flags", str(links / "flags"), "--rate", str(RATE), "--duration", str(duration), "--record", str(capture),
               "--web", str(web), "--groot", str(groot)] + (["--watch"] if watch else [])
        run = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               env=dict(os.environ, ROWPILOT_WEB_TOKEN=TOKEN), start_new_session=True)
        output: list[str] = []
        ready = threading.Event()

        def read_output() -> None:
            for line in run.stdout:
                output.append(line)
                if echo:
                    sys.stderr.write(f"  [{name}] {line}")
                if "running " in line:
                    ready.set()
            ready.set()

        reader = threading.Thread(target=read_output, daemon=True)
        reader.start()
        if not ready.wait(120) or run.poll() is not None:
            raise RuntimeError("rowpilot run did not start:\n" + "".join(output))
        t0 = time.monotonic()  # about the first tick (the capture's first clock is the exact one)
        if window is not None:
            loader = subprocess.Popen([sys.executable, __file__, "--load", str(web), str(groot), str(t0 + window[0]),
                                       str(t0 + window[1]), str(readers), str(half_open)],
                                      stdout=subprocess.PIPE, text=True, start_new_session=True)
        if watch:
            edits = [(min(20.0, duration * 0.3), "fat"), (min(30.0, duration * 0.45), "edit")]
            for at, what in edits:
                time.sleep(max(0.0, t0 + at - time.monotonic()))
                if what == "fat":
                    original = tree.read_text()
                    _fat_tree(tree, 50 << 20)  # saved over the mission: refused, the running tree goes on
                    time.sleep(2.0)
                    tree.write_text(original)  # put back (that is a save too: reloaded as it was)
                else:
                    picking = trees / "field_picking.yaml"
                    picking.write_text(picking.read_text() + "\n# an edit\n")
        run.wait(timeout=duration + 120)
        reader.join(timeout=10)
        phase.notes = [line.rstrip() for line in output if re.search(r"reload|overran|late|lost|stopp", line)]
        if loader is not None:
            out, _ = loader.communicate(timeout=120)
            phase.load = json.loads(out.strip().splitlines()[-1]) if out.strip() else {}
    finally:
        for proc in (loader, run):
            if proc is not None and proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
        if serve.poll() is None:
            os.killpg(serve.pid, signal.SIGINT)
        try:
            serve.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(serve.pid, signal.SIGKILL)
    phase.loadavg = os.getloadavg()
    _measure(phase, capture, wire)
    return phase


def _measure(phase: Phase, capture: Path, wire: Path) -> None:
    lines = [json.loads(x) for x in capture.read_text().splitlines() if x.strip()]
    clocks = [x["clock"] for x in lines]
    phase.late_faults = sum(1 for x in lines if "/faults/tick_late" in x.get("faults", ()))
    phase.intervals = [b - a for a, b in zip(clocks, clocks[1:])]
    phase.worst_at = sorted(((a - clocks[0], b - a) for a, b in zip(clocks, clocks[1:])), key=lambda x: -x[1])[:3]
    # A hot reload names the new tree on the capture line of its first tick: the intervals around each swap.
    swaps = [i for i, x in enumerate(lines) if "tree" in x and i > 0]
    phase.swaps = [(clocks[i] - clocks[0], max(b - a for a, b in zip(clocks[max(i - 25, 0):i + 25], clocks[max(i - 25, 0) + 1:i + 25])))
                   for i in swaps]
    start, end = phase.load.get("window", (None, None)) if phase.load else (None, None)
    if start is not None:
        phase.in_window = [b - a for a, b in zip(clocks, clocks[1:]) if start <= a <= end]
    # The motor wire from the first tick to the last (sim serve stamps each frame with the same monotonic clock):
    # before the first tick the robot is at rest (the tree's setup wrote it) while the monitor process starts.
    frames = [json.loads(x) for x in wire.read_text().splitlines() if x.strip()]
    during = [f["t"] for f in frames if clocks and clocks[0] <= f["t"] <= clocks[-1]]
    gaps = [(b - a, a) for a, b in zip(during, during[1:])]
    if gaps:
        phase.wire_gap = max(g for g, _ in gaps)
        if start is not None:
            phase.wire_gap_window = max((g for g, a in gaps if start <= a <= end), default=0.0)


def report(phases: list[Phase]) -> str:
    period = 1.0 / RATE

    def three(values: list[float]) -> str:
        if not values:
            return f"{'-':>21}"
        return f"{_percentile(values, .5) * 1e3:6.1f} {_percentile(values, .99) * 1e3:6.1f} {max(values) * 1e3:7.1f}"

    rows = [f"{'':<7} {'':>6} {'tick interval, all ticks':>24} {'in the load window':>21} {'':>9} {'motor-wire gap':>19}",
            f"{'phase':<7} {'ticks':>6} {'p50':>6} {'p99':>6} {'max ms':>7}    {'p50':>6} {'p99':>6} {'max ms':>7} "
            f"{'tick_late':>9} {'max ms':>8} {'(window)':>10} {'load avg':>16}"]
    for p in phases:
        window_gap = f"{p.wire_gap_window * 1e3:.1f}" if p.in_window else "-"
        rows.append(f"{p.name:<7} {len(p.intervals) + 1:>6} {three(p.intervals)}    {three(p.in_window)} {p.late_faults:>9} "
                    f"{p.wire_gap * 1e3:>8.1f} {window_gap:>10} {' '.join(f'{v:.1f}' for v in p.loadavg):>16}")
    rows.append(f"bounds: tick interval <= {2.5 * period * 1e3:.0f} ms, no tick_late, motor-wire gap <= 150 ms "
                f"(period {period * 1e3:.0f} ms; the host's keepalive is 100 ms; {os.cpu_count()} cores)")
    for p in phases:
        if p.worst_at:
            rows.append(f"{p.name}: the longest intervals began at " + ", ".join(f"{t:.1f} s ({v * 1e3:.0f} ms)"
                                                                           for t, v in p.worst_at) + " after the first tick")
        if p.swaps:
            rows.append(f"{p.name}: hot reloads swapped at " + ", ".join(f"{t:.1f} s (longest interval within 0.5 s: "
                                                                      f"{v * 1e3:.0f} ms)" for t, v in p.swaps))
        if p.load:
            rows.append(f"{p.name} load: {json.dumps({k: v for k, v in p.load.items() if k != 'window'})}")
        for note in p.notes[:6]:
            rows.append(f"{p.name} run said: {note}")
    return "\n".join(rows)


def verdict(p: Phase) -> list[str]:
    """What a phase broke of the issue's bounds (empty: none)."""
    broke = []
    if p.worst() > 2.5 / RATE:
        broke.append(f"{p.name}: a tick interval of {p.worst() * 1e3:.1f} ms")
    if p.late_faults:
        broke.append(f"{p.name}: {p.late_faults} tick_late faults")
    if p.wire_gap > 0.150:
        broke.append(f"{p.name}: the motor wire silent {p.wire_gap * 1e3:.0f} ms")
    return broke


def costs(quick: bool = False) -> list[str]:
    """What the tick pays for its monitors and for a hot reload, in the process (the field mission, simulated)."""
    import argparse as _argparse

    from rowpilot.app.monitor.attach import Monitors
    from rowpilot.app.monitor.channel import LatestSender, datagram_pair
    from rowpilot.app.monitor.publish import SnapshotPublisher
    from rowpilot.app.reload import commit_swap, plan_swap
    from rowpilot.app.sessions.sim import Simulation
    from rowpilot.core.yamlfile import preloaded, recorded
    from rowpilot.sim.field import DEFAULT_FIELD, load_field
    from rowpilot.trees import FIELD_MISSION, load_tree

    n = 300 if quick else 3000
    sim = Simulation(load_field(DEFAULT_FIELD), FIELD_MISSION, rate=RATE)
    a, b = datagram_pair()
    sender = LatestSender(a, b.dup())
    publisher = SnapshotPublisher(sim.runner, sender.send, clock=sim.clock, pose=lambda: sim.world.pose, every=1e9)
    sim.runner.after_tick.append(publisher)
    sim.run(30.0)  # into the field: a full blackboard, a scan, a pose
    runner = sim.runner
    out = []
    start = time.perf_counter()
    for _ in range(n):
        publisher(runner)  # the per-tick part: the timeline's state keys (not due: every=1e9)
    per_tick = (time.perf_counter() - start) / n
    samples = []
    for _ in range(n):
        start = time.perf_counter()
        publisher.publish(runner)
        samples.append(time.perf_counter() - start)
        b.recv(1 << 20)  # as the monitor process would take it
    size = len(publisher.encode(runner))
    out.append(f"snapshot, every tick (state keys, visited nodes): {per_tick * 1e6:.2f} us")
    out.append(f"snapshot, published (at most 20 a second): median {_percentile(samples, .5) * 1e6:.1f} us, "
               f"p99 {_percentile(samples, .99) * 1e6:.1f} us, {size:,} bytes; at 50 Hz a tick pays "
               f"{(per_tick + _percentile(samples, .5) * 20 / RATE) * 1e6:.1f} us on average")
    # A hot reload: what the preparation thread builds, and what the tick commits between two ticks.
    with recorded() as parsed:
        load_tree(FIELD_MISSION)
    builds, commits = [], []
    for _ in range(3 if quick else 10):
        start = time.perf_counter()
        with preloaded(parsed):
            loaded = load_tree(FIELD_MISSION)
        plan = plan_swap(runner.root, loaded)
        builds.append(time.perf_counter() - start)
        start = time.perf_counter()
        commit_swap(runner, plan, compile_engine=False)
        commits.append(time.perf_counter() - start)
        sim.run(0.2)
    out.append(f"hot reload: built on the preparation thread in {_percentile(builds, .5) * 1e3:.1f} ms (median); "
               f"committed between two ticks in {_percentile(commits, .5) * 1e3:.2f} ms (median), "
               f"{max(commits) * 1e3:.2f} ms (max)")
    # How late the tick thread wakes for its slot (a 50 Hz loop of sleeps, no tree) while a tree is built beside
    # it: alone; with the preparation thread running freely; in the ticks' idle time only (IdleSlices, as run does).
    import threading as _threading

    from rowpilot.app.reload import PREPARE_SWITCH_INTERVAL, IdleSlices

    def lateness(mode: str) -> list[float]:
        done = _threading.Event()
        slices = IdleSlices() if mode == "sliced" else None

        def build() -> None:
            if slices is not None:
                sys.setprofile(slices.hook)
            for _ in range(3 if quick else 10):
                with preloaded(parsed):
                    plan_swap(runner.root, load_tree(FIELD_MISSION))
            sys.setprofile(None)
            done.set()

        late: list[float] = []
        previous = sys.getswitchinterval()
        period, slot = 1.0 / RATE, time.monotonic() + 1.0 / RATE
        if slices is not None:
            slices.grant(slot)
        if mode != "alone":
            sys.setswitchinterval(PREPARE_SWITCH_INTERVAL)
            worker = _threading.Thread(target=build)
            worker.start()
        while len(late) < (50 if quick else 250) and not (mode != "alone" and done.is_set()):
            time.sleep(max(0.0, slot - time.monotonic()))
            late.append(time.monotonic() - slot)
            slot = max(slot + period, time.monotonic())
            if slices is not None:
                slices.grant(slot)  # after the tick: until shortly before the next one
        if mode != "alone":
            if slices is not None:
                slices.release()
            worker.join()
        sys.setswitchinterval(previous)
        return late

    for mode in ("alone", "free", "sliced"):
        late = lateness(mode)
        what = {"alone": "no reload", "free": "a build on a free thread", "sliced": "a build in the idle time"}[mode]
        out.append(f"50 Hz slots, {what}: woke late by p50 {_percentile(late, .5) * 1e3:.2f} ms, "
                   f"p99 {_percentile(late, .99) * 1e3:.2f} ms, max {max(late) * 1e3:.2f} ms ({len(late)} slots)")
    sender.close()
    # The monitor process: from Monitors() to its ports bound, and its memory.
    from rowpilot.app.runner import Runner
    from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags

    starts, rss = [], []
    for _ in range(1 if quick else 3):
        r = Runner(FIELD_MISSION, {"lidar": BufferSource(), "flags": StaticFlags(), "motors": RecordingSink(),
                                   "clock": time.monotonic})
        start = time.perf_counter()
        monitors = Monitors(_argparse.Namespace(web=str(free_port()), groot=free_port(pair=True)), r,
                            out=open(os.devnull, "w"))
        starts.append(time.perf_counter() - start)
        with open(f"/proc/{monitors.process.pid}/status") as fh:
            rss += [int(line.split()[1]) / 1024 for line in fh if line.startswith("VmRSS:")]
        monitors.close()
    out.append(f"monitor process: ready {_percentile(starts, .5):.2f} s after Monitors() (median), RSS {max(rss):.0f} MB")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="the watch phase, 8 s, load from 2 to 5 s (a smoke run)")
    ap.add_argument("--duration", type=float, default=70.0)
    ap.add_argument("--window", type=float, nargs=2, default=(15.0, 45.0), metavar=("FROM", "TO"))
    ap.add_argument("--phases", help="which phases (comma-separated; '' for none): quiet,load,watch (--quick: watch, "
                                     "the load and the reload together)")
    ap.add_argument("--echo", action="store_true", help="show what rowpilot run prints")
    ap.add_argument("--load", nargs=6, help=argparse.SUPPRESS)  # the load process
    args = ap.parse_args()
    if args.load:
        web, groot, start, end, readers, half = args.load
        load_main(int(web), int(groot), float(start), float(end), int(readers), int(half))
        return 0
    signal.signal(signal.SIGTERM, signal.default_int_handler)  # a SIGTERM ends the phases' processes too
    duration, window = (8.0, (2.0, 5.0)) if args.quick else (args.duration, tuple(args.window))
    if args.phases is None:
        args.phases = "watch" if args.quick else "quiet,load,watch"
    print(f"benchmarks/safety.py: rowpilot run --web --groot at {RATE:g} Hz against sim serve, {duration:g} s a phase, "
          f"load from {window[0]:g} to {window[1]:g} s; load average at start {' '.join(f'{v:.2f}' for v in os.getloadavg())}",
          flush=True)
    for line in costs(args.quick):
        print(f"  {line}", flush=True)
    phases = []
    with tempfile.TemporaryDirectory(prefix="rowpilot-safety-") as tmp:
        for name in filter(None, args.phases.split(",")):
            phases.append(run_phase(name, Path(tmp), duration, None if name == "quiet" else window,
                                    watch=name == "watch", echo=args.echo))
            print(f"  {name}: done (load average {' '.join(f'{v:.2f}' for v in os.getloadavg())})", flush=True)
    print(report(phases))
    broke = [b for p in phases for b in verdict(p)]
    print("within the issue's bounds" if not broke else "OUT OF BOUNDS: " + "; ".join(broke))
    return 0


if __name__ == "__main__":
    sys.exit(main())
