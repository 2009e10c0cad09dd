# Picking, the default module: drive straight down a row; at the row end turn
# towards the next turn until back in a row, then flip the next turn (a
# serpentine) and count the row.
initial:
  picking/state: STRAIGHT

tree:
  sequence: Picking
  children:
    - {leaf: Set, key: module, value: Picking}
    - switch: Picking state
      key: picking/state
      cases:
        STRAIGHT:
          - {leaf: SetDirection, to: straight}
          - unless: {leaf: InRow}
            goto: TURNING
        TURNING:
          - {leaf: SetDirection, to: next_turn}
          - when: {leaf: InRow}
            do:
              - leaf: FlipNextTurn
              - {leaf: Increment, name: Count row, remap: {counter: rows_picked}}
            goto: STRAIGHT
