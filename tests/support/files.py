"""Test files written to a folder, and the one error line a bad tree file gives."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Callable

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


@pytest.fixture
def write_field(tmp_path: Path) -> Callable[..., Path]:
    """write_field(text, name="field.yaml") -> the path of a field file holding ``text`` (dedented)."""

    def write(text: str, name: str = "field.yaml") -> Path:
        return write_file(tmp_path, name, text)

    return write
