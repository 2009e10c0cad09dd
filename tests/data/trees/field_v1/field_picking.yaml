# Picking in the field mission: follow the aisle to its end, turn into the
# next aisle through the headland, and stop after the last. State in
# /field/state:
#   FOLLOW  steer on the fitted plant lines until both lines end behind the
#           robot and nothing ahead says the row goes on (a gap is not an end)
#   TURN    the closed-loop headland turn (field_turn.yaml, phases in
#           /turn/phase); inside the next aisle: flip the turn, FOLLOW;
#           no next aisle: END
#   END     the field's end: stand in the headland
initial:
  field/state: FOLLOW
  turn/phase: DONE
  field/end_checked: false

tree:
  sequence: Picking
  memory: false
  children:
    - leaf: Set
      key: module
      value: Picking
    - selector: Where after an answer
      memory: false
      children:
        - sequence: Not in a turn
          memory: false
          children:
            - inverter: Not turning
              child:
                leaf: Check
                key: field/state
                value: TURN
            - failure_is_success: Answer taken
              child:
                leaf: Answered
                name: "Answered (nothing to re-judge)?"
                settle: 0.0
        - inverter: No answer to judge
          child:
            leaf: Answered
        - sequence: Put back in an aisle
          memory: false
          children:
            - leaf: Check
              key: field/state
              value: TURN
            - leaf: BetweenLines
            - leaf: SetGoals
              turning: 0.0
              forward: 0.0
            - selector: Counted once
              memory: false
              children:
                - inverter: Another aisle
                  child:
                    leaf: InAisleLeft
                - sequence: Take the count back
                  memory: false
                  children:
                    - leaf: Increment
                      name: Uncount the aisle
                      by: -1
                      remap: {counter: field/aisles_done}
                    - leaf: Increment
                      name: Uncount the row picked
                      by: -1
                      remap: {counter: rows_picked}
            - leaf: KeepSweep
            - leaf: Set
              key: turn/phase
              value: DONE
            - leaf: Set
              key: turn/unclear
              value: false
            - leaf: Set
              key: field/state
              value: FOLLOW
        - leaf: Success
          name: Where it was
    - selector: Field state
      memory: false
      children:
        - sequence: FOLLOW
          memory: false
          children:
            - leaf: Check
              key: field/state
              value: FOLLOW
            - leaf: FollowRow
            - selector: Row end?
              memory: false
              children:
                - inverter: Not yet
                  child:
                    leaf: RowEnded
                    min_out: 0.0
                - sequence: To TURN
                  memory: false
                  children:
                    - leaf: Increment
                      name: Count the aisle
                      remap: {counter: field/aisles_done}
                    - leaf: Increment
                      name: Count the row picked
                      remap: {counter: rows_picked}
                    - leaf: Set
                      key: turn/phase
                      value: START
                    - leaf: Set
                      key: field/state
                      value: TURN
        - sequence: TURN
          memory: false
          children:
            - leaf: Check
              key: field/state
              value: TURN
            - selector: Turn stalled?      # (the switch form's watchdog: a turn not done in 600 s)
              memory: false
              children:
                - inverter: Not stalled
                  child:
                    sequence: Turn stalled
                    memory: false
                    children:
                      - leaf: Check
                        key: turn/unclear
                        value: false
                      - leaf: TickedFor
                        name: Turning for 600 s?
                        seconds: 600.0
                - sequence: Call
                  memory: false
                  children:
                    - leaf: SetGoals
                      turning: 0.0
                      forward: 0.0
                    - leaf: CallForHelp
                      name: Call
                      reason: headland turn not done in 600 s
                    - leaf: Set
                      key: field/state
                      value: FOLLOW
            - subtree: ../../../../trees/field_turn.yaml
            - selector: Turned?
              memory: false
              children:
                - sequence: Into the next aisle
                  memory: false
                  children:
                    - leaf: Check
                      key: turn/phase
                      value: DONE
                    - leaf: FlipNextTurn
                    - leaf: Set
                      key: field/state
                      value: FOLLOW
                - sequence: The field's end
                  memory: false
                  children:
                    - leaf: Check
                      key: turn/phase
                      value: END
                    - leaf: Set
                      key: field/state
                      value: END
                - leaf: Success
                  name: Still turning
        - sequence: END
          memory: false
          children:
            - leaf: Check
              key: field/state
              value: END
            - selector: Aisles left?
              memory: false
              children:
                - inverter: None left
                  child:
                    sequence: Aisles left
                    memory: false
                    children:
                      - leaf: Check
                        key: field/end_checked
                        value: false
                      - leaf: AislesLeft
                - sequence: Call and FOLLOW
                  memory: false
                  children:
                    - leaf: SetGoals
                      turning: 0.0
                      forward: 0.0
                    - leaf: CallForHelp
                      name: Call
                      reason: "the field's end unclear: aisles seen beside were never picked"
                    - leaf: Set
                      key: field/end_checked
                      value: true
                    - leaf: Set
                      key: field/state
                      value: FOLLOW
            - leaf: SetGoals
              turning: 0.0
              forward: 0.0
