"""The small interfaces through which leaves meet the world.

``rowpilot.hardware``, ``rowpilot.sim`` and capture replay implement these;
the command that runs a tree passes the implementations to
``BehaviourTree.setup(**bindings)`` under the names the leaves' ``source`` /
``sink`` parameters give (``lidar``, ``flags``, ``motors`` by default, and
``clock``). The in-memory implementations here serve tests and replay.
"""

from __future__ import annotations

from typing import Callable, Protocol, runtime_checkable

Clock = Callable[[], float]  # seconds, monotonic


@runtime_checkable
class ByteSource(Protocol):
    """Bytes from a LIDAR. ``protocol`` names their wire format (``ascii``, ``rplidar``)."""

    protocol: str

    def read(self) -> bytes:
        """Every byte that arrived since the last call; never blocks."""
        ...


@runtime_checkable
class FlagSource(Protocol):
    def read(self) -> frozenset[str]:
        """The flags set now (cleared and set afresh each tick, as the original did)."""
        ...


@runtime_checkable
class MotorSink(Protocol):
    def command(self, left: int, right: int) -> None:
        """Write two servo commands (called only when one of them changed)."""
        ...

    def stop(self) -> None:
        """Write the controller's own stop at once (servo 90, Sabertooth 0)."""
        ...


class BufferSource:
    """A ByteSource fed by hand: ``push(b"...")``, then the next ``read()`` returns it."""

    def __init__(self, protocol: str = "ascii") -> None:
        self.protocol = protocol
        self._chunks: list[bytes] = []

    def push(self, data: bytes) -> None:
        self._chunks.append(data)

    def read(self) -> bytes:
        data = b"".join(self._chunks)
        self._chunks.clear()
        return data


class StaticFlags:
    """A FlagSource whose set is assigned by hand (``flags.current = {...}``)."""

    def __init__(self, flags: frozenset[str] | set[str] = frozenset()) -> None:
        self.current = frozenset(flags)

    def read(self) -> frozenset[str]:
        return self.current


class RecordingSink:
    """A MotorSink that remembers what was written, in order."""

    def __init__(self) -> None:
        self.writes: list[tuple[int, int]] = []
        self.stops = 0

    def command(self, left: int, right: int) -> None:
        self.writes.append((left, right))

    def stop(self) -> None:
        self.stops += 1
