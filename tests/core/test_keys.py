"""Every key a leaf's port defaults to is declared (the docs' key table: tests/docs/test_hooks.py)."""

from __future__ import annotations

from rowpilot.core import keys
from rowpilot.trees.registry import builtin_leaf_types

def test_every_default_port_key_is_declared() -> None:
    for lt in builtin_leaf_types().values():
        for port, key in lt.ports.items():
            assert key in keys.KEYS, f"{lt.name}.{port} defaults to undeclared key {key}"
