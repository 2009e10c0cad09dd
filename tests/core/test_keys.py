"""Every key is declared once, and the README's table is the declared one."""

from __future__ import annotations

from pathlib import Path

from rowpilot.core import keys
from rowpilot.trees.registry import builtin_leaf_types

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_table_is_generated_from_keys() -> None:
    text = README.read_text()
    block = text.split("<!-- keys:start -->", 1)[1].split("<!-- keys:end -->", 1)[0].strip()
    assert block == keys.markdown_table(), "README key table is stale: paste `rowpilot keys` between the markers"


def test_every_default_port_key_is_declared() -> None:
    for lt in builtin_leaf_types().values():
        for port, key in lt.ports.items():
            assert key in keys.KEYS, f"{lt.name}.{port} defaults to undeclared key {key}"
