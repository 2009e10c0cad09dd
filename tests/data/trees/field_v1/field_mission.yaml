# The field mission's state machines before issue 19, kept to show the switch form (trees/) decides as
# this does: each state machine a selector of guarded sequences (25 memory: false composites). The root
# and the headland turn's leaves are today's (trees/field_turn.yaml); the root was running_is_success,
# which stops a running turn every tick (rowpilot validate warns of it now).
# The field mission: every aisle of the field, no contact, closed loop on
# what the LIDAR sees. The original (mission.yaml) steers on nine 1-degree
# feelers and cannot turn; this one fits the plant lines from the whole
# fresh scan (ScanPoints, FitRows: one line finder, once a scan), follows the
# aisle on them, turns in the headland closed loop on the bed ends and plant
# lines (field_turn.yaml),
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
  field/lane: 0.5       # m from the bed ends to the middle of the lane a headland turn drives along
  field/aisles_done: 0
  field/turned_back: false   # the field's end found on one side, the robot turned back (TurnBack)

tree:
  # Sense, decide, act, every tick (py_trees' parallel of its ROS tutorials, never synchronised):
  # a module still at work (a headland turn, a trip home) stays RUNNING, and the leaves that act
  # on its goals still run after it.
  parallel: Mission
  synchronise: false
  children:
    - sequence: Sense
      children:
        - leaf: LidarIn       # bytes -> the 360-entry table and its stamps
        - leaf: FlagsIn
        - leaf: ScanPoints    # fresh table angles -> points ahead/left, m
        - leaf: FitRows       # the plant lines either side
        - leaf: Localise      # where the robot is (GoHome's route, a call for help's place)
        - leaf: SeenAcross    # the plant lines seen across from the aisles, the aisles it was in
    - selector: Decide or stop
      children:
        - selector: Module
          children:
            - sequence: Idle unless calling   # (issue 21's: not while a call for help stands)
              children:
                - inverter: No call standing
                  child: {leaf: CallStanding}
                - subtree: ../../../../trees/idle.yaml
            - subtree: ../../../../trees/field_watch.yaml     # (issue 21's, shared with the switch form)
            - subtree: ../../../../trees/field_recover.yaml   # (issue 20's, shared with the switch form)
            - subtree: field_go_home.yaml   # home on basketFull, batteryLow, goHomeRequest
            - subtree: field_picking.yaml
        - leaf: Set              # no module ran (a state no branch handles): raise
          name: Nothing decided  # the fault, so MotorsOut writes the stop
          key: faults/tree_failed
          value: true
    - sequence: Act
      children:
        - leaf: ObstacleStop  # stop short of anything in the path the goals ask for
        - leaf: MotorsOut     # the original's goals -> servo commands mapping
          stop_on: [/faults/lidar_stale, /faults/tick_late, /faults/link_down, /faults/tree_failed, /mission/help]
