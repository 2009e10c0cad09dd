# The call-for-help plumbing's test tree (tests/app/test_help_sim.py): drive straight ahead; when
# ObstacleStop has held the robot for 5 s, stand still and call for help (MotorsOut stops on
# /mission/help). It drives on when the obstacle goes (the branch clears, so does the call) or when
# "resolved" is pressed. The wait is a PhaseTimer on a key: this project keeps state on the blackboard,
# as a running_is_success above the drive stops its branch between ticks.
keys:
  /test/blocked_for: "s the drive has been blocked"
initial:
  obstacle/blocked: false
  test/blocked_for: 0.0
tree:
  sequence: Straight on
  memory: false
  children:
    - leaf: LidarIn
    - leaf: FlagsIn
    - leaf: ScanPoints
    - running_is_success: This tick's drive   # a call standing (RUNNING) has done its tick
      child:
        sequence: Drive
        memory: false
        children:
          - leaf: SetGoals          # what it wants; ObstacleStop judges it (blocked: the last tick's verdict)
            turning: 0.0
            forward: 1.0
          - selector: Clear, wait, or call
            memory: false
            children:
              - sequence: Clear
                memory: false
                children:
                  - inverter: Not blocked
                    child: {leaf: Check, key: obstacle/blocked, value: true}
                  - {leaf: Set, key: test/blocked_for, value: 0.0}
              - inverter: Waiting
                child: {leaf: PhaseTimer, seconds: 5.0, remap: {elapsed: /test/blocked_for}}
              - sequence: Call until answered, then wait again
                memory: false
                children:
                  - leaf: CallForHelp
                    reason: blocked ahead
                  - {leaf: Set, key: test/blocked_for, value: 0.0}
    - leaf: ObstacleStop
    - leaf: MotorsOut
      stop_on: [/mission/help]
