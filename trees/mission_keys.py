"""Which blackboard keys a running mission has: its state machines', every key it uses, the noisy ones.

Every display asks this one function (the live view's header, the web
page's values, Groot2's blackboard, ``replay --render --changed``), so what
they show follows the mission loaded, not a list of the original's keys:

- **states**: the key of every ``switch`` in the tree and every declared
  state key (a key with ``values``, in ``core/keys.py`` or a tree's
  ``keys:``) that a node uses, in the order the tree first uses them
  (``/go_home/phase``, ``/field/state``, ``/turn/phase`` for the field mission);
- **used**: every key a node reads or writes (its blackboard clients'
  registrations, ports and keys chosen by parameters alike) and every key
  the tree starts with (``initial:``);
- **noisy**: the used keys that change nearly every tick (declared
  ``noisy`` in ``core/keys.py``, or ``noisy: true`` in a tree's ``keys:``),
  so a display of what changed can leave them out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable

import py_trees

from rowpilot.core import keys as keymod

__all__ = ["MissionKeys", "mission_keys"]


@dataclass(frozen=True)
class MissionKeys:
    states: tuple[str, ...]
    used: tuple[str, ...]
    noisy: frozenset[str]

    def to_json(self) -> dict[str, Any]:
        return {"states": list(self.states), "used": list(self.used), "noisy": sorted(self.noisy)}


def mission_keys(root: py_trees.behaviour.Behaviour, initial: Iterable[str] = (),
                 state_values: Iterable[str] = (), noisy: Iterable[str] = ()) -> MissionKeys:
    """The keys of the mission under ``root``; ``initial``, ``state_values`` and ``noisy``: what its files declared.

    (A :class:`~rowpilot.trees.loader.LoadedTree` gives them: ``loaded.mission_keys()``.)
    """
    declared_states = set(state_values) | {k for k, v in keymod.KEYS.items() if v.values}
    declared_noisy = set(noisy) | {k for k, v in keymod.KEYS.items() if v.noisy}
    used: dict[str, None] = {}
    states: dict[str, None] = {}
    for node in root.iterate():
        switch = getattr(node, "rowpilot_switch_key", None)
        if switch is not None:
            states[switch] = None
        for client in node.blackboards:
            for key in client.remappings.values():
                used[key] = None
                if key in declared_states:
                    states[key] = None
    for key in initial:
        used.setdefault(key, None)
        if key in declared_states:
            states[key] = None
    return MissionKeys(tuple(states), tuple(sorted(used)), frozenset(k for k in used if k in declared_noisy))
