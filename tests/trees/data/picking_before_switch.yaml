# Picking, the default module: drive straight down a row; at the row end turn
# towards the next turn until back in a row, then flip the next turn (a
# serpentine) and count the row.
initial:
  picking/state: STRAIGHT

tree:
  sequence: Picking
  memory: false
  children:
    - leaf: Set
      key: module
      value: Picking
    - selector: Picking state
      memory: false
      children:
        - sequence: STRAIGHT
          memory: false
          children:
            - leaf: Check
              key: picking/state
              value: STRAIGHT
            - leaf: SetDirection
              to: straight
            - selector: Row end?
              memory: false
              children:
                - leaf: InRow
                - leaf: Set
                  key: picking/state
                  value: TURNING
        - sequence: TURNING
          memory: false
          children:
            - leaf: SetDirection
              to: next_turn
            - selector: Back in a row?
              memory: false
              children:
                - inverter: Not in row
                  child:
                    leaf: InRow
                - sequence: Next row
                  memory: false
                  children:
                    - leaf: FlipNextTurn
                    - leaf: Increment
                      name: Count row
                      remap: {counter: rows_picked}
                    - leaf: Set
                      key: picking/state
                      value: STRAIGHT
