"""The monitor process's side of a snapshot: decoding what the tick published, and values as pages show them.

:func:`decode` never fails on a value it cannot rebuild (a custom leaf's class
it cannot import is shown by name); :func:`plain` makes a value JSON- and
msgpack-friendly. The tick only pickles (:mod:`rowpilot.app.monitor.publish`).
"""

from __future__ import annotations

import io
import math
import pickle
from dataclasses import dataclass, field
from typing import Any

import numpy as np


def plain(value: Any) -> Any:
    """A blackboard value as JSON/msgpack-friendly data (numpy, tuples, sets, namedtuples)."""
    if isinstance(value, np.ndarray):
        return [plain(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return plain(value.item())
    if isinstance(value, (frozenset, set)):
        return sorted(plain(v) for v in value)
    if hasattr(value, "_asdict"):
        return {k: plain(v) for k, v in value._asdict().items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)


def rebuild_array(dtype: str, shape: tuple[int, ...], data: bytes) -> np.ndarray:
    """An array as the publisher sent it, as raw bytes (named in the pickle, so public)."""
    return np.frombuffer(data, dtype=np.dtype(dtype)).reshape(shape)


@dataclass
class Snapshot:
    """What the monitor process knows of one tick."""

    tick: int = -1
    clock: float | None = None
    version: int = 0
    codes: bytes = b""  # one status code per node, pre-order; 0 = not visited this tick
    feedback: list[tuple[int, str]] = field(default_factory=list)  # (pre-order index, message)
    blackboard: dict[str, Any] = field(default_factory=dict)
    pose: tuple[float, float, float] | None = None
    changes: list[dict[str, Any]] = field(default_factory=list)  # timeline entries since the last snapshot
    held: bool = False


class _Opaque:
    """Stands for a value whose class the monitor process cannot import (a custom leaf's type)."""

    name = "?"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        pass

    def __setstate__(self, state: Any) -> None:
        pass

    def __repr__(self) -> str:
        return f"<{self.name}>"


class _Unpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str) -> Any:
        try:
            return super().find_class(module, name)
        except (ImportError, AttributeError):
            return type(name, (_Opaque,), {"name": f"{module}.{name}"})


def decode(data: bytes) -> Snapshot:
    """A published snapshot (in the monitor process)."""
    tick, clock, version, codes, feedback, board, pose, changes, held = _Unpickler(io.BytesIO(data)).load()
    return Snapshot(tick, clock, version, codes, feedback, board, pose, changes, held)
