# The field mission before issue 19, kept to show the switch form (trees/) decides as this did:
# a running_is_success root, and state machines written as selectors of guarded sequences.
# The field mission: every aisle of the field, no contact, closed loop on
# what the LIDAR sees. The original (mission.yaml) steers on nine 1-degree
# feelers and cannot turn; this one fits the plant lines from the whole
# fresh scan (ScanPoints, FitRows), follows the aisle on them, turns in the
# headland closed loop on the bed ends and plant lines (HeadlandTurn),
# stops short of anything in its path (ObstacleStop) and stops in the
# headland after the last aisle. Idle is the original's: it stops the robot
# for armBusy, batteryDead, obstacleWhileTurning and every safety fault.
# Needs a clock (the simulator and `rowpilot run` bind one).
initial:
  direction: 0          # kept for the original's modules (Idle, GoHome)
  next_turn: 1          # the first headland turn: +1 right, -1 left
  initial_turn: 1
  rows_picked: 0        # aisles driven to their end (a row picked is an aisle picked)
  field/aisles: 0       # aisles in the field; 0: the last is found from the scan (no next bed)
  field/headland: 1.5   # m of headland beyond the bed ends it may use to pass an obstacle
  field/aisles_done: 0

tree:
  sequence: Mission
  memory: false
  children:
    - leaf: LidarIn       # bytes -> the 360-entry table and its stamps
    - leaf: FlagsIn
    - leaf: ScanPoints    # fresh table angles -> points ahead/left, m
    - leaf: FitRows       # the plant lines either side
    # A module still at work (a headland turn under way, RUNNING) has done
    # its tick: the leaves after it must still run.
    - running_is_success: This tick's module
      child:
        selector: Module
        memory: false
        children:
          - subtree: ../../../../trees/idle.yaml
          - subtree: field_go_home.yaml   # home on basketFull, batteryLow, goHomeRequest
          - subtree: field_picking.yaml
    - leaf: ObstacleStop  # stop short of anything in the path the goals ask for
    - leaf: MotorsOut     # the original's goals -> servo commands mapping
