"""Test files written to a folder, and the one error line a bad tree file gives."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from rowpilot.core.yamlfile import FileError
from rowpilot.trees import load_tree


def write_file(folder: Path, name: str, text: str) -> Path:
    """``text``, dedented and without its leading newline, in ``folder/name`` (folders made)."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return path


def error_of(path: Path) -> str:
    """The ``file:line:col: message`` that loading the tree at ``path`` raises."""
    with pytest.raises(FileError) as info:
        load_tree(path)
    return str(info.value)
