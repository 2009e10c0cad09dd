"""app/monitor/web.py's page state: a call for help (/mission/help) reaches the page through the snapshot.

The robot calls for help (tests/data/trees/help_when_blocked.yaml, into a crate it cannot pass); the
tick's snapshot, decoded as the monitor process decodes it, makes the page's state: the call in
``help`` (reason, where, since) and ``can_resolve`` when the run takes ``{"help": "resolved"}``. The
browser test (test_web_help_browser.py) shows the banner from this state.
"""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

from rowpilot.app.monitor.publish import SnapshotPublisher
from rowpilot.app.monitor.snapshot import decode
from rowpilot.app.monitor.views import tree_views
from rowpilot.app.monitor.web import PageFeed
from rowpilot.app.sessions.sim import Simulation
from rowpilot.core import keys
from rowpilot.core.yamlfile import loads
from rowpilot.sim.field import field_from_dict

TREE = Path(__file__).resolve().parents[2] / "data" / "trees" / "help_when_blocked.yaml"
FIELD = """
beds: {count: 2, width: 0.8, length: 8.0}
aisle_width: 0.9
headland: 3.0
obstacles: [{name: crate, box: [3.0, -0.3, 3.4, 0.3]}]
start: {aisle: 0, x: 0.8, heading: 0}
home: {aisle: 0, x: -1.0}
"""


def page_state(feed: PageFeed) -> dict:
    return json.loads(feed.message(0)[0][len(b"data: "):])


def test_the_call_for_help_and_whether_it_can_be_resolved_are_in_the_page_state() -> None:
    sim = Simulation(field_from_dict(loads(textwrap.dedent(FIELD), "blocked.yaml")), TREE, rate=50)
    sent: list[bytes] = []
    sim.runner.after_tick.append(SnapshotPublisher(sim.runner, lambda data: sent.append(data) or True, every=0))
    views = tree_views(sim.runner.loaded, groot=False)
    latest = lambda: decode(sent[-1]) if sent else None  # noqa: E731
    steerable, replayed = PageFeed(views, None, latest, can_resolve=True), PageFeed(views, None, latest)

    sim.run(5)
    steerable.update()
    state = page_state(steerable)
    assert state["help"] is None and state["can_resolve"] is True  # no call yet

    for _ in range(60 * 50):
        sim.step()
        if sim.runner.get(keys.HELP) is not None:
            break
    call = sim.runner.get(keys.HELP)
    assert call is not None, "the robot never called for help in front of the crate"
    steerable.update()
    replayed.update()
    state = page_state(steerable)
    assert state["help"]["reason"] == call.reason and state["help"]["since"] == call.since
    assert state["help"]["x"] is None  # the tree does not know where it is: NaN reaches the page as null
    assert page_state(replayed)["help"] == state["help"] and page_state(replayed)["can_resolve"] is False

    sim.resolve_help()  # what {"help": "resolved"} does in the tick thread
    sim.run(1)
    steerable.update()
    assert sim.runner.get(keys.HELP) is None and page_state(steerable)["help"] is None
