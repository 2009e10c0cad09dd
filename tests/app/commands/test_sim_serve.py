"""``sim serve`` <-> ``run``: the simulated robot driven through real serial I/O on pseudo-terminals."""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.app.commands.sim_serve import SimServer
from rowpilot.trees import TREES_DIR

from tests.support.devices import wall
from tests.support.waiting import wait_until
from tests.support.runs import demo_tree

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock


class CorridorWorld:
    """A stand-in World: a straight corridor; forward speed from the mean servo command below 90."""

    def __init__(self) -> None:
        self.time = 0.0
        self.x = 0.0
        self.commands: list[tuple[float, float]] = []
        self._due = 0.0

    def advance(self, dt: float, left: float, right: float) -> list[tuple[int, int]]:
        self.time += dt
        self.commands.append((left, right))
        self.x += dt * max(0.0, 90 - (left + right) / 2) / 100
        start = int(self._due)
        self._due += dt * 3600
        return [(a % 360, wall(a % 360)) for a in range(start, int(self._due))]

    def flags(self) -> frozenset[str]:
        return frozenset({"batteryLow"}) if self.time > 100 else frozenset()

    @property
    def pose(self) -> tuple[float, float, float]:
        return self.x, 0.0, 0.0

    collisions: list = []


class Polling:
    def __init__(self, server: SimServer) -> None:
        self.server = server
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while not self.stop.is_set():
            self.server.poll(time.monotonic())
            time.sleep(0.001)

    def close(self) -> None:
        self.stop.set()
        self.thread.join()
        self.server.poll(time.monotonic())
        self.server.close()


@pytest.mark.parametrize("lidar, motors", [("ascii", "servo-bridge"), ("rplidar", "sabertooth"), ("ascii", "sabertooth-simple")])
def test_run_drives_the_served_robot_through_its_ptys(tmp_path, lidar, motors):
    world = CorridorWorld()
    server = SimServer(world, lidar, motors)
    poller = Polling(server)
    try:
        args = ["run", str(demo_tree(tmp_path)), "--lidar", f"{lidar}:{server.lidar.path}", "--motors", f"{motors}:{server.motors.path}", "--flags", server.flags.path, "--duration", "1.5"]
        if motors.startswith("sabertooth"):
            args += ["--motors-baud", "9600"]
        assert main(args) == 0
    finally:
        poller.close()
    assert any(abs(l - 70) < 1 and abs(r - 70) < 1 for l, r in world.commands)  # the Demo's full forward arrived
    assert world.x > 0.1
    assert server.servo_commands() == (90.0, 90.0)  # stopped at the end


def test_sim_serve_is_reachable_from_the_cli_and_prints_its_ptys(tmp_path):
    pytest.importorskip("rowpilot.sim.world")
    proc = subprocess.run([sys.executable, "-m", "rowpilot", "sim", "serve", "--lidar", "rplidar", "--motors", "sabertooth", "--duration", "0.5"],
                          capture_output=True, text=True, timeout=30)
    assert proc.returncode == 0, proc.stderr
    assert "lidar  (rplidar): /dev/pts/" in proc.stdout and "motors (sabertooth): /dev/pts/" in proc.stdout
    assert "rowpilot run --lidar rplidar:/dev/pts/" in proc.stdout


def test_describe_prints_the_paths_and_a_run_command():
    server = SimServer(CorridorWorld())
    try:
        text = server.describe()
        assert server.lidar.path in text and server.motors.path in text and server.flags.path in text
        assert "rowpilot run --lidar ascii:" in text
    finally:
        server.close()


def short_field(tmp_path: Path) -> Path:
    from rowpilot.sim.field import DEFAULT_FIELD

    text = DEFAULT_FIELD.read_text().replace("length: 10.0", "length: 3.0")
    assert "length: 3.0" in text
    path = tmp_path / "short.yaml"
    path.write_text(text)
    return path


@pytest.mark.slow
@pytest.mark.parametrize("lidar, motors", [("ascii", "servo-bridge"), ("rplidar", "sabertooth")])
def test_hardware_in_the_loop_completes_one_aisle(tmp_path, lidar, motors):
    # The shipped mission cannot leave an aisle without touching the plant line in its last
    # ~0.4 m (README, "What the original algorithm does"; lockstep and served alike), so the
    # aisle is driven by the opt-in headland mission: through the serial link it must leave the
    # aisle past the bed end with no contact at all.
    pytest.importorskip("rowpilot.sim.world")
    field = short_field(tmp_path)
    links = tmp_path / "serve" / "dev"
    # --link-dir creates the folder (and its parents)
    serve = subprocess.Popen(
        [sys.executable, "-m", "rowpilot", "sim", "serve", str(field), "--lidar", lidar, "--motors", motors, "--link-dir", str(links), "--duration", "45"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        assert wait_until(lambda: (links / "flags").exists(), timeout=20), serve.stderr.read() if serve.poll() is not None else "no ptys"
        capture = tmp_path / "hil.capture.jsonl"
        rc = main(["run", str(TREES_DIR / "mission_headland.yaml"), "--lidar", f"{lidar}:{links / 'lidar'}",
                   "--motors", f"{motors}:{links / 'motors'}", "--flags", str(links / "flags"), "--duration", "26",
                   "--record", str(capture)])
        assert rc == 0
    finally:
        serve.terminate()
        out, err = serve.communicate(timeout=10)
    # sim serve's status lines report the pose every 5 s and at exit, and every collision as it happens.
    xs = [float(line.split("x ")[1].split(" m")[0]) for line in err.splitlines() if line.startswith("t ")]
    hits = [line for line in err.splitlines() if line.startswith("collision")]
    assert xs and max(xs) >= 3.0, err  # past the end of the 3 m beds
    assert not hits, err
    assert len(capture.read_text().splitlines()) > 26 * 40  # about 50 Hz for 26 s, recorded
