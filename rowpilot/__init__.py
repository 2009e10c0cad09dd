"""rowpilot: a behaviour-tree autopilot for small row-crop robots."""

__version__ = "0.1.0"
