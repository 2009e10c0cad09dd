"""Hardware-path figures: decoder throughput, tick timing over real ptys, and stop latency on faults.

    .venv/bin/python benchmarks/hardware.py [--trials N]

Everything runs against the device emulators on pseudo-terminals (no hardware
needed). Stop latency is measured from the moment a fault becomes detectable
(LIDAR pty closed; or 0.5 s after the LIDAR's last packet) to the moment the
servo-bridge emulator, polling every millisecond, has the stop line.

When the host dies (issue 7) nothing of rowpilot runs, so the figure is how
long the emulated controller's own watchdog takes: from the SIGKILL or
SIGSTOP of a ``rowpilot run`` subprocess (or the motor pty's unplug) to the
moment the emulated motor outputs are zero. The socket:// case is a LIDAR
served over TCP whose peer closes the connection.

For the
LIDAR cases of issue 7 (``--only-lidar-faults`` runs just those) it is
measured from the moment the data goes bad: a stuck encoder, half a turn, the
sensor going silent; random bytes count the drive frames (there must be none),
and SIGSTOP/SIGCONT times the stop and the first drive after SIGCONT.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from rowpilot.app.cli import main
from rowpilot.hardware.emulators import (AsciiLidarDevice, DeviceThread, Emulator, LineNoise, RplidarDevice, SabertoothDevice,
                                        SabertoothSimpleDevice, ServoBridgeDevice, SpinningScan)
from rowpilot.hardware.socket_device import serve_on_socket
from rowpilot.trees import DEMO, MISSION
from rowpilot.core.wire import flag_line
from rowpilot.core.wire import rplidar as rp


def wall(angle: int) -> int:
    return 450 if 60 <= angle <= 120 or 240 <= angle <= 300 else 2500


def decoder_throughput() -> None:
    rng = random.Random(0)
    samples = b"".join(rp.encode_sample(i % 360, rng.randrange(150, 6000)) for i in range(36000))
    chunks = [samples[i : i + 512] for i in range(0, len(samples), 512)]
    for label, data in (("clean", chunks), ("noise in 5% of chunks", [c[:-1] + bytes((rng.randrange(256),)) if rng.random() < 0.05 else c for c in chunks])):
        d = rp.ScanDecoder()
        t = time.perf_counter()
        n = sum(len(d.feed(c)) for c in data)
        dt = time.perf_counter() - t
        print(f"rplidar ScanDecoder ({label}): {n / dt / 1e3:8.0f} k samples/s ({dt / n * 1e6:.2f} us/sample; an A1 sends 2-4 k/s, an A2 8 k/s)")
        d = rp.ScanDecoder()
        t = time.perf_counter()
        n = sum(len(d.feed_proven(c, i * 0.02)[0]) for i, c in enumerate(data))
        dt = time.perf_counter() - t
        print(f"  the same with the scan proof (feed_proven): {n / dt / 1e3:8.0f} k samples/s")
    lines = b"".join(flag_line.encode(["armBusy", "batteryLow"]) for _ in range(20000))
    d = flag_line.FlagLineDecoder()
    t = time.perf_counter()
    d.feed(lines)
    dt = time.perf_counter() - t
    print(f"flag line decoder: {20000 / dt / 1e3:8.0f} k lines/s")


def _run(args: list[str]) -> int:
    logging.disable(logging.CRITICAL)
    try:
        return main(args)
    finally:
        logging.disable(logging.NOTSET)


def tick_timing(rate: float, protocol: str) -> None:
    scan = SpinningScan(wall, rate=3600 if protocol == "ascii" else 4000)
    lidar = AsciiLidarDevice(scan) if protocol == "ascii" else RplidarDevice(scan)
    motors = ServoBridgeDevice()
    with tempfile.TemporaryDirectory() as tmp, DeviceThread(lidar, motors):
        capture = Path(tmp) / "c.jsonl"
        _run(["run", str(DEMO), "--lidar", f"{protocol}:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--rate", str(rate), "--duration", "4", "--record", str(capture)])
        clocks = [json.loads(x)["clock"] for x in capture.read_text().splitlines()]
    gaps = [(b - a) * 1e3 for a, b in zip(clocks, clocks[1:])]
    period = 1e3 / rate
    print(f"tick period at {rate:g} Hz ({protocol} + servo-bridge, ptys): mean {statistics.mean(gaps):.2f} ms, "
          f"stdev {statistics.pstdev(gaps):.2f} ms, worst {max(gaps):.2f} ms (nominal {period:.1f} ms), {len(clocks)} ticks")


def stop_latency(kind: str, trials: int, rate: float) -> list[float]:
    out = []
    for _ in range(trials):
        with tempfile.TemporaryDirectory() as tmp:
            lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600), link=Path(tmp) / "lidar")
            motors = ServoBridgeDevice()
            with DeviceThread(lidar, motors):
                mark: dict[str, float] = {}

                def fault() -> None:
                    if kind == "unplug":
                        mark["t"] = time.monotonic()
                        lidar.unplug()
                    else:
                        lidar.silent = True
                        mark["t"] = time.monotonic()  # stale once a feeler window's angles are 0.5 s old

                timer = threading.Timer(1.0 + random.random() * 0.05, fault)
                timer.start()
                _run(["run", str(DEMO), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--rate", str(rate), "--duration", "2.0"])
                stops = [e.t for e in motors.events if e.why == "stop" and e.t >= mark["t"]]
                out.append((stops[0] - mark["t"]) * 1e3)
    bound = "bound 100 ms" if kind == "unplug" else "from the last packet; bound 0.5 s + 100 ms"
    print(f"stop latency, LIDAR {kind:7s} at {rate:g} Hz: median {statistics.median(out):5.1f} ms, worst {max(out):5.1f} ms over {trials} runs ({bound})")
    return out


def tree_failed_latency(arrangement: str, trials: int, rate: float) -> list[float]:
    """From the start of the first tick in which no module ran to the stop on the wire.

    The trees are tests/data/trees/: Picking with no TURNING branch, driven to a
    row end (the scan turns open) so that no module runs. ``shipped`` is the
    shipped missions' arrangement (their fallback raises the fault, MotorsOut
    stops); ``bare`` has no fallback (the runner's check after the tick stops).
    """
    trees = Path(__file__).resolve().parents[1] / "tests" / "data" / "trees"
    tree = trees / ("mission_straight_only.yaml" if arrangement == "shipped" else "bare_mission.yaml")
    out: list[float] = []
    already = 0
    for _ in range(trials):
        with tempfile.TemporaryDirectory() as tmp:
            scene = {"open": False}
            lidar = AsciiLidarDevice(SpinningScan(lambda a: 2500 if scene["open"] else wall(a), rate=3600))
            motors = ServoBridgeDevice()
            with DeviceThread(lidar, motors):
                timer = threading.Timer(1.0 + random.random() * 0.05, lambda: scene.update(open=True))
                timer.start()
                capture = Path(tmp) / "c.jsonl"
                _run(["run", str(tree), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}",
                      "--rate", str(rate), "--duration", "2.0", "--record", str(capture)])
                lines = [json.loads(x) for x in capture.read_text().splitlines()]
                failed = next(x["clock"] for x in lines if "/faults/tree_failed" in x.get("faults", []))
                before = [e for e in motors.events if e.t < failed]
                if before and (before[-1].left, before[-1].right) == (90, 90):
                    already += 1  # stopped for another reason (the LIDAR's freshness) when the tree failed
                    continue
                stops = [e.t for e in motors.events if (e.left, e.right) == (90, 90) and e.t >= failed]
                out.append((stops[0] - failed) * 1e3)
    if not out:  # every run had stopped already (a late LIDAR turn under load): nothing to time
        print(f"stop latency, no module ran ({arrangement}) at {rate:g} Hz: not measured, all {already} runs "
              "had already stopped for another reason when the tree failed")
        return out
    print(f"stop latency, no module ran ({arrangement}) at {rate:g} Hz: median {statistics.median(out):5.1f} ms, "
          f"worst {max(out):5.1f} ms over {len(out)} runs, from the failing tick's start"
          + (f" ({already} more runs already stopped)" if already else ""))

CONTROLLERS = {"servo-bridge": ServoBridgeDevice, "sabertooth": SabertoothDevice, "sabertooth-simple": SabertoothSimpleDevice}


def _driving(device: Emulator) -> bool:
    if isinstance(device, ServoBridgeDevice):
        return (device.left, device.right) == (70, 70)
    if isinstance(device, SabertoothSimpleDevice):
        return device.speed == {1: 14, 2: 14}
    return device.speed == {1: 28, 2: 28}  # type: ignore[attr-defined]


def _stopped_at(device: Emulator, after: float) -> float | None:
    """When the emulated outputs first went to zero after driving at ``after`` (poll stamps can precede it by a poll)."""
    events = device.events  # type: ignore[attr-defined]
    zero = (lambda e: (e.left, e.right) == (90, 90)) if isinstance(device, ServoBridgeDevice) else (lambda e: e.m1 == e.m2 == 0)
    driving = [i for i, e in enumerate(events) if e.t < after and not zero(e)]
    if not driving:
        return None
    later = [e.t for e in events[driving[-1] + 1 :] if zero(e)]
    return later[0] if later else None


def _wait(condition, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.002)
    return bool(condition())


def _summary(label: str, out: list[float | None], bound: str, watched: str = "2 s") -> None:
    stopped = [x for x in out if x is not None]
    never = len(out) - len(stopped)
    if stopped:
        print(f"{label}: median {statistics.median(stopped):5.1f} ms, worst {max(stopped):5.1f} ms over {len(stopped)} runs ({bound})"
              + (f"; never stopped in {never}" if never else ""))
    else:
        print(f"{label}: never stopped ({never} of {never} runs still driving {watched} later)")


def host_death(kind: str, sig: signal.Signals, trials: int) -> list[float | None]:
    """SIGKILL or SIGSTOP of a ``rowpilot run`` subprocess while it drives: ms until the controller's outputs are zero."""
    out: list[float | None] = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(trials):
            lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
            motors = CONTROLLERS[kind]()
            with DeviceThread(lidar, motors):
                proc = subprocess.Popen([sys.executable, "-m", "rowpilot", "run", str(DEMO), "--lidar", f"ascii:{lidar.path}", "--motors", f"{kind}:{motors.path}"],
                                        stderr=subprocess.DEVNULL)
                try:
                    if not _wait(lambda: _driving(motors), 20):
                        raise SystemExit(f"{kind}: the run never drove")
                    time.sleep(0.3 + random.random() * 0.1)  # keepalives flowing, a random phase
                    killed = time.monotonic()
                    os.kill(proc.pid, sig)
                    _wait(lambda: _stopped_at(motors, killed) is not None, 2.0)
                    stop = _stopped_at(motors, killed)
                    out.append(None if stop is None else (stop - killed) * 1e3)
                finally:
                    proc.kill()
                    proc.wait()
    _summary(f"wheels stop after {sig.name:7s} of run, {kind:17s}", out, "bound 600 ms", "2 s")
    return out


def motor_unplug(kind: str, trials: int) -> list[float | None]:
    """The motor port's pty closed while driving (a pulled cable): ms until the controller's outputs are zero."""
    out: list[float | None] = []
    for _ in range(trials):
        with tempfile.TemporaryDirectory() as tmp:
            lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600))
            motors = CONTROLLERS[kind](Path(tmp) / "motors")
            with DeviceThread(lidar, motors):
                mark: dict[str, float] = {}

                def unplug() -> None:
                    if not _wait(lambda: _driving(motors), 10):
                        return
                    time.sleep(0.2 + random.random() * 0.1)  # keepalives flowing, a random phase
                    mark["t"] = time.monotonic()
                    motors.unplug()

                timer = threading.Timer(0.0, unplug)
                timer.start()
                _run(["run", str(DEMO), "--lidar", f"ascii:{lidar.path}", "--motors", f"{kind}:{motors.path}", "--duration", "4.0"])
                ended = time.monotonic()
                timer.join()
                if "t" not in mark or mark["t"] > ended - 1.0:  # the run started driving too late to see 1 s of the pulled cable
                    print(f"  {kind}: a run that drove only near its end was not counted")
                    continue
                stop = _stopped_at(motors, mark["t"])
                out.append(None if stop is None or stop - mark["t"] > 1.0 else (stop - mark["t"]) * 1e3)
                if out[-1] is None and kind != "sabertooth-simple":  # say what the controller saw
                    seen = [(round(e.t - mark["t"], 3), *[v for k, v in vars(e).items() if k not in ("t",)]) for e in motors.events[-4:]]  # type: ignore[attr-defined]
                    print(f"  {kind}: no stop within 1 s of the unplug; last events (s after the unplug): {seen}")
    _summary(f"wheels stop after the motor cable is pulled, {kind:17s}", out, "bound 600 ms", "1 s")
    return out


