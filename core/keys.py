"""Every blackboard key rowpilot uses, named in one place.

Leaves default their ports to these keys; a tree file may remap a port to any
other key listed here (or declared in the tree file's ``keys:`` section).
The docs' key table (docs/reference/keys.md, ``rowpilot keys``) is generated from :data:`KEYS`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, NewType

from rowpilot.core.values import FlagName

#: A parameter that names a blackboard key (checked and remapped by the loader).
KeyName = NewType("KeyName", str)


@dataclass(frozen=True)
class Key:
    name: str  # absolute blackboard name
    type: str  # what the value is, for the docs
    doc: str
    values: tuple | None = None  # the only values a state key may hold (tree files are checked against them)
    #: what a tree file's ``initial:`` value must be, beyond a scalar's type (``list[FlagName]``)
    annotation: Any = None
    #: changes nearly every tick (with the scan, the motion): a change of it alone is no news to a display
    noisy: bool = False

    @property
    def scalar(self) -> Any:
        """What a tree file's ``initial:`` value must be (int, float, bool, str, or :attr:`annotation`)."""
        if self.annotation is not None:
            return self.annotation
        return {"int": int, "float": float, "bool": bool, "str": str}.get(self.type)


def _k(name: str, type_: str, doc: str, values: tuple | None = None, annotation: Any = None) -> str:
    KEYS[name] = Key(name, type_, doc, values, annotation)
    return name


KEYS: dict[str, Key] = {}

# LIDAR input
LIDAR_TABLE = _k("/lidar/table", "numpy int32[360]", "distance in mm per whole degree, CCW, 0 = ahead; never wiped")
READINGS = _k("/lidar/readings", "tuple[int, ...] (9)", "feeler readings, in arduino-semantics.md order")
LIDAR_ACCEPTED = _k("/lidar/accepted", "int", "well-formed packets decoded since start")
LIDAR_DROPPED = _k("/lidar/dropped", "int", "malformed or truncated frames dropped since start")
LIDAR_BYTES_DROPPED = _k("/lidar/bytes_dropped", "int", "bytes that were not part of an accepted packet")
LIDAR_LAST_PACKET = _k("/lidar/last_packet", "float", "monotonic time of the last accepted packet (-inf before any)")
LIDAR_STAMPS = _k("/lidar/stamps", "numpy float64[360]", "clock time each table angle was last refreshed (-inf never; see freshness.py)")
LIDAR_WINDOWS = _k("/lidar/windows", "tuple[tuple[int, ...], ...]", "table windows leaves other than LidarIn read (registered at setup); LidarIn judges them too")
LIDAR_STALE = _k("/faults/lidar_stale", "bool", "fault: a window a leaf reads has no fresh majority, or no fresh full turn since it had (see freshness.py)")

# Flags
FLAGS = _k("/flags", "frozenset[str]", "flags set this tick (basketFull, batteryLow, armBusy, ...)")

# Shared navigation state (all modules share these, as on the original robot)
DIRECTION = _k("/direction", "int", "current direction: -1 left, 0 straight, +1 right")
NEXT_TURN = _k("/next_turn", "int", "the turn to take at the next row end")
INITIAL_TURN = _k("/initial_turn", "int", "the first turn of the mission; GoHome compares next_turn with it")
ROWS_PICKED = _k("/rows_picked", "int", "returns to 'in a row' counted so far")
MODULE = _k("/module", "str", "the module that ran this tick: Idle, Watch (the field watch's call for help), Recover, GoHome, Picking or Demo")

# Goals and motors
GOALS = _k("/goals", "Goals(turning, forward)", "movement goals: turning -1..1 (positive = left), forward 0..1")
MOTORS = _k("/motors/command", "MotorCommand(left, right)", "the last servo command written to each motor")
MOTORS_RAW = _k("/motors/raw", "tuple[float, float]", "the untruncated servo commands of this tick")

# Module state machines (persist while other modules run)
PICKING_STATE = _k("/picking/state", "str", "Picking state: STRAIGHT or TURNING", ("STRAIGHT", "TURNING"))
GO_HOME_STATE = _k("/go_home/state", "str", "GoHome state: INROW, TURNTOHOME or OUTOFROW", ("INROW", "TURNTOHOME", "OUTOFROW"))
GO_HOME_COUNTER = _k("/go_home/counter", "int", "GoHome's OUTOFROW counter")
HEADLAND_STATE = _k("/headland/state", "str", "opt-in headland mission: FOLLOW, RUNOUT, CLEAR, ARC, ENTER or PARKED",
                    ("FOLLOW", "RUNOUT", "CLEAR", "ARC", "ENTER", "PARKED"))
HEADLAND_ELAPSED = _k("/headland/elapsed", "float", "opt-in headland mission: seconds spent in the current timed phase")

