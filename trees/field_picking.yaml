# Picking in the field mission: follow the aisle to its end, turn into the
# next aisle through the headland, and stop after the last. One case of the
# switch on /field/state per state:
#   FOLLOW  steer on the fitted plant lines until both lines end behind the
#           robot and nothing ahead says the row goes on (a gap is not an end)
#   TURN    the closed-loop headland turn (field_turn.yaml, phases in
#           /turn/phase); inside the next aisle: flip the turn, FOLLOW;
#           no next aisle: END
#   END     the field's end: stand in the headland
initial:
  field/state: FOLLOW
  turn/phase: DONE

tree:
  sequence: Picking
  children:
    - {leaf: Set, key: module, value: Picking}
    - switch: Field state
      key: field/state
      cases:
        FOLLOW:
          - leaf: FollowRow
          - when: {leaf: RowEnded}
            do:
              - {leaf: Increment, name: Count the aisle, remap: {counter: field/aisles_done}}
              - {leaf: Increment, name: Count the row picked, remap: {counter: rows_picked}}
              - {leaf: Set, key: turn/phase, value: START}
            goto: TURN
        TURN:
          - subtree: field_turn.yaml     # RUNNING while a phase runs; SUCCESS as one ends
          - when: {leaf: Check, key: turn/phase, value: DONE}   # inside the next aisle
            do: {leaf: FlipNextTurn}
            goto: FOLLOW
          - when: {leaf: Check, key: turn/phase, value: END}    # no next aisle: the field's end
            goto: END
        END: {leaf: SetGoals, turning: 0.0, forward: 0.0}
