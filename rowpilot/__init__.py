"""rowpilot: a behaviour-tree autopilot for small row-crop robots."""

from rowpilot import compiled as _compiled

__version__ = "0.1.0"

# Before any compiled module is imported: their first import picks the compiled build, or their sources if it is stale (rowpilot/compiled.py).
_compiled.install()