def socket_peer_close(trials: int, rate: float) -> list[float]:
    """A socket:// LIDAR whose peer closes the connection: ms until the stop is on the motor wire."""
    out = []
    for _ in range(trials):
        lidar = serve_on_socket(AsciiLidarDevice(SpinningScan(wall, rate=3600)))
        motors = ServoBridgeDevice()
        with DeviceThread(lidar, motors):
            mark: dict[str, float] = {}

            def hang_up() -> None:
                mark["t"] = time.monotonic()
                lidar.pty.hang_up()

            timer = threading.Timer(1.0 + random.random() * 0.05, hang_up)
            timer.start()
            _run(["run", str(DEMO), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--rate", str(rate), "--duration", "2.0"])
            stop = _stopped_at(motors, mark["t"])
            out.append((stop - mark["t"]) * 1e3 if stop is not None else float("inf"))
    print(f"stop latency, socket:// LIDAR peer closes at {rate:g} Hz: median {statistics.median(out):5.1f} ms, worst {max(out):5.1f} ms over {trials} runs (bound 100 ms; 314 ms before issue 7)")
    return out


REST = {(90, 90), (95, 95)}


def _drives(motors: ServoBridgeDevice, after: float) -> list[float]:
    return [t for t, c in motors.lines if not c.hello and not c.stop and (c.left, c.right) not in REST and t >= after]


def _stops(motors: ServoBridgeDevice, after: float) -> list[float]:
    return [t for t, c in motors.lines if c.stop and t >= after]


def _figure(label: str, values: list[float], bound: str) -> None:
    print(f"{label}: median {statistics.median(values):5.1f} ms, worst {max(values):5.1f} ms over {len(values)} runs ({bound})")


BROKEN = {"stuck encoder": lambda k: 90, "half turn (0-179)": lambda k: k % 180}


def broken_scan_latency(case: str, protocol: str, trials: int) -> None:
    """mission.yaml at 50 Hz drives an aisle; at 1 s the scan breaks. Stop latency from the break."""
    out = []
    for _ in range(trials):
        scan = SpinningScan(wall, rate=3600)
        lidar = AsciiLidarDevice(scan) if protocol == "ascii" else RplidarDevice(scan)
        motors = ServoBridgeDevice()
        mark: dict[str, float] = {}

        def breaks() -> None:
            offset = scan.sent
            scan.angle_of = lambda k: BROKEN[case](k - offset)
            mark["t"] = time.monotonic()

        with DeviceThread(lidar, motors):
            timer = threading.Timer(1.0 + random.random() * 0.05, breaks)
            timer.start()
            _run(["run", str(MISSION), "--lidar", f"{protocol}:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--duration", "2.2"])
        stop = _stops(motors, mark["t"])[0]
        out.append((stop - mark["t"]) * 1e3)
        assert not _drives(motors, stop), "drove again on a broken scan"
    _figure(f"stop latency, {protocol} {case}", out, "bound 600 ms; never drove again")


def garbage_runs(protocol: str, baud: int, trials: int, stale_first: bool) -> None:
    """Random bytes on the LIDAR line (from the start, or after a sound scan went silent): drive frames seen."""
    drives, latencies = 0, []
    for seed in range(trials):
        lidar = AsciiLidarDevice(SpinningScan(wall, rate=3600)) if protocol == "ascii" else RplidarDevice(SpinningScan(wall, rate=3600))
        motors = ServoBridgeDevice()
        mark: dict[str, float] = {"t": 0.0}

        def hush() -> None:
            lidar.silent = True
            mark["t"] = time.monotonic()

        def noise() -> None:
            lidar.noise = LineNoise(baud, seed=seed)
            lidar.silent = False

        if not stale_first:
            noise()
        with DeviceThread(lidar, motors):
            timers = [threading.Timer(1.0, hush), threading.Timer(1.6, noise)] if stale_first else []
            for timer in timers:
                timer.start()
            _run(["run", str(MISSION), "--lidar", f"{protocol}:{lidar.path}", "--motors", f"servo-bridge:{motors.path}", "--duration", "5"])
        if stale_first:
            stop = _stops(motors, mark["t"])[0]
            latencies.append((stop - mark["t"]) * 1e3)
            drives += len(_drives(motors, stop))
        else:
            drives += len(_drives(motors, 0))
    what = "stale, then random bytes" if stale_first else "random bytes from the start"
    print(f"{protocol} at {baud} baud, {what}: {drives} drive frames in {trials} runs of 5 s")
    if latencies:
        _figure(f"  stop latency after the sensor went silent", latencies, "bound 600 ms")


def sigstop_runs(trials: int, pause: float = 1.5) -> None:
    """SIGSTOP ``pause`` s, SIGCONT: latency of the first line (the stop) and of the first drive after SIGCONT."""
    first, resumed = [], []
    for _ in range(trials):
        lidar, motors = AsciiLidarDevice(SpinningScan(wall, rate=3600)), ServoBridgeDevice()
        with DeviceThread(lidar, motors):
            cmd = [sys.executable, "-m", "rowpilot", "run", str(MISSION), "--lidar", f"ascii:{lidar.path}", "--motors", f"servo-bridge:{motors.path}"]
            proc = subprocess.Popen(cmd, stderr=subprocess.DEVNULL)
            try:
                deadline = time.monotonic() + 20
                while not _drives(motors, 0) and time.monotonic() < deadline:
                    time.sleep(0.01)
                time.sleep(0.5 + random.random() * 0.05)
                proc.send_signal(signal.SIGSTOP)
                time.sleep(pause)
                cont = time.monotonic()
                proc.send_signal(signal.SIGCONT)
                time.sleep(1.0)
                proc.send_signal(signal.SIGINT)
                proc.wait(timeout=10)
            finally:
                if proc.poll() is None:
                    proc.kill()
        after = [(t, c) for t, c in motors.lines if t >= cont]
        assert after[0][1].stop, "drove after SIGCONT before the stop"
        first.append((after[0][0] - cont) * 1e3)
        resumed.append((_drives(motors, cont)[0] - cont) * 1e3)
    _figure(f"SIGSTOP {pause:g} s / SIGCONT: the stop after SIGCONT", first, "the first line is the stop")
    _figure(f"SIGSTOP {pause:g} s / SIGCONT: driving again after SIGCONT", resumed, "at least a fresh turn, 90 ms")


def lidar_faults(trials: int) -> None:
    """The LIDAR cases of issue 7, mission.yaml at 50 Hz, median and worst of ``trials`` runs."""
    for case in BROKEN:
        for protocol in ("ascii", "rplidar"):
            broken_scan_latency(case, protocol, trials)
    garbage_runs("rplidar", 256000, trials, stale_first=False)
    garbage_runs("rplidar", 256000, trials, stale_first=True)
    garbage_runs("ascii", 115200, trials, stale_first=False)
    sigstop_runs(trials)


def quick() -> None:
    """Every measurement once, at one rate, one protocol and one controller: that each still runs (the wall-clock
    set runs this; the full run takes minutes)."""
    decoder_throughput()
    tick_timing(50, "ascii")
    stop_latency("unplug", 1, 50)
    stop_latency("silence", 1, 50)
    tree_failed_latency("shipped", 1, 50)
    socket_peer_close(1, 50)
    broken_scan_latency(next(iter(BROKEN)), "rplidar", 1)
    garbage_runs("rplidar", 256000, 1, stale_first=True)
    sigstop_runs(1)
    host_death("servo-bridge", signal.SIGKILL, 1)
    motor_unplug("servo-bridge", 1)


def main_() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--only", choices=("all", "host-death"), default="all", help="host-death: only the issue-7 motor cases")
    parser.add_argument("--only-lidar-faults", action="store_true", help="only the LIDAR fault cases of issue 7 (10 runs each)")
    parser.add_argument("--quick", action="store_true", help="a smoke run in seconds (tests/benchmarks/): not figures")
    args = parser.parse_args()
    if args.quick:
        args.trials = 1
    print(f"machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    if args.quick:
        quick()
        return
    if args.only_lidar_faults:
        lidar_faults(10)
        return
    if args.only == "all":
        decoder_throughput()
        for rate in (50, 100):
            tick_timing(rate, "ascii")
        tick_timing(50, "rplidar")
        for rate in (20, 50):
            stop_latency("unplug", args.trials, rate)
            stop_latency("silence", args.trials, rate)
            for arrangement in ("shipped", "bare"):
                tree_failed_latency(arrangement, args.trials, rate)
            socket_peer_close(args.trials, rate)
        lidar_faults(args.trials)
    for kind in ("servo-bridge", "sabertooth", "sabertooth-simple"):
        for sig in (signal.SIGKILL, signal.SIGSTOP):
            host_death(kind, sig, args.trials if kind != "sabertooth-simple" else min(args.trials, 3))
        motor_unplug(kind, args.trials if kind != "sabertooth-simple" else min(args.trials, 3))


if __name__ == "__main__":
    main_()
