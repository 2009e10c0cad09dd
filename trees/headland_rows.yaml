# Opt-in (mission_headland.yaml): follow a row like the original, then turn
# through the headland into the neighbouring aisle. Phases, in /headland/state:
#   FOLLOW  the original's goals (GoalHandler, direction straight) until both
#           side windows at 25 deg see past the bed end: the row ends ahead
#   RUNOUT  steer on the two plant lines fitted from the whole table (still
#           seen beside and behind) until a side window (90/270 deg) runs off
#           its plant line: the robot is level with the bed end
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
  switch: Headland state
  key: headland/state
  cases:
    FOLLOW:
      - {leaf: SetDirection, to: straight}
      - when: {leaf: TableBeyond, angles: [25, 335], spread: 5, beyond: 2000, require: all}
        name: Row ends ahead?
        goto: RUNOUT
    RUNOUT:
      - leaf: FollowLines
      - when: {leaf: TableBeyond, angles: [90, 270], spread: 2, beyond: 1000, require: any}
        name: Level with the bed end?
        do: {leaf: Set, key: headland/elapsed, value: 0.0}
        goto: CLEAR
    CLEAR:
      - {leaf: SetGoals, turning: 0.0, forward: 1.0}
      - when: {leaf: PhaseTimer, seconds: 1.1}
        name: Clear of the line ends?
        do:
          selector: Park or arc
          children:
            - sequence: Go home?
              children:
                - {leaf: AnyFlag, flags: [basketFull, batteryLow, goHomeRequest]}
                - goto: PARKED
            - sequence: To ARC
              children:
                - {leaf: Set, key: headland/elapsed, value: 0.0}
                - goto: ARC
    PARKED:
      - {leaf: SetGoals, turning: 0.0, forward: 0.0}
      - unless: {leaf: AnyFlag, flags: [basketFull, batteryLow, goHomeRequest]}
        name: Resume the turn?
        do: {leaf: Set, key: headland/elapsed, value: 0.0}
        goto: ARC
    ARC:
      - {leaf: ArcGoals, turning: 0.165, forward: 1.0}
      - when: {leaf: PhaseTimer, seconds: 14.7}
        name: Half a turn done?
        goto: ENTER
    ENTER:
      - leaf: FollowLines
      - unless: {leaf: TableBeyond, angles: [90, 130, 230, 270], spread: 2, beyond: 900, require: any}
        name: Back in a row?
        do:
          - leaf: FlipNextTurn
          - {leaf: Increment, name: Count row, remap: {counter: rows_picked}}
        goto: FOLLOW
