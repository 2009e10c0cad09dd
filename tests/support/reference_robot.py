"""An independent, direct transcription of arduino-semantics.md, for differential tests of the trees.

Deliberately written as the original's imperative loop, not as a tree, so a
bug in a subtree's YAML and a bug here are unlikely to agree.
"""

from __future__ import annotations

import math
import re

FEELERS = (130, 90, 35, 12, 0, 348, 325, 270, 230)
PACKET = re.compile(rb"A,(\d{3}),(\d{4}),Z")


def logistic(x: float, k: float) -> float:
    return 2 / (1 + math.exp(-k * x)) - 1


class ReferenceRobot:
    def __init__(self) -> None:
        self.data = [0] * 360
        self.pending = b""
        self.direction, self.initial, self.next = 0, 1, 1
        self.rows = 0
        self.picking, self.go_home, self.counter = "STRAIGHT", "INROW", 0
        self.motors = (95, 95)

    def tick(self, lidar: bytes, flags: set[str]) -> dict:
        buf = self.pending + lidar
        for m in PACKET.finditer(buf):
            angle, dist = int(m.group(1)), int(m.group(2))
            if angle > 359:
                continue
            self.data[angle] = 3000 if dist == 0 or dist > 3000 else dist
            if angle == 1:
                self.data[1] = self.data[0]
        a = buf.rfind(b"A")
        self.pending = buf[a:] if a != -1 and len(buf) - a < 12 else b""
        r = [sum(self.data[(f + d) % 360] for d in range(-2, 3)) // 5 for f in FEELERS]
        in_row = r[6] <= 2000 and r[2] <= 2000
        d = self.direction
        lateral = r[1] * (d != 1) - r[7] * (d != -1) + 450 * d
        rotational = r[2] * (d != 1) - r[6] * (d != -1) + 784 * d
        turning = logistic(lateral + rotational, 0.004)
        forward = max(0.0, logistic(r[4] - 800, 0.006))
        if flags & {"armBusy", "batteryDead", "obstacleWhileTurning"}:
            module = "Idle"
            turning = forward = 0.0
        elif flags & {"basketFull", "batteryLow", "goHomeRequest"}:
            module = "GoHome"
            self._go_home(r, in_row)
        else:
            module = "Picking"
            self._picking(in_row)
        left = int(95 - 70 * (forward * 0.35 - 0.5 * turning))
        right = int(95 - 70 * (forward * 0.35 + 0.5 * turning))
        self.motors = (left, right)
        return {
            "module": module,
            "direction": self.direction,
            "next_turn": self.next,
            "rows_picked": self.rows,
            "readings": r,
            "goals": (turning, forward),
            "motors": self.motors,
            "state": {"picking": self.picking, "go_home": self.go_home},
            "counter": self.counter,
        }

    def _picking(self, in_row: bool) -> None:
        if self.picking == "STRAIGHT":
            self.direction = 0
            if not in_row:
                self.picking = "TURNING"
        else:
            self.direction = self.next
            if in_row:
                self.next *= -1
                self.rows += 1
                self.picking = "STRAIGHT"

    def _go_home(self, r: list[int], in_row: bool) -> None:
        if self.go_home == "INROW":
            if in_row:
                if self.direction != 0:
                    self.next *= -1
                self.direction = 0
            elif self.next != self.initial:
                self.direction = self.initial
                self.go_home = "TURNTOHOME"
            else:
                self.direction = self.next
        elif self.go_home == "TURNTOHOME":
            side = r[6] if self.direction == 1 else r[2] if self.direction == -1 else 0
            if 1000 < side < 2500:
                self.go_home = "OUTOFROW"
        else:
            self.counter += 1
            self.direction = self.next if self.counter > 900 else 0
            if self.counter >= 1000:
                self.counter = 0
