"""The compiled build: which modules mypyc compiles, and when their compiled form is the one imported.

The simulator's per-tick code and the LIDAR wire decoders are plain Python,
written out for speed (ray tests, packet tables, metrics). ``pip install``
compiles the modules in :data:`MODULES` with mypyc (``setup.py``): the same
source, as C, about 1.2x a simulated run, and the same floats bit for bit
(IEEE double arithmetic and the same libm calls; ``tests/test_compiled.py``
runs missions both ways and compares every byte). Where no C compiler is
found, or ``ROWPILOT_PURE_PYTHON=1`` is set at install, the install is pure
Python and works the same, slower.

An editable install builds the extensions beside their sources (``sim/world.cpython-311-….so``
next to ``sim/world.py``), and Python imports an extension before a ``.py``
of the same name: an edited source would be shadowed by its old build. So the
build records each source's SHA-256 in :data:`MANIFEST`, and :func:`install`
(run by ``rowpilot/__init__.py``, before any of these modules is imported)
puts a finder first on ``sys.meta_path``. At the first import of one of them
(not before: ``rowpilot --help`` pays nothing) it decides the build, and
imports the sources instead, all of them, when:

- ``ROWPILOT_PURE_PYTHON`` is set (to anything but ``""`` or ``0``) now;
- any source differs from the one compiled (a warning says which, and to
  run ``pip install -e .`` again), or any extension is missing.

All or none: compiled code checks the native types of the other compiled
modules, so one module from source beside compiled ones would break them.
:func:`status` says which build is in use, and why.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

__all__ = ["MODULES", "MANIFEST", "ENV", "Status", "status", "install", "source_digest", "pure_requested"]

#: The compiled modules, each with its source file relative to the project root (pyproject's package-dir).
MODULES: dict[str, str] = {
    "rowpilot.sim.geometry": "sim/geometry.py",
    "rowpilot.sim.robot": "sim/robot.py",
    "rowpilot.sim.world": "sim/world.py",
    "rowpilot.sim.lidar": "sim/lidar.py",
    "rowpilot.sim.metrics": "sim/metrics.py",
    "rowpilot.app.sessions.sim": "app/sessions/sim.py",
    "rowpilot.core.wire.scan_proof": "core/wire/scan_proof.py",
    "rowpilot.core.wire.lidar_ascii": "core/wire/lidar_ascii.py",
    "rowpilot.core.freshness": "core/freshness.py",
    "rowpilot.estimation.odometry": "estimation/odometry.py",
    "rowpilot.behaviours.lidar_table": "behaviours/lidar_table.py",
}
#: mypyc's shared library of the group (its runtime and every module's code): rowpilot/native__mypyc.*.so
GROUP = "rowpilot.native"
#: Written by the build beside this file: {"modules": {module: sha256 of the source compiled}}.
MANIFEST = Path(__file__).with_name("compiled.json")
#: Set to anything but "" or "0": the sources are imported (at install: nothing is compiled).
ENV = "ROWPILOT_PURE_PYTHON"


def pure_requested(environ: "os._Environ[str] | dict[str, str]" = os.environ) -> bool:
    return environ.get(ENV, "") not in ("", "0")


def source_digest(path: Path) -> str:
    import hashlib  # (here: its OpenSSL import costs milliseconds that a command not simulating need not pay)

    return hashlib.sha256(path.read_bytes()).hexdigest()


class Status:
    """Which build the compiled modules come from: ``compiled`` (bool) and ``reason`` (one line)."""

    def __init__(self, compiled: bool, reason: str) -> None:
        self.compiled, self.reason = compiled, reason

    def __repr__(self) -> str:
        return f"Status(compiled={self.compiled}, reason={self.reason!r})"


def _locate(module: str) -> tuple[Path | None, Path | None]:
    """(the source file, the extension file) of a compiled module where this install keeps them."""
    import importlib.machinery
    import importlib.util

    package, _, leaf = module.rpartition(".")
    spec = importlib.util.find_spec(package) if package not in sys.modules else sys.modules[package].__spec__
    if spec is None or not spec.submodule_search_locations:
        return None, None
    source = extension = None
    for folder in map(Path, spec.submodule_search_locations):
        if source is None and (folder / f"{leaf}.py").is_file():
            source = folder / f"{leaf}.py"
        for suffix in importlib.machinery.EXTENSION_SUFFIXES:
            if extension is None and (folder / f"{leaf}{suffix}").is_file():
                extension = folder / f"{leaf}{suffix}"
    return source, extension


def _judge() -> tuple[Status, dict[str, Path]]:
    """The build to use, and each module's source (for the finder when it is the sources)."""
    sources: dict[str, Path] = {}
    extensions: dict[str, Path | None] = {}
    for module in MODULES:
        src, ext = _locate(module)
        if src is not None:
            sources[module] = src
        extensions[module] = ext
    if pure_requested():
        return Status(False, f"{ENV} is set: the sources are imported"), sources
    if not any(extensions.values()):
        return Status(False, "not compiled (installed without mypyc or a C compiler): the sources are imported"), sources
    missing = [m for m, e in extensions.items() if e is None]
    if missing:
        return Status(False, f"the compiled build lacks {', '.join(missing)}: the sources are imported"), sources
    import json

    try:
        recorded = json.loads(MANIFEST.read_text())["modules"]
    except (OSError, ValueError, KeyError, TypeError):
        return Status(False, f"{MANIFEST.name} is missing or unreadable: the sources are imported"), sources
    changed = [m for m in MODULES if m not in recorded or m not in sources or source_digest(sources[m]) != recorded[m]]
    if changed:
        reason = (f"{', '.join(changed)} changed since the build: the sources are imported "
                  f"(pip install -e . compiles them again)")
        return Status(False, reason), sources
    return Status(True, f"compiled with mypyc ({len(MODULES)} modules)"), sources


class _SourceFinder:
    """Imports the compiled modules from their ``.py`` sources (the extension beside each is not used).

    A meta path finder (``find_spec``) without ``importlib.abc``'s base class, whose import costs ~10 ms."""

    def __init__(self, sources: dict[str, Path]) -> None:
        self.sources = sources

    def find_spec(self, fullname: str, path: object = None, target: object = None):  # -> ModuleSpec | None
        src = self.sources.get(fullname)
        if src is None:
            return None
        import importlib.util

        return importlib.util.spec_from_file_location(fullname, src)


class _Chooser:
    """First on ``sys.meta_path``: at the first import of a compiled module, decides the build (:func:`status`)."""

    def find_spec(self, fullname: str, path: object = None, target: object = None):  # -> ModuleSpec | None
        if fullname not in MODULES:
            return None
        status()
        finder = _finder
        return None if finder is None else finder.find_spec(fullname, path, target)


_status: Status | None = None
_finder: _SourceFinder | None = None
_chooser = _Chooser()


def install() -> None:
    """Put the chooser first on ``sys.meta_path`` (once): the build is decided when a compiled module is imported."""
    if _chooser not in sys.meta_path:
        sys.meta_path.insert(0, _chooser)


def status() -> Status:
    """The build in use in this process, deciding it (once) if no compiled module was imported yet."""
    global _status, _finder
    if _status is None:
        decided, sources = _judge()
        if not decided.compiled:
            _finder = _SourceFinder(sources)
            if "changed since the build" in decided.reason:
                import warnings

                warnings.warn(f"rowpilot: {decided.reason}", RuntimeWarning, stacklevel=2)
        _status = decided
    return _status
