# Recovery of the field mission: what a careful operator would try when the
# robot is stopped by an obstacle and does not get on, in order of how long
# it has been stuck (/recover/stuck_s, Stuck: behaviours/recovery.py):
#   0 to 5 s   wait: the modules drive on (ObstacleStop holds the robot;
#              a person walks on, the crate is taken away, a turn's detour
#              finds the way past: PassObstacle passes on whichever side has
#              room within the headland seen)
#   5 to 8 s   back off (in an aisle, picking): reverse, for a fresh look
#   8 s on     try again: the modules drive on; in an aisle, picking, with room
#              beside what stands in the way (canopy reaching in, a crate
#              against one bed), squeezing past it: FollowRow holds the robot
#              off the middle, away from it, until past (SqueezePast)
#   help_after stand still, motors stopped, and call for help (/mission/help,
#              the reason and the place), if something still holds it,
#              until the cause is gone (the path ahead clear again) or the
#              operator presses "resolved"
# For the module selector of trees/field_mission.yaml, after Idle.
initial:
  recover/help_after: 45.0   # s stuck before the call for help (the issue's bound: within 60 s)
  recover/stuck_s: 0.0

tree:
  sequence: Recover
  children:
    - {leaf: Stuck, after: 5.0}
    - selector: What to try
      children:
        - sequence: Call for help
          children:
            - {leaf: Compare, key: recover/stuck_s, op: ">=", other: recover/help_after}
            # only while something holds the robot, or once the call stands (its motors stopped, nothing
            # is held): a robot going again within the episode is not stuck (real field 21 called 0.85 m
            # into the aisle it had just entered, a held pivot freed 6 s before)
            - selector: Held, or called
              children:
                - {leaf: Check, name: "Held?", key: obstacle/blocked, value: true}
                - {leaf: Check, name: "Called?", key: mission/help, op: "!=", value: null}
            - {leaf: Set, key: module, value: Recover}
            - {leaf: SetGoals, turning: 0.0, forward: 0.0}
            - {leaf: CallForHelp, reason: "stopped by an obstacle: no way past"}
        - sequence: Back off
          children:
            - {leaf: Check, key: recover/stuck_s, op: "<", value: 8.0}
            - {leaf: Check, key: field/state, value: FOLLOW}     # in an aisle (a turn keeps its
            - {leaf: Check, key: go_home/phase, value: IDLE}     # frame), picking
            - {leaf: Set, key: module, value: Recover}
            - {leaf: SetGoals, turning: 0.0, forward: -0.4}
        - sequence: Squeeze past
          children:
            - {leaf: Check, key: field/state, value: FOLLOW}
            - {leaf: Check, key: go_home/phase, value: IDLE}
            - success_is_failure: Then drive on   # the way past planned or not, the modules drive
              child: {leaf: SqueezePast}