# The field mission (trees/field_mission.yaml): scan points, plant lines, headland turns, obstacles
SCAN_POINTS = _k("/scan/points", "numpy float64[2, n]", "field mission: fresh LIDAR points in the robot frame, m (x ahead, y left), de-skewed")
SCAN_TIME = _k("/scan/time", "float", "field mission: clock time /scan/points was computed at")
ROW_LINES = _k("/rows/lines", "PlantLines(direction, lines, time, found)", "field mission: every plant line of the "
               "last scan (the one finder, estimation/plantlines.py): their direction in the robot frame and each line's "
               "offset, points and extent, m")
ROW_FIT = _k("/rows/fit", "AisleFit", "field mission: the aisle's plant line either side of the robot, from /rows/lines (rows.py)")
FIELD_STATE = _k("/field/state", "str", "field mission: FOLLOW, TURN or END", ("FOLLOW", "TURN", "END"))
FIELD_AISLES = _k("/field/aisles", "int", "field mission parameter: aisles in the field, 0 = find the last from the scan")
FIELD_LANE = _k("/field/lane", "float", "field mission parameter: m from the bed ends to the middle of the headland lane a turn drives along")
FIELD_HEADLAND = _k("/field/headland", "float", "field mission parameter: m of headland it may use beyond the bed ends")
AISLES_DONE = _k("/field/aisles_done", "int", "field mission: aisles driven to their end")
FIELD_ACROSS = _k("/field/across", "Across(lines, visited)", "field mission: the plant lines seen across from inside "
                  "the aisles (rows frame y, in pitches) and the aisles the robot was in (SeenAcross')")
FIELD_END_CHECKED = _k("/field/end_checked", "bool", "field mission: the field's end called for help once, aisles "
                       "seen and not picked (AislesLeft): it ends the next time")
TURNED_BACK = _k("/field/turned_back", "bool", "field mission: the field's end was found on the side first turned to, "
                 "and the robot turned back for the aisles beyond its start aisle (one sweep each way)")
FIELD_END = _k("/field/end", "str", "field mission: why it ended (all the aisles field/aisles counts, the field's end "
                "on both sides, an outer start, a trip back that found no aisle); empty while at work")
TURN_BACK = _k("/turn/back", "int | None", "field mission: asks the headland turn to turn to the other side, past this "
               "many aisles (done) to the one beyond; None once TrackHeadland applied it")
TURN_SKIP = _k("/turn/skip", "int | None", "field mission: the next headland turn passes over this many aisles (done) "
               "on its side to the one beyond (a robot put back in an aisle during a turn back); None once TrackHeadland applied it")
TURN_PHASE = _k("/turn/phase", "str", "field mission: headland turn phase: START, PIVOT_OUT, CROSS, PIVOT_IN, ENTER, DONE or END",
                ("START", "PIVOT_OUT", "CROSS", "PIVOT_IN", "ENTER", "DONE", "END"))
TURN_POSE = _k("/turn/pose", "HeadlandPose(s, c, psi)", "field mission: the robot in the headland frame: s m out of the bed ends, c m left of the aisle left, heading psi rad")
TURN_MAP = _k("/turn/map", "HeadlandMap(side, width, lines, target, found, last, started)", "field mission: what the headland turn knows of the field: the side it turns to, the plant lines across, the next aisle's middle (estimation/headland.py)")
TURN_UNCLEAR = _k("/turn/unclear", "bool", "field mission: the headland turn found no next aisle but could not tell "
                  "the field's end (bed ends or view unclear, EndClear): it stands and calls for help")
TURN_LANE = _k("/turn/lane", "float", "field mission: m from the bed ends the headland turn drives along now (the usual lane, or a detour past an obstacle)")
OBSTACLE_AHEAD = _k("/obstacle/ahead", "float", "field mission: m from the robot's front to the nearest point in the straight strip ahead (inf: none); ObstacleStop judges the path asked")
OBSTACLE_BLOCKED = _k("/obstacle/blocked", "bool", "field mission: the motion asked was stopped for an obstacle")
HELP_AFTER = _k("/recover/help_after", "float", "field mission parameter: s stuck at an obstacle before the recovery "
                "stands still and calls for help (trees/field_recover.yaml)")
STUCK_S = _k("/recover/stuck_s", "float", "field mission: s since the robot was first stopped by an obstacle without "
             "getting on since (0: not stuck; Stuck, behaviours/recovery.py)")

SIDESTEP = _k("/recover/sidestep", "Sidestep(bias, aisle, direction, x_from, x_to) | None",
              "field mission: squeezing past what stands in the aisle: FollowRow holds the robot bias m left of the "
              "aisle's middle while the pose is in that aisle, that way along the rows, from x_from to x_to "
              "(Sidestep, behaviours/recovery.py)")

