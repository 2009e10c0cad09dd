"""Tree files: the YAML format, its loader, its JSON Schema, and the shipped missions.

``load_tree(path)`` builds a py_trees tree from a file; every error in the file
is a :class:`rowpilot.core.yamlfile.FileError` naming ``file:line:col``.
"""

from pathlib import Path

from rowpilot.trees.loader import LoadedTree, load_tree

TREES_DIR = Path(__file__).resolve().parent
MISSION = TREES_DIR / "mission.yaml"
#: The default of `rowpilot sim` and `rowpilot run`: the mission that does the job in the field.
FIELD_MISSION = TREES_DIR / "field_mission.yaml"
DEMO = TREES_DIR / "demo.yaml"

__all__ = ["LoadedTree", "load_tree", "TREES_DIR", "MISSION", "FIELD_MISSION", "DEMO"]
