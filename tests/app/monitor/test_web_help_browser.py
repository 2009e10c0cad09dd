"""The web page's call-for-help banner and its "resolved" control, in a real headless Chromium.

``rowpilot sim`` drives tests/data/trees/help_when_blocked.yaml into a crate it cannot pass: after 5 s
blocked it calls for help. The page shows the call in a banner; the "resolved" button (with the token)
answers it, and the banner goes; without the token the button is disabled.
"""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from tests.support.ports import free_port
from .test_web_browser import CHROMIUM, browser  # noqa: F401  (the module's browser fixture)

pytestmark = [pytest.mark.slow, pytest.mark.wallclock]

TREE = Path(__file__).resolve().parents[2] / "data" / "trees" / "help_when_blocked.yaml"
FIELD = """
beds: {count: 2, width: 0.8, length: 8.0}
aisle_width: 0.9
headland: 3.0
obstacles: [{name: crate, box: [3.0, -0.3, 3.4, 0.3]}]
start: {aisle: 0, x: 0.8, heading: 0}
home: {aisle: 0, x: -1.0}
"""


@pytest.fixture(scope="module")
def served(browser, tmp_path_factory):  # noqa: F811
    if not Path(CHROMIUM).exists():
        pytest.fail(f"no Chromium at {CHROMIUM}: .ci/run installs Debian's chromium")
    field = tmp_path_factory.mktemp("help") / "blocked.yaml"
    field.write_text(textwrap.dedent(FIELD).lstrip())
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "rowpilot", "sim", str(field), "--tree", str(TREE), "--duration", "600", "--speed", "2",
         "--web", str(port), "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    urls: dict[str, str] = {}
    deadline = time.monotonic() + 30
    while len(urls) < 2 and time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        m = re.search(r"(http://\S+)", line)
        if m:
            urls["token" if "token=" in m.group(1) else "plain"] = m.group(1)
    if len(urls) < 2:
        proc.kill()
        pytest.fail(f"rowpilot sim --web printed no URLs: {urls}")
    yield urls
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()


def test_the_banner_shows_the_call_and_resolved_answers_it(served, browser) -> None:  # noqa: F811
    page = browser.new_page()
    page.goto(served["token"])
    # blocked at about 9 s, the call at about 14 s of simulated time (7 s of wall time at --speed 2)
    page.wait_for_selector("#help:not([hidden])", timeout=60000)
    assert page.text_content("#help-text").startswith("blocked ahead (position unknown) since 1")
    assert not page.is_disabled("#resolved")
    page.click("#resolved")
    page.wait_for_selector("#help", state="hidden", timeout=10000)


def test_without_the_token_the_banner_shows_but_resolved_is_disabled(served, browser) -> None:  # noqa: F811
    page = browser.new_page()
    page.goto(served["plain"])
    page.wait_for_selector("#help:not([hidden])", timeout=60000)
    assert page.is_disabled("#resolved")
