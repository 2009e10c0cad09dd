"""The docs' reference pages are generated from the code at build time (docs/hooks.py), never copied."""

from __future__ import annotations

import importlib.util

import pytest

from rowpilot.core import keys
from rowpilot.trees.registry import builtin_leaf_types
from tests.support.doc_blocks import REPO

spec = importlib.util.spec_from_file_location("rowpilot_docs_hooks", REPO / "docs" / "hooks.py")
hooks = importlib.util.module_from_spec(spec)
spec.loader.exec_module(hooks)


def test_the_keys_page_is_rowpilot_keys_table() -> None:
    page = (REPO / "docs" / "reference" / "keys.md").read_text(encoding="utf-8")
    assert "<!-- generated: keys -->" in page
    built = hooks.expand(page)
    assert keys.markdown_table() in built and "<!-- generated" not in built


def test_the_leaves_page_has_every_registered_leaf_with_its_parameters() -> None:
    built = hooks.expand((REPO / "docs" / "reference" / "leaves.md").read_text(encoding="utf-8"))
    for name, leaf in builtin_leaf_types().items():
        section = built.split(f"## `{name}`\n", 1)[1].split("\n## ", 1)[0]
        for param in leaf.params:
            assert f"| `{param}` |" in section, f"{name}.{param} is missing from the leaves page"
        for port, key in leaf.ports.items():
            assert f"| `{port}` | `{key}` |" in section, f"{name}'s port {port} is missing"


def test_an_unknown_marker_fails_the_build() -> None:
    with pytest.raises(KeyError, match="no generator"):
        hooks.expand("<!-- generated: nothing -->")
