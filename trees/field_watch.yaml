# The field watch of the field mission: a robot that has lost the field stops and
# says so, never drives on blind and never stands silently (behaviours/watch.py,
# estimation/fieldwatch.py). For the module selector of trees/field_mission.yaml,
# after Idle, before every module; each sign, checked every tick, stops the robot
# and calls for help (/mission/help) with its reason while it holds:
#   beyond the field   the pose estimate more than the headland the mission may use
#                      (field/headland) past the plant lines' ends, the start or home,
#                      or more than half an aisle (+ 0.25 m) past the outermost line seen
#   rows unseen        no plant line in any scan for 10 s (RowsUnseen's seconds: the scan
#                      passes over or under the plants, or the robot is off them)
#   scan rides along   driving 2 m along the plant lines, their ends kept their place in
#                      the robot frame (EndsRideAlong: a tilted LIDAR's horizon on the
#                      plants' tops or the ground, or treads slipping): the scan is not the field
#   aisle too long     followed farther along this aisle than 1.25 times the longest
#                      aisle before it, plus 2 m (AisleTooLong): in continuous plant
#                      lines with no bed end in reach the scan is the same wherever the
#                      robot stands, so a robot pinned by something the LIDAR does not
#                      see dead-reckons on; none before the first aisle is finished
#   no progress        the pose estimate still for 50 s with no call standing (NoProgress's
#                      seconds: after field_recover.yaml's 45 s at an obstacle, within 60 s),
#                      other than at home while a flag holds it there or at the field's
#                      end (a leaf waiting for what never goes)
# A call ends when its sign goes (the rows come back in sight, the robot is back on the field), or
# when the operator presses "resolved": the counts start afresh.
tree:
  selector: Field watch
  children:
    - sequence: Beyond the field
      children:
        - {leaf: BeyondField}
        - {leaf: Set, key: module, value: Watch}
        - {leaf: SetGoals, turning: 0.0, forward: 0.0}
        - {leaf: CallForHelp, reason: "beyond the field's known edge"}
    - sequence: Rows unseen
      children:
        - {leaf: RowsUnseen, seconds: 10.0}
        - {leaf: Set, key: module, value: Watch}
        - {leaf: SetGoals, turning: 0.0, forward: 0.0}
        - {leaf: CallForHelp, reason: "cannot see the plant rows"}
    - sequence: Scan rides along
      children:
        - {leaf: EndsRideAlong}
        - {leaf: Set, key: module, value: Watch}
        - {leaf: SetGoals, turning: 0.0, forward: 0.0}
        - {leaf: CallForHelp, reason: "the scan is not the field: the plant lines ride along with the robot (a tilted LIDAR, slipping treads)"}
    - sequence: Aisle too long
      children:
        - {leaf: AisleTooLong, factor: 1.25, slack: 2.0}
        - {leaf: Set, key: module, value: Watch}
        - {leaf: SetGoals, turning: 0.0, forward: 0.0}
        - {leaf: CallForHelp, reason: "farther along this aisle than any before it: is the robot moving? (pinned by something the LIDAR does not see, or its treads slipping)"}
    - sequence: No progress
      children:
        - selector: Not at the field's end
          children:
            - inverter: Not END
              child: {leaf: Check, key: field/state, value: END}
            - inverter: Going home
              child: {leaf: Check, key: go_home/phase, value: IDLE}
        - inverter: Not at home
          child: {leaf: Check, key: go_home/phase, value: AT_HOME}
        - {leaf: NoProgress, seconds: 50.0}
        - {leaf: Set, key: module, value: Watch}
        - {leaf: SetGoals, turning: 0.0, forward: 0.0}
        - {leaf: CallForHelp, reason: "no progress: standing still with nothing to wait for"}
