"""A sweep's LocalCluster listens on this machine only (issue 18): ``ss -ltn`` while it runs shows nothing wider."""

from __future__ import annotations

import io
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rowpilot.app.sweep.engine import dashboard_address

BIN = Path(sys.executable).parent


def descendants(root: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    ppid = int(fh.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry))
    out, todo = set(), [root]
    while todo:
        pid = todo.pop()
        out.add(pid)
        todo.extend(children.get(pid, []))
    return out


@pytest.mark.slow
@pytest.mark.wallclock
@pytest.mark.timeout(240)
def test_nothing_a_sweep_opens_listens_beyond_loopback(study: Path, write_spec) -> None:
    write_spec("fields: [fields/default.yaml]\ntrees: [trees/mission.yaml]\nseeds: [0, 1, 2, 3, 4, 5]\nduration: 40\n")
    proc = subprocess.Popen([str(BIN / "rowpilot"), "sweep", "spec.yaml", "--workers", "2", "--out", "out"], cwd=study,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    listening: set[str] = set()
    try:
        while proc.poll() is None:
            ours = descendants(proc.pid)
            table = subprocess.run(["ss", "-ltnpH"], capture_output=True, text=True, check=True).stdout
            for line in table.splitlines():
                if ours & {int(p) for p in re.findall(r"pid=(\d+)", line)}:
                    listening.add(line.split()[3])
            time.sleep(0.1)
        out = proc.stdout.read()
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out
    # The scheduler, two workers, two nannies and the dashboard, at least; every one on 127.0.0.1.
    assert len(listening) >= 5, listening
    assert all(address.startswith("127.0.0.1:") for address in listening), listening
    assert "dashboard: http://127.0.0.1:" in out


def test_a_dashboard_port_alone_is_loopback_and_a_wider_address_is_said_once() -> None:
    said = io.StringIO()
    assert dashboard_address(":8787", said) == "127.0.0.1:8787"
    assert dashboard_address("8788", said) == "127.0.0.1:8788"
    assert dashboard_address("localhost:8787", said) == "localhost:8787"
    assert said.getvalue() == ""
    assert dashboard_address("0.0.0.0:8787", said) == "0.0.0.0:8787"
    assert said.getvalue().count("beyond this machine") == 1
    assert dashboard_address(None, said) is None