# Where the robot is, without GPS (behaviours/pose.py) and the field GoHome (trees/field_go_home.yaml)
POSE = _k("/pose/estimate", "Pose(x, y, heading)", "dead-reckoned pose in the rows frame: x m along the rows from the start, y m left of the start aisle's centre, heading rad")
POSE_LATTICE = _k("/pose/lattice", "Lattice(aisle_width, pitch, x_lo, x_hi)", "what the localiser measured of the field: aisle width, pitch, bed ends' x (None until seen)")
POSE_AISLE = _k("/pose/aisle", "int", "the nearest aisle by the pose estimate: 0 the start aisle, counting to the right")
POSE_PUT_IN = _k("/pose/put_in", "PutIn(aisle, answers)",
                 "the aisle a call for help asks the operator to put the robot in (the field's end: the nearest aisle "
                 "left): at that call's answer the localiser takes the robot to be in it, not in the aisle nearest "
                 "where it stood")
GO_HOME_FLAGS = _k("/go_home/flags", "list[str]", "field GoHome: the flags that send the robot home (any one raised), "
                   "declared once in the tree's initial:", annotation=list[FlagName])
HOME_X = _k("/go_home/home_x", "float", "where home is: m along the rows from the start pose (an operator's figure; rowpilot sim passes the field's)")
HOME_AISLE = _k("/go_home/home_aisle", "int", "where home is: aisles to the right of the start aisle")
GO_HOME_PHASE = _k("/go_home/phase", "str", "field GoHome: IDLE, OUT (to home), AT_HOME (waiting while the flag is raised) or BACK",
                   ("IDLE", "OUT", "AT_HOME", "BACK"))
GO_HOME_ROUTE = _k("/go_home/route", "tuple[Leg, ...]", "field GoHome: the legs (turns and straight lines, rows frame) of the route being driven")
GO_HOME_LEG = _k("/go_home/leg", "int", "field GoHome: index of the leg being driven")
GO_HOME_LEFT = _k("/go_home/left", "Pose(x, y, heading)", "field GoHome: the pose the robot left its aisle from, to return to")

# Calls for help (behaviours/help.py; shown by every display, run by --on-help, answered by the operator)
HELP = _k("/mission/help", "Help(reason, x, y, aisle, since) | None",
          "the call for help: why the robot stands still and where (rows frame, clock time); None: no call")
HELP_RESOLVED = _k("/mission/help_resolved", "bool",
                   "the operator pressed 'resolved' (web page, live view 'r', sim --operator); CallForHelp clears it")
HELP_ANSWERS = _k("/mission/answers", "int",
                  "calls for help the operator answered ('resolved' pressed) since the start: the robot may have been "
                  "moved; what held an estimate across the answer starts afresh (Answered, Localise)")
HELP_JUDGED = _k("/mission/answers_judged", "int",
                 "the answers a branch of the tree has re-judged the robot's place after (Answered): one count for the "
                 "whole tree, so an answer is judged once, by whichever module runs when it comes")

# Run-time safety (written by the runner, read by the tree)
TICK_LATE = _k("/faults/tick_late", "bool", "fault: the last tick started more than 5 periods late")
LINK_DOWN = _k("/faults/link_down", "bool", "fault: a LIDAR, motor or flag port failed, or the flag controller went quiet")
TREE_FAILED = _k("/faults/tree_failed", "bool", "fault: no module ran this tick, or the last tick's root failed or did not tick MotorsOut")


#: Keys that change nearly every tick: ``replay --render --changed`` does not count a change of them as news.
NOISY = (LIDAR_TABLE, READINGS, LIDAR_ACCEPTED, LIDAR_DROPPED, LIDAR_BYTES_DROPPED, LIDAR_LAST_PACKET, LIDAR_STAMPS,
         GOALS, MOTORS_RAW, GO_HOME_COUNTER, HEADLAND_ELAPSED, SCAN_POINTS, SCAN_TIME, ROW_LINES, ROW_FIT, TURN_POSE,
         TURN_MAP, OBSTACLE_AHEAD, POSE, POSE_LATTICE)
for _name in NOISY:
    KEYS[_name] = replace(KEYS[_name], noisy=True)


def describe(name: str) -> Key:
    """The declaration of ``name``; KeyError names the unknown key."""
    return KEYS[name]


def markdown_table() -> str:
    """The key table (``rowpilot keys``, docs/reference/keys.md), generated so it cannot drift from this module."""
    rows = ["| key | value | meaning |", "|---|---|---|"]
    rows += [f"| `{k.name}` | {k.type} | {k.doc} |" for k in KEYS.values()]
    return "\n".join(rows)
