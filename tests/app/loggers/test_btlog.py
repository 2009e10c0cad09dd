"""--btlog: BehaviorTree.CPP's FileLogger2 format, read back by a reader written from bt_file_logger_v2.h.

The reader is checked on a log BehaviorTree.CPP itself wrote (behaviortreepy's
FileLogger is FileLogger2); rowpilot's log is checked against the export's uids
and against every node's status after every tick of a replay.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import behaviortreepy as btpy
import pytest

from rowpilot.app.cli import main
from rowpilot.app.commands.replay import replay
from rowpilot.app.loggers.btlog import MAGIC, BtlogWriter, read_btlog
from rowpilot.app.loggers.query import node_paths
from rowpilot.app.loggers.transitions import CODES
from rowpilot.trees import MISSION, load_tree
from rowpilot.trees.btcpp import export

REPO = Path(__file__).resolve().parents[3]
NOISE = REPO / "tests" / "data" / "conformance" / "noise.capture.jsonl"
BIN = Path(sys.executable).parent


def btcpp_tree(xml: str) -> btpy.Tree:
    """BehaviorTree.CPP's tree of an export: every model registered as a leaf returning SUCCESS (as test_btcpp)."""
    doc = ET.fromstring(xml)
    models = {m.get("ID"): m for m in doc.find("TreeNodesModel") if m.tag in ("Action", "Condition", "Decorator")}
    factory = btpy.BehaviorTreeFactory()
    for model_id, model in models.items():
        if model.tag == "Decorator":
            factory.register_simple_decorator(model_id, lambda status, node: status)
        else:
            factory.register_simple_action(model_id, lambda node: btpy.NodeStatus.SUCCESS)
    for elem in doc.iter():
        if elem.tag in models:
            for attr in [a for a in elem.attrib if a not in ("name", "ID") and not a.startswith("_")]:
                del elem.attrib[attr]
    return factory.create_tree_from_text(ET.tostring(doc, encoding="unicode"))


def uids_of(xml: str) -> set[int]:
    return {int(e.get("_uid")) for e in ET.fromstring(xml).iter() if e.get("_uid")}


def test_the_reader_reads_a_log_behaviortree_cpp_wrote(tmp_path: Path) -> None:
    tree = btcpp_tree(export(load_tree(MISSION)).xml)
    path = tmp_path / "btcpp.btlog"
    logger = btpy.FileLogger(tree, str(path))
    for _ in range(3):
        tree.tick_once()
    time.sleep(0.1)  # its writer thread takes the queue every 10 ms
    logger.flush()
    del logger
    log = read_btlog(path)
    assert log.torn == 0 and log.transitions and abs(log.first_us / 1e6 - time.time()) < 600
    known = uids_of(log.xml)
    assert {t.uid for t in log.transitions} <= known
    assert {t.status for t in log.transitions} <= {0, 1, 2, 3}
    stamps = [t.t_us for t in log.transitions]
    assert stamps == sorted(stamps)
    paths = node_paths(log.xml)
    assert set(paths) == known and paths[1] == "Mission"


def test_a_replay_logs_one_transition_per_status_change_with_the_exports_uids(tmp_path: Path) -> None:
    path = tmp_path / "run.btlog"
    seen: list[dict[int, int]] = []

    def watch(runner, player) -> None:
        nodes = export(runner.loaded, metadata=True).nodes  # an export of its own: uid -> node
        runner.after_tick.append(lambda r: seen.append({uid: CODES[n.status] for uid, n in nodes.items()}))

    class Args:
        btlog, log, log_append, speed = path, None, False, None

    from rowpilot.app.loggers import attach as tlog

    def prepare(runner, player) -> None:
        watch(runner, player)
        prepare.logs = tlog.attach(Args, runner, lambda: player.current.t)

    replay(NOISE, MISSION, prepare=prepare)
    prepare.logs.close()
    log = read_btlog(path)
    assert log.xml == export(load_tree(MISSION), metadata=True).xml  # `rowpilot export --uids`'s XML, its uids
    expected, last = [], {uid: 0 for uid in seen[0]}
    for i, statuses in enumerate(seen):
        for uid in sorted(statuses):
            if statuses[uid] != last[uid]:
                expected.append((round(i * 0.02 * 1e6), uid, statuses[uid]))
        last = statuses
    assert [(t.t_us, t.uid, t.status) for t in log.transitions] == expected
    assert len(expected) > 200 and log.torn == 0


def test_behaviortree_cpp_parses_the_logs_tree(tmp_path: Path) -> None:
    path = tmp_path / "run.btlog"
    assert main(["replay", str(NOISE), "--btlog", str(path)]) == 0
    tree = btcpp_tree(read_btlog(path).xml)
    assert tree.root_node() is not None


def test_a_log_must_be_named_btlog(tmp_path: Path, capsys) -> None:
    assert main(["replay", str(NOISE), "--btlog", str(tmp_path / "run.log")]) == 2
    assert "must end in .btlog" in capsys.readouterr().err
    with pytest.raises(ValueError):
        BtlogWriter(tmp_path / "x.bin", "<root/>")


def test_the_header_is_filelogger2s(tmp_path: Path) -> None:
    w = BtlogWriter(tmp_path / "x.btlog", "<root/>")
    w.add(1_500_000, [(3, 0, 1)])
    w.close()
    data = (tmp_path / "x.btlog").read_bytes()
    assert data[:19] == MAGIC + b"\x01" and int.from_bytes(data[19:23], "little") == 7 and data[23:30] == b"<root/>"
    assert data[38:] == (1_500_000).to_bytes(6, "little") + (3).to_bytes(2, "little") + b"\x01"


@pytest.mark.wallclock
@pytest.mark.timeout(120)
def test_sigkill_leaves_readable_logs(tmp_path: Path) -> None:
    btlog, db = tmp_path / "run.btlog", tmp_path / "run.sqlite"
    proc = subprocess.Popen([str(BIN / "rowpilot"), "sim", "--duration", "600", "--quiet", "--btlog", str(btlog),
                             "--log", str(db)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and (not btlog.exists() or len(read_btlog(btlog).transitions) < 200):
            time.sleep(0.1)  # (the log is there whole from the start: its header is renamed into place)
        time.sleep(0.3)
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    log = read_btlog(btlog)
    assert len(log.transitions) >= 200 and log.torn == 0 and {t.uid for t in log.transitions} <= uids_of(log.xml)
    assert main(["log", str(db), "--summary"]) == 0
    assert main(["log", str(db), "--key", "/module"]) == 0
