"""``NAME@FROM[-TO]``: a flag raised over a window of simulated time (``sim --flag``, sweep specs' ``flags:``)."""

from __future__ import annotations

from rowpilot.app.errors import UsageError
from rowpilot.core.values import FLAG_NAMES
from rowpilot.core.yamlfile import did_you_mean
from rowpilot.sim.field import FlagWindow


def flag_window(spec: str) -> FlagWindow:
    """``NAME@FROM`` or ``NAME@FROM-TO`` -> a FlagWindow; UsageError otherwise."""
    name, _, times = spec.partition("@")
    if name not in FLAG_NAMES:
        raise UsageError(f"--flag {spec}: unknown flag {name!r}{did_you_mean(name, FLAG_NAMES)}; "
                         f"flags are {', '.join(FLAG_NAMES)}")
    start, _, end = times.partition("-")
    try:
        window = FlagWindow(name, float(start), float(end) if end else None)
    except ValueError:
        raise UsageError(f"--flag {spec}: give NAME@FROM or NAME@FROM-TO, times in seconds") from None
    if window.start < 0 or (window.end is not None and window.end <= window.start):
        raise UsageError(f"--flag {spec}: times must be >= 0 with TO after FROM")
    return window
