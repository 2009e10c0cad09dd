"""Captures and traces (tests/data/spec/replay-format.md): reading, writing, and replay sources.

A capture line is one control tick of inputs: ``lidar`` (bytes as Latin-1
text), ``flags``, optional ``t``. rowpilot writers add three optional keys the
spec allows ("writers may add keys"): ``protocol`` (``rplidar`` when the
bytes are RPLIDAR samples; absent means ascii), ``clock``, the monotonic seconds the
leaves saw at that tick (live runs and the simulator bind a clock, so a replay
of their capture makes the same staleness decisions), and ``faults``, the
run-time fault keys the runner set that tick (a late tick, say). Captures
without them replay with no clock and no faults, as the original had none.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Iterable, Iterator

from rowpilot.behaviours import keys
from rowpilot.behaviours.values import FLAG_NAMES


class CaptureError(Exception):
    """A malformed capture line; the message names the file and line."""


@dataclass(frozen=True)
class CaptureTick:
    lidar: bytes
    flags: frozenset[str] = frozenset()
    t: float | None = None
    clock: float | None = None
    faults: frozenset[str] = frozenset()
    protocol: str = "ascii"  # the LIDAR wire format of ``lidar``

    def to_json(self) -> str:
        line: dict[str, Any] = {}
        if self.t is not None:
            line["t"] = round(self.t, 6)
        line["lidar"] = self.lidar.decode("latin-1")
        line["flags"] = sorted(self.flags)
        if self.clock is not None:
            line["clock"] = self.clock
        if self.faults:
            line["faults"] = sorted(self.faults)
        if self.protocol != "ascii":
            line["protocol"] = self.protocol
        return json.dumps(line)


def parse_line(text: str, where: str) -> CaptureTick:
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CaptureError(f"{where}: not JSON: {exc.msg}") from None
    if not isinstance(obj, dict):
        raise CaptureError(f"{where}: a capture line is a JSON object")
    lidar = obj.get("lidar", "")
    if not isinstance(lidar, str):
        raise CaptureError(f"{where}: 'lidar' must be a string")
    try:
        data = lidar.encode("latin-1")
    except UnicodeEncodeError:
        raise CaptureError(f"{where}: 'lidar' holds a character above U+00FF; bytes are Latin-1") from None
    flags = obj.get("flags", [])
    if not isinstance(flags, list) or not all(isinstance(f, str) for f in flags):
        raise CaptureError(f"{where}: 'flags' must be a list of flag names")
    unknown = [f for f in flags if f not in FLAG_NAMES]
    if unknown:
        raise CaptureError(f"{where}: unknown flag {unknown[0]!r}; flags are {', '.join(FLAG_NAMES)}")
    t = obj.get("t")
    if t is not None and (isinstance(t, bool) or not isinstance(t, (int, float))):
        raise CaptureError(f"{where}: 't' must be a number")
    clock = obj.get("clock")
    if clock is not None and (isinstance(clock, bool) or not isinstance(clock, (int, float))):
        raise CaptureError(f"{where}: 'clock' must be a number")
    faults = obj.get("faults", [])
    if not isinstance(faults, list) or not all(f in keys.KEYS and f.startswith("/faults/") for f in faults):
        raise CaptureError(f"{where}: 'faults' must be a list of /faults/ keys")
    protocol = obj.get("protocol", "ascii")
    if protocol not in ("ascii", "rplidar"):
        raise CaptureError(f"{where}: 'protocol' must be ascii or rplidar, not {protocol!r}")
    return CaptureTick(data, frozenset(flags), t, clock, frozenset(faults), protocol)


def read_capture(path: str | Path) -> list[CaptureTick]:
    """Every tick of a capture; CaptureError names the first bad line. Blank lines are skipped."""
    out = []
    try:
        with open(path, encoding="utf-8") as fh:
            for n, line in enumerate(fh, 1):
                if line.strip():
                    out.append(parse_line(line, f"{path}:{n}"))
    except FileNotFoundError:
        raise CaptureError(f"{path}: no such capture") from None
    except UnicodeDecodeError as exc:
        raise CaptureError(f"{path}: not UTF-8 text ({exc.reason})") from None
    return out


class CaptureWriter:
    """Writes one capture line per tick."""

    def __init__(self, out: IO[str]) -> None:
        self.out = out

    def write(self, tick: CaptureTick) -> None:
        self.out.write(tick.to_json() + "\n")


@dataclass
class CapturePlayer:
    """The LIDAR, flag and clock sources of a capture, advanced one tick at a time."""

    ticks: list[CaptureTick]
    index: int = -1
    current: CaptureTick = field(default_factory=lambda: CaptureTick(b""))

    @property
    def protocol(self) -> str:
        return self.ticks[0].protocol if self.ticks else "ascii"

    def advance(self) -> CaptureTick:
        self.index += 1
        self.current = self.ticks[self.index]
        return self.current

    def __iter__(self) -> Iterator[CaptureTick]:
        while self.index + 1 < len(self.ticks):
            yield self.advance()

    # ByteSource
    def read(self) -> bytes:
        return self.current.lidar

    @property
    def has_clock(self) -> bool:
        return bool(self.ticks) and self.ticks[0].clock is not None

    def clock(self) -> float:
        c = self.current.clock
        return 0.0 if c is None else c

    def bindings(self) -> dict[str, Any]:
        out: dict[str, Any] = {"lidar": self, "flags": _FlagsOf(self)}
        if self.has_clock:
            out["clock"] = self.clock
        return out


class _FlagsOf:
    def __init__(self, player: CapturePlayer) -> None:
        self.player = player

    def read(self) -> frozenset[str]:
        return self.player.current.flags


def write_trace(lines: Iterable[dict[str, Any]], out: IO[str]) -> None:
    for line in lines:
        out.write(json.dumps(line) + "\n")
