"""No private name crosses a module: ``from rowpilot.x import _name`` is an error (issue 23's layers).

A leading underscore says "this module's own"; another module that imports it couples to what its
owner may change without notice. Tests may reach in (they test the insides); the sources may not.
Checked on the source folders as pyproject maps them, with the standard library's ``ast``.
"""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def source_files() -> dict[str, Path]:
    """Module name -> source file, for every module of every rowpilot package."""
    dirs = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["package-dir"]
    modules: dict[str, Path] = {}
    for package, folder in dirs.items():
        for path in (REPO / folder).rglob("*.py"):
            parts = path.relative_to(REPO / folder).with_suffix("").parts
            name = ".".join((package, *parts))
            modules[name.removesuffix(".__init__")] = path
    return modules


def private_imports(module: str, path: Path, shown: str) -> list[str]:
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if not isinstance(node, ast.ImportFrom):
            continue
        source = node.module or ""
        if node.level:  # relative: resolve against the importing package
            base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
            source = ".".join([*base, source] if source else base)
        if not source.startswith("rowpilot") or source == module:
            continue
        for alias in node.names:
            if alias.name.startswith("_") and not alias.name.startswith("__"):
                found.append(f"{shown}:{node.lineno}: from {source} import {alias.name}")
    return found


def test_no_source_module_imports_a_private_name_of_another() -> None:
    modules = source_files()
    assert len(modules) > 50, "the source folders were not found"
    found = [line for name, path in sorted(modules.items()) for line in private_imports(name, path, str(path.relative_to(REPO)))]
    assert not found, "private names imported across modules:\n" + "\n".join(found)


def test_the_check_finds_a_private_import(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("from rowpilot.app.commands.sim import _flag_window\nfrom . import _helper, __version__\n"
                   "from rowpilot.app.sweep.bad import _own\n")
    assert private_imports("rowpilot.app.sweep.bad", bad, "bad.py") == [
        "bad.py:1: from rowpilot.app.commands.sim import _flag_window",
        "bad.py:2: from rowpilot.app.sweep import _helper",
    ]
