"""How a scenario's outcome reads: one line per scenario, one per broken expectation, the replay line."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from rowpilot.app.testing.run import Outcome


def summary(o: Outcome) -> str:
    """``PASS``/``FAIL``/``ERROR``, the file, the scenario's name, what ran."""
    if o.error is not None:
        return f"ERROR {o.path}  {o.name}: {o.error}"
    what = "simulated" if o.simulated else "replayed"
    return f"{'PASS ' if o.passed else 'FAIL '} {o.path}  {o.name}  ({o.ticks} ticks, {o.seconds:.1f} s {what}, {o.wall:.2f} s)"


def broken_lines(o: Outcome) -> list[str]:
    """``file:line:col: tick N (t S s): the expectation: what broke; saw key = value, ...``, first tick first."""
    if o.error is not None:
        return [f"{o.path}: did not run: {o.error}"]
    out = []
    for b in sorted(o.broken, key=lambda b: (b.tick, b.index)):
        seen = "; saw " + ", ".join(b.values) if b.values else ""
        out.append(f"{o.path}:{b.line}:{b.col}: tick {b.tick} (t {b.t:.3f} s): {b.text}: {b.message}{seen}")
    return out


def replay_line(o: Outcome, capture: Path | str) -> str:
    """The command that shows the tree around the first tick that broke."""
    first = o.first
    assert first is not None
    return (f"look: rowpilot replay {capture} --scenario {o.path} --render "
            f"--from {max(0.0, first.t - 1.0):.2f} --to {first.t + 0.05:.2f}")


def capture_folder(out: Path | None = None) -> Path:
    """Where the captures of failed simulations are written (``--out``, else one folder per user in the temp dir)."""
    return out or Path(tempfile.gettempdir()) / f"rowpilot-test-{os.getuid()}"


def capture_path(folder: Path, scenario: str | Path) -> Path:
    return folder / (Path(scenario).name.removesuffix(".scenario.yaml") + ".capture.jsonl")


__all__ = ["summary", "broken_lines", "replay_line", "capture_folder", "capture_path"]
