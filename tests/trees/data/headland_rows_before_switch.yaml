# Opt-in (mission_headland.yaml): follow a row like the original, then turn
# through the headland into the neighbouring aisle. Phases, in
# /headland/state:
#   FOLLOW  the original's goals (GoalHandler, direction straight) until both
#           side windows at 25 deg see past the bed end: the row ends ahead
#   RUNOUT  steer on the two plant lines fitted from the whole table (they
#           are still seen beside and behind) until a side window (90/270
#           deg) runs off its plant line: the robot is level with the bed end
#   CLEAR   straight ahead for a moment, so the tail clears the line ends
#   ARC     a fixed arc of half the aisle pitch towards the next turn
#   ENTER   steer on plant lines fitted from the table until the side and
#           side-back windows (90/270, 130/230 deg) all see plant lines:
#           back in a row; flip the next turn, count the row, FOLLOW
#   PARKED  a go-home flag was set at the row end: stand still in the
#           headland (Picking resumes the turn when the flag clears)
# Every test reads window medians of the LIDAR table, so one no-return
# sample does not end a phase.
initial:
  headland/state: FOLLOW
  headland/elapsed: 0.0

tree:
  selector: Headland state
  memory: false
  children:
    - sequence: FOLLOW
      memory: false
      children:
        - leaf: Check
          key: headland/state
          value: FOLLOW
        - leaf: SetDirection
          to: straight
        - selector: Row ends ahead?
          memory: false
          children:
            - inverter: Not yet
              child:
                leaf: TableBeyond
                angles: [25, 335]
                spread: 5
                beyond: 2000
                require: all
            - leaf: Set
              key: headland/state
              value: RUNOUT
    - sequence: RUNOUT
      memory: false
      children:
        - leaf: Check
          key: headland/state
          value: RUNOUT
        - leaf: FollowLines
        - selector: Level with the bed end?
          memory: false
          children:
            - inverter: Not yet
              child:
                leaf: TableBeyond
                angles: [90, 270]
                spread: 2
                beyond: 1000
                require: any
            - sequence: To CLEAR
              memory: false
              children:
                - leaf: Set
                  key: headland/elapsed
                  value: 0.0
                - leaf: Set
                  key: headland/state
                  value: CLEAR
    - sequence: CLEAR
      memory: false
      children:
        - leaf: Check
          key: headland/state
          value: CLEAR
        - leaf: SetGoals
          turning: 0.0
          forward: 1.0
        - selector: Clear of the line ends?
          memory: false
          children:
            - inverter: Not yet
              child:
                leaf: PhaseTimer
                seconds: 1.1
            - sequence: Go home?
              memory: false
              children:
                - leaf: AnyFlag
                  flags: [basketFull, batteryLow, goHomeRequest]
                - leaf: Set
                  key: headland/state
                  value: PARKED
            - sequence: To ARC
              memory: false
              children:
                - leaf: Set
                  key: headland/elapsed
                  value: 0.0
                - leaf: Set
                  key: headland/state
                  value: ARC
    - sequence: PARKED
      memory: false
      children:
        - leaf: Check
          key: headland/state
          value: PARKED
        - selector: Still going home?
          memory: false
          children:
            - sequence: Stand
              memory: false
              children:
                - leaf: AnyFlag
                  flags: [basketFull, batteryLow, goHomeRequest]
                - leaf: SetGoals
                  turning: 0.0
                  forward: 0.0
            - sequence: Resume the turn
              memory: false
              children:
                - leaf: SetGoals
                  turning: 0.0
                  forward: 0.0
                - leaf: Set
                  key: headland/elapsed
                  value: 0.0
                - leaf: Set
                  key: headland/state
                  value: ARC
    - sequence: ARC
      memory: false
      children:
        - leaf: Check
          key: headland/state
          value: ARC
        - leaf: ArcGoals
          turning: 0.165
          forward: 1.0
        - selector: Half a turn done?
          memory: false
          children:
            - inverter: Not yet
              child:
                leaf: PhaseTimer
                seconds: 14.7
            - leaf: Set
              key: headland/state
              value: ENTER
    - sequence: ENTER
      memory: false
      children:
        - leaf: Check
          key: headland/state
          value: ENTER
        - leaf: FollowLines
        - selector: Back in a row?
          memory: false
          children:
            - leaf: TableBeyond
              name: Not yet
              angles: [90, 130, 230, 270]
              spread: 2
              beyond: 900
              require: any
            - sequence: Next row
              memory: false
              children:
                - leaf: FlipNextTurn
                - leaf: Increment
                  name: Count row
                  remap: {counter: rows_picked}
                - leaf: Set
                  key: headland/state
                  value: FOLLOW
