"""Flags: read from a flag source into the blackboard, and tested by the priority selector."""

from __future__ import annotations

from typing import Any

import py_trees

from rowpilot.core import keys
from rowpilot.behaviours.base import FAILURE, SUCCESS, FlagName, KeyName, Leaf, PortInformation, Status, binding
from rowpilot.core.io import FlagSource
from rowpilot.core.values import FLAG_NAMES


class FlagsIn(Leaf):
    """Clear the flags and set them afresh from the flag source, as the original did each tick.

    Reads: the flag source bound as ``source``.
    Writes: ``flags`` (a frozenset of flag names; unknown names are dropped and
    counted in ``self.unknown``).
    Returns: SUCCESS.

    Args:
        source: binding name of the flag source.
    """

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS = {"flags": PortInformation(frozenset, description="the flags raised this tick (names)")}
    WIRING = {"flags": keys.FLAGS}
    KNOWN = frozenset(FLAG_NAMES)

    def __init__(self, name: str | None = None, source: str = "flags") -> None:
        super().__init__(name)
        self.source_name = source
        self.source: FlagSource | None = None
        self.unknown = 0

    def setup(self, **kwargs: Any) -> None:
        self.source = binding(kwargs, self.source_name, self, "flag source")
        self.bb.flags = frozenset()

    def update(self) -> Status:
        assert self.source is not None, "setup() binds the source"
        flags = self.source.read()
        if not flags <= self.KNOWN:
            self.unknown += len(flags - self.KNOWN)
            flags = flags & self.KNOWN
        self.bb.flags = flags
        return SUCCESS


class AnyFlag(Leaf):
    """Test whether any of the named flags, or any of the named fault keys, is set.

    The flags are named in the file (``flags``) or held by a key
    (``flags_key``, a list of flag names written once, in ``initial:``), so
    a list several leaves test is declared once: ``trees/field_go_home.yaml``
    tests ``/go_home/flags`` four times.

    Reads: ``flags``; the key ``flags_key`` names; each key in ``faults`` (a
    key never written counts as False).
    Returns: SUCCESS if a named flag is set or a fault key is True, else FAILURE.

    Args:
        flags: flag names to test.
        faults: blackboard keys holding fault booleans (``/faults/...``).
        flags_key: a blackboard key holding a list of flag names to test as well (none: only ``flags``).
    """

    INPUT_PORTS = {"flags": PortInformation(frozenset, description="the flags raised this tick (FlagsIn's)")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    WIRING = {"flags": keys.FLAGS}

    def __init__(self, name: str | None = None, flags: list[FlagName] = [], faults: list[KeyName] = [],
                 flags_key: KeyName | None = None) -> None:
        super().__init__(name)
        self.named = self.wanted = frozenset(flags)
        self.fault_keys = list(faults)
        self.flags_key = flags_key
        self._listed: object = None  # the list flags_key held when ``wanted`` was last made from it

    def wire(self, remap: dict[str, str] | None = None, namespace: str = "/") -> None:
        super().wire(remap, namespace)
        if self.flags_key:
            self.register_extra("listed", self.flags_key, py_trees.common.Access.READ)
        self._fault_aliases = []
        for i, key in enumerate(self.fault_keys):
            alias = f"fault_{i}"
            self.register_extra(alias, key, py_trees.common.Access.READ)
            self._fault_aliases.append(alias)
        self._fault_keys = self.storage_keys(self._fault_aliases)

    def update(self) -> Status:
        bb = self.bb
        if self.flags_key:
            listed = bb.listed
            if listed is not self._listed:  # written once, in initial: (or changed by a leaf): made a set again
                self.wanted = self.named | frozenset(listed)
                self._listed = listed
        if not self.wanted.isdisjoint(bb.flags):
            self.feedback_message = ", ".join(sorted(self.wanted & bb.flags))
            return SUCCESS
        fault = self.first_true(self._fault_aliases, self._fault_keys) if self._fault_keys else None
        if fault is not None:
            self.feedback_message = f"fault {self.key_of(fault)}"
            return SUCCESS
        self.feedback_message = ""
        return FAILURE
