"""Which tree a run ran: its path and a digest of its files' content, recorded in captures and checked by replay.

A tree's digest is the SHA-256 of the SHA-256s of the files it was built
from (the mission and its subtrees, in the loader's order), each taken of the
bytes the loader parsed (:func:`rowpilot.core.yamlfile.recorded`): an edit of
any of them changes it, a file read again after the load cannot slip in.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any, Iterable

from rowpilot import __version__
from rowpilot.core.capture import Provenance
from rowpilot.core.yamlfile import Parsed, Where, recorded
from rowpilot.trees import LoadedTree, load_tree


def tree_digest(parsed: dict[str, Parsed], files: Iterable[Path]) -> str:
    """The digest of a tree built from ``files``, from what :func:`recorded` kept of them."""
    outer = hashlib.sha256()
    for f in files:
        outer.update(parsed[os.path.realpath(f)].sha256.encode())
    return outer.hexdigest()


def load_recorded(path: str | Path, robot_base: tuple[dict[str, Any], Where] | None = None
                  ) -> tuple[LoadedTree, Provenance]:
    """Load a tree, and say which one it is: its absolute path, its digest and this rowpilot's version
    (and the robot model's fields set before its own ``robot:``, ``robot_base``: the simulated robot's)."""
    with recorded() as parsed:
        tree = load_tree(path, robot_base=robot_base)
    return tree, provenance_of(path, parsed, tree)


def provenance_of(path: str | Path, parsed: dict[str, Parsed], tree: LoadedTree) -> Provenance:
    return Provenance(str(Path(path).resolve()), tree_digest(parsed, tree.files), __version__, dict(tree.robot_base))


def recorded_base(made: Provenance | None, name: str) -> tuple[dict[str, Any], Where] | None:
    """The robot base a capture's first line records (``robot``: the simulated robot's geometry the mission
    was built on), as ``load_tree``'s ``robot_base``; None when it records none (the tank's, or no tree)."""
    return (dict(made.robot), Where(name, 1, 1)) if made is not None and made.robot else None


def capture_base(capture: str | Path) -> tuple[dict[str, Any], Where] | None:
    """:func:`recorded_base` of the capture file ``capture``, read from its first line only."""
    from rowpilot.core.capture import CaptureReader

    reader = CaptureReader(capture)
    ticks = iter(reader)
    try:
        next(ticks, None)
    finally:
        ticks.close()  # type: ignore[attr-defined]
    return recorded_base(reader.provenance, reader.name)
