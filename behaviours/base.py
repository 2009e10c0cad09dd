"""What every rowpilot leaf shares: py_trees ports wired to the keys in ``keys.py``.

Leaves declare their blackboard access as py_trees ``INPUT_PORTS`` /
``OUTPUT_PORTS`` (py_trees.ports registers them by class name, checks remaps
and registers each key with the access it needs) and their constants as typed
keyword arguments of ``__init__``, which the tree loader checks and the JSON
Schema describes. ``WIRING`` names the key each port uses unless a tree file
remaps it.

In ``update()`` leaves read and write their ports through the ports' own
blackboard client (``self.bb.<port>``) rather than ``get_input`` /
``_set_output``: the client honours the remapping and the access registered,
while the per-call type checks of ``get_input`` cost about 5 µs a port, a
third of the whole tick budget of the mission (benchmarks/tick.py).
"""

from __future__ import annotations

from typing import Any, ClassVar

import py_trees
from py_trees.blackboard import Blackboard
from py_trees.ports import PortInformation, PortsMixin

from rowpilot.core.io import Clock
from rowpilot.core.keys import KeyName
from rowpilot.core.values import FlagName


Status = py_trees.common.Status
# The same members as Status.SUCCESS etc., as module constants for the leaves' per-tick returns: on
# Python 3.11 ``Status.SUCCESS`` is a ~65 ns lookup (EnumType's __getattr__ keeps it off the
# interpreter's fast attribute path), a global ~5 ns.
SUCCESS, FAILURE, RUNNING = Status.SUCCESS, Status.FAILURE, Status.RUNNING

__all__ = ["Leaf", "KeyName", "FlagName", "PortInformation", "Status", "SUCCESS", "FAILURE", "RUNNING"]



class Leaf(PortsMixin, py_trees.behaviour.Behaviour):
    """Base class of rowpilot leaves (abstract: declares no ports itself)."""

    WIRING: ClassVar[dict[str, str]] = {}
    # read(): the client it last read through, and that client's read_or (bound), if it has one.
    _read_through: Any = None
    _read_or: Any = None

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name=name or type(self).__name__)

    def wire(self, remap: dict[str, str] | None = None, namespace: str = "/") -> None:
        """Register the ports: ``WIRING`` overridden by ``remap`` (port -> key)."""
        mapping = dict(self.WIRING)
        mapping.update(remap or {})
        self.setup_ports(mapping, subtree_namespace=namespace)
        self.bb = self.blackboard_client

    def key_of(self, port: str) -> str:
        """The blackboard key a port is wired to."""
        return self.bb.remappings[self.bb.absolute_name(port)] if hasattr(self, "bb") else self.WIRING[port]

    def bound_clock(self, kwargs: dict[str, Any]) -> Clock:
        """The clock ``setup(clock=...)`` binds (simulated time in sim, monotonic on hardware).

        Leaves that measure time read only this clock, never the wall clock, so a simulated run
        depends on its inputs and seed alone; without one they refuse to set up rather than guess.
        """
        clock = kwargs.get("clock")
        if clock is None:
            raise RuntimeError(f"{self.name}: {type(self).__name__} needs a clock bound as 'clock' "
                               "(simulator and 'rowpilot run' bind one)")
        return clock

    def read(self, port: str, default: Any = None) -> Any:
        """A port's value, or ``default`` when it was never written (or holds None)."""
        bb = self.bb
        if bb is not self._read_through:  # (the client, or the engine's view of it, changed: look again)
            read_or = getattr(bb.__class__, "read_or", None)
            self._read_through, self._read_or = bb, None if read_or is None else read_or.__get__(bb)
        read_or = self._read_or
        if read_or is not None:  # the engine's bound view (engine/bound.py): no KeyError raised and caught
            value = read_or(port)
        else:
            try:
                value = getattr(bb, port)
            except KeyError:  # never written: py_trees raises rather than returning None
                return default
        return default if value is None else value

    def register_extra(self, alias: str, key: str, access: py_trees.common.Access) -> None:
        """Register a key chosen by a parameter (not a fixed port) on the same client."""
        self.bb.register_key(key=alias, access=access, remap_to=key)

    def storage_keys(self, aliases: list[str]) -> tuple[str, ...]:
        """The storage keys of these registered keys (their registrations do not change after wiring)."""
        return tuple(self.key_of(alias) for alias in aliases)

    def first_true(self, aliases: list[str], keys: tuple[str, ...] | None = None) -> str | None:
        """The first of these registered keys holding a true value (an unwritten key is false).

        ``keys`` (``storage_keys(aliases)``): while py_trees' activity stream
        is off, the usual answer (none is true) comes from one pass over the
        storage; a true value or an unwritten key takes the loop below.
        """
        if keys is not None and Blackboard.activity_stream is None:
            # Fast path (a fault is tested by several leaves every tick): the keys are registered for reading,
            # and with the stream off a read through the client is exactly this storage lookup.
            storage = Blackboard.storage
            try:
                for key in keys:
                    if storage[key]:
                        break
                else:
                    return None
            except KeyError:
                pass
        bb = self.bb
        for alias in aliases:
            try:
                if getattr(bb, alias):
                    return alias
            except KeyError:  # never written: one lookup instead of exists() + get() on the tick path
                continue
        return None


def binding(kwargs: dict[str, Any], name: str, leaf: py_trees.behaviour.Behaviour, what: str) -> Any:
    """Fetch a source or sink passed to ``tree.setup(**bindings)``, or say clearly what is missing."""
    try:
        return kwargs[name]
    except KeyError:
        raise RuntimeError(
            f"{leaf.name}: no {what} bound as {name!r}; the command that runs the tree must bind one "
            f"(bound: {', '.join(sorted(kwargs)) or 'nothing'})"
        ) from None
