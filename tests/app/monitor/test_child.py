"""The monitor process ends quietly however the control process's SIGTERM falls on its way out."""

from __future__ import annotations

import os
import select
import signal
import time

import pytest

from rowpilot.app.helpers import Helper
from rowpilot.app.monitor import channel
from rowpilot.app.monitor.child import MonitorConfig
from rowpilot.app.monitor.views import tree_views
from rowpilot.trees import TREES_DIR
from rowpilot.trees.loader import load_tree

pytestmark = pytest.mark.wallclock  # processes and signals, against the wall clock


def test_sigterms_while_it_closes_print_no_traceback(capfd) -> None:
    views = tree_views(load_tree(TREES_DIR / "field_mission.yaml"), groot=False)
    codes = []
    for _ in range(5):
        feed_tick, feed_child = channel.datagram_pair()
        control_tick, control_child = channel.datagram_pair(buffer=64 * channel.MAX_CONTROL_BYTES)
        tree_tick, tree_child = channel.stream_pair()
        config = MonitorConfig(views, 1, ("127.0.0.1", 0), None, "token", None, frozenset())
        helper = Helper("rowpilot.app.monitor.child:main", (config,), [feed_child, control_child, tree_child],
                        "monitor")
        for sock in (feed_child, control_child, tree_child):
            sock.close()
        try:
            assert select.select([control_tick], [], [], 60)[0], "the monitor never said ready"
            assert channel.loads_control(control_tick.recv(65536))[0] == "ready"
            tree_tick.close()  # what Monitors.close does first: the child sees the end and closes its loop...
            deadline = time.monotonic() + 30
            while helper.proc.poll() is None and time.monotonic() < deadline:
                time.sleep(0.0005)  # ...while SIGTERMs come (the second step of Monitors.close, here many times)
                try:
                    os.kill(helper.pid, signal.SIGTERM)
                except ProcessLookupError:
                    break
            codes.append(helper.proc.wait(30))
        finally:
            if helper.proc.poll() is None:
                helper.proc.kill()
            feed_tick.close()
            control_tick.close()
    err = capfd.readouterr().err
    assert "Traceback" not in err and "Exception ignored" not in err, err
    # 0, or killed by a SIGTERM that came once the interpreter had put the default handler back on its way out
    assert set(codes) <= {0, -signal.SIGTERM}, codes
