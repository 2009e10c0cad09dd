"""The layers contract (``.importlinter``): core, then estimation, behaviours, the domain packages, the application.

import-linter reads an installed layout; the source tree maps folders onto
``rowpilot.*`` (pyproject's package-dir), so each check stages a copy laid
out as installed and lints that.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
LINT = Path(sys.executable).with_name("lint-imports")


def stage(dest: Path) -> Path:
    """The sources under ``dest/rowpilot/...`` as pip installs them."""
    dirs = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["package-dir"]
    ignore = shutil.ignore_patterns("__pycache__", "*.so", "static", "firmware", "fields", "results", "*.yaml")
    for package, folder in sorted(dirs.items()):
        shutil.copytree(REPO / folder, dest.joinpath(*package.split(".")), ignore=ignore, dirs_exist_ok=True)
    return dest


def lint(root: Path) -> subprocess.CompletedProcess[str]:
    assert LINT.exists(), f"import-linter is not installed beside {sys.executable} (the test extra installs it)"
    return subprocess.run([str(LINT), str(REPO / ".importlinter"), "--no-cache"], cwd=root, capture_output=True,
                          text=True, env={"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"}, timeout=120)


def test_the_layers_contract_holds(tmp_path: Path) -> None:
    result = lint(stage(tmp_path))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "1 kept, 0 broken" in result.stdout


def test_an_import_against_the_layers_breaks_it(tmp_path: Path) -> None:
    root = stage(tmp_path)
    keys = root / "rowpilot" / "core" / "keys.py"
    keys.write_text(keys.read_text() + "\nfrom rowpilot.app import runner  # noqa: E402  the core reaching up\n")
    result = lint(root)
    assert result.returncode != 0
    assert "rowpilot.core.keys -> rowpilot.app.runner" in result.stdout
