"""Build: everything is in pyproject.toml except the compiled modules (rowpilot/compiled.py says which and why).

``pip install`` compiles them with mypyc when it can; when it cannot (no C
compiler, mypyc refuses a module) or ``ROWPILOT_PURE_PYTHON=1`` is set, the
install is pure Python and says so. Either way rowpilot works the same.
"""

from __future__ import annotations

import importlib.util
import json
import sys
import tomllib
from pathlib import Path

from setuptools import setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
# rowpilot/compiled.py alone (importing the package would need its dependencies, absent from a build).
_spec = importlib.util.spec_from_file_location("_rowpilot_compiled", ROOT / "rowpilot" / "compiled.py")
assert _spec is not None and _spec.loader is not None
compiled = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compiled)

# pyproject's package-dir: the folder of each installed package (sim/ is rowpilot.sim, …).
PACKAGE_DIRS: dict[str, str] = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-dir"]


def say(message: str) -> None:
    print(f"rowpilot build: {message}", file=sys.stderr)


def staged_sources(stage: Path) -> list[str]:
    """The compiled modules' paths in a tree laid out as installed (rowpilot/sim/world.py, …).

    mypy names a module after its path; the source tree's folders (sim/,
    behaviours/) are installed under rowpilot/, so mypyc reads them through
    links that give them their installed names.
    """
    pkg = stage / "rowpilot"
    pkg.mkdir(parents=True, exist_ok=True)
    for entry in (ROOT / "rowpilot").iterdir():
        if entry.name != "__pycache__":
            link_to(pkg / entry.name, entry)
    for installed, folder in PACKAGE_DIRS.items():
        parts = installed.split(".")
        if Path(folder) != Path(*parts):  # a folder not already where its name puts it under rowpilot/
            link_to(stage.joinpath(*parts), ROOT / folder)
    out = []
    for module in compiled.MODULES:
        out.append(str(stage.joinpath(*module.split(".")).with_suffix(".py")))
    return out


def link_to(link: Path, target: Path) -> None:
    """``link`` -> ``target``, replacing a link left by an earlier build of a checkout elsewhere."""
    if link.is_symlink():
        if link.resolve() == target.resolve():
            return
        link.unlink()
    link.symlink_to(target, target_is_directory=target.is_dir())


class OptionalBuildExt(build_ext):
    """build_ext that leaves the install pure Python when compiling fails, instead of failing it."""

    def run(self) -> None:
        # The build record goes where the extensions go: beside the sources (an editable install), or the wheel.
        inplace = bool(self.inplace or getattr(self, "editable_mode", False))
        record = compiled.MANIFEST if inplace else Path(self.build_lib) / "rowpilot" / compiled.MANIFEST.name
        if record.exists():
            record.unlink()  # written again only when every module has compiled
        try:
            super().run()
        except Exception as exc:  # no compiler, a compile error: rowpilot runs from its sources
            say(f"compiling failed ({str(exc)[:300]}); the install is pure Python")
            return
        record.parent.mkdir(parents=True, exist_ok=True)
        write_manifest(record)
        say(f"compiled {len(compiled.MODULES)} modules with mypyc")


def write_manifest(path: Path) -> None:
    """Each compiled source's SHA-256, for rowpilot.compiled to tell an up-to-date build from a stale one."""
    digests = {m: compiled.source_digest(ROOT / src) for m, src in compiled.MODULES.items()}
    path.write_text(json.dumps({"modules": digests}, indent=1, sort_keys=True) + "\n")


def extensions() -> list:
    if compiled.pure_requested():
        say(f"{compiled.ENV} is set: nothing is compiled")
        return []
    try:
        from mypyc.build import mypycify
    except ImportError:
        say("mypyc is not installed: nothing is compiled")
        return []
    build = ROOT / "build"
    paths = staged_sources(build / "mypyc-src")
    try:
        exts = mypycify(
            ["--follow-imports=silent", "--ignore-missing-imports", f"--cache-dir={build / 'mypy-cache'}", *paths],
            opt_level="3", group_name=compiled.GROUP, target_dir=str(build / "mypyc"),
        )
    except (SystemExit, Exception) as exc:  # mypy's type errors end in SystemExit
        say(f"mypyc refused the modules ({exc!r}); the install is pure Python")
        return []
    return exts


exts = extensions()
if not exts and compiled.MANIFEST.exists():
    compiled.MANIFEST.unlink()  # a pure install: no record of an older build
setup(ext_modules=exts, cmdclass={"build_ext": OptionalBuildExt})
