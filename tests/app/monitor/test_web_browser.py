"""``--web`` in a real headless Chromium (Debian's ``chromium``, driven by Playwright).

The page is served by ``rowpilot sim --web`` run as the user would run it; the
test reads the URLs it prints, then checks what a person would: the page
loads, node statuses change as the tree ticks, a flag toggled with the token
reaches the tree, and without the token the page is read-only and a control
is refused.
"""

from __future__ import annotations

import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

from tests.support.ports import free_port

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
# As the environment's probe starts it: no sandbox as root, and no background
# connections (this machine has no network beyond the package registries).
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]

pytestmark = [pytest.mark.slow, pytest.mark.wallclock]


@pytest.fixture
def served(browser):  # the browser first: on a loaded machine it takes seconds to start
    # A run of its own for each test: a shared one could end, or be past its Idle start, before a later test
    # (in random order, or under load) looks at it.
    if not Path(CHROMIUM).exists():
        pytest.fail(f"no Chromium at {CHROMIUM}: .ci/run installs Debian's chromium")
    port = free_port()
    # 600 simulated s at 4x: the run outlasts the three tests on a loaded machine (SIGINT ends it after them).
    proc = subprocess.Popen(
        [sys.executable, "-m", "rowpilot", "sim", "--duration", "600", "--speed", "4", "--flag", "armBusy@0-40",
         "--web", str(port), "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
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


@pytest.fixture(scope="module")
def browser():
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        yield b
        b.close()


def statuses(page) -> dict[str, str]:
    return page.eval_on_selector_all(".node", "els => Object.fromEntries(els.map(e => [e.dataset.id, e.dataset.status]))")


def test_the_page_loads_and_node_statuses_change_as_the_tree_ticks(served, browser) -> None:
    page = browser.new_page()
    page.goto(served["plain"])
    page.wait_for_function("document.body.dataset.tick > 0", timeout=20000)
    # armBusy holds the robot in Idle for the first 40 simulated seconds (10 s here), then Picking drives.
    page.wait_for_function("document.getElementById('module').textContent === 'Idle'", timeout=20000)
    first_tick, first = int(page.evaluate("document.body.dataset.tick")), statuses(page)
    assert first and set(first.values()) <= {"S", "F", "R", "-"}
    page.wait_for_function("document.getElementById('module').textContent === 'Picking'", timeout=60000)
    later_tick, later = int(page.evaluate("document.body.dataset.tick")), statuses(page)
    assert later_tick > first_tick
    assert any(first.get(k) != v for k, v in later.items()), "no node changed status between the two looks"
    assert page.eval_on_selector("#scan", "c => c.width") > 0 and page.is_visible("#map")
    # The running mission's state machines and the keys it uses (rowpilot sim: the field mission).
    states = page.text_content("#states")
    assert "go_home/phase: " in states and "field/state: " in states and "turn/phase: " in states
    shown = page.eval_on_selector_all("#values td:first-child", "tds => tds.map(t => t.textContent)")
    assert "/turn/phase" in shown and "/rows/fit" in shown and "/picking/state" not in shown


def test_without_the_token_the_page_is_read_only_and_controls_are_refused(served, browser) -> None:
    page = browser.new_page()
    page.goto(served["plain"])
    page.wait_for_function("document.body.dataset.tick > 0", timeout=20000)
    assert page.is_disabled("button[data-flag=armBusy]") and page.is_disabled("#stop")
    status = page.evaluate("""() => fetch('/control', {method: 'POST', headers: {'Content-Type': 'application/json'},
                                      body: JSON.stringify({flag: 'armBusy', token: 'guess'})}).then(r => r.status)""")
    assert status == 403


def test_a_flag_toggled_with_the_token_reaches_the_tree(served, browser) -> None:
    page = browser.new_page()
    page.goto(served["token"])
    page.wait_for_function("document.getElementById('module').textContent === 'Picking'", timeout=60000)
    page.click("button[data-flag=armBusy]")
    # armBusy is an Idle flag: the tree's Module selector picks Idle while it is raised.
    page.wait_for_function("document.getElementById('module').textContent === 'Idle'", timeout=10000)
    assert "on" in page.get_attribute("button[data-flag=armBusy]", "class")
    page.click("button[data-flag=armBusy]")
    page.wait_for_function("document.getElementById('module').textContent === 'Picking'", timeout=10000)


def test_the_page_works_at_phone_width(served, browser) -> None:
    page = browser.new_page(viewport={"width": 390, "height": 844})
    page.goto(served["plain"])
    page.wait_for_function("document.body.dataset.tick > 0", timeout=20000)
    widths = page.eval_on_selector_all(".panel", "els => els.map(e => e.getBoundingClientRect().width)")
    assert len(widths) == 4 and min(widths) >= 300, f"panels at 390 px: {widths}"  # each the page's width, none a sliver
    assert page.evaluate("document.documentElement.scrollWidth") <= 390, "the page scrolls sideways"
    assert page.is_visible("#scan") and page.is_visible("#values") and page.is_visible("#map")
