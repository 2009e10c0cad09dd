# GoHome, chosen when the basket is full, the battery low or home requested.
# INROW: follow the row; at a row end either turn like Picking or, after an
# odd number of row ends, turn towards home (TURNTOHOME) until the side-front
# reading on that side sees the headland (1000..2500 mm), then OUTOFROW:
# straight ahead, turning towards the next turn once the counter passes 900.
initial:
  go_home/state: INROW
  go_home/counter: 0

tree:
  sequence: GoHome
  memory: false
  children:
    - leaf: AnyFlag
      name: GoHome?
      flags: [basketFull, batteryLow, goHomeRequest]
    - leaf: Set
      key: module
      value: GoHome
    - selector: GoHome state
      memory: false
      children:
        - sequence: INROW
          memory: false
          children:
            - leaf: Check
              key: go_home/state
              value: INROW
            - selector: In row or at row end
              memory: false
              children:
                - sequence: Follow row
                  memory: false
                  children:
                    - leaf: InRow
                    - selector: Came out of a turn?
                      memory: false
                      children:
                        - leaf: Check
                          key: direction
                          value: 0
                        - leaf: FlipNextTurn
                    - leaf: SetDirection
                      to: straight
                - sequence: Turn home
                  memory: false
                  children:
                    - leaf: Compare
                      key: next_turn
                      op: "!="
                      other: initial_turn
                    - leaf: SetDirection
                      to: initial_turn
                    - leaf: Set
                      key: go_home/state
                      value: TURNTOHOME
                - leaf: SetDirection
                  to: next_turn
        - sequence: TURNTOHOME
          memory: false
          children:
            - leaf: Check
              key: go_home/state
              value: TURNTOHOME
            - selector: Headland seen?
              memory: false
              children:
                - inverter: Not yet
                  child:
                    leaf: ReadingInRange
                    feeler: sideFrontOfDirection
                    above: 1000
                    below: 2500
                - leaf: Set
                  key: go_home/state
                  value: OUTOFROW
        - sequence: OUTOFROW
          memory: false
          children:
            - leaf: Increment
              name: Count
              remap: {counter: go_home/counter}
            - selector: Heading
              memory: false
              children:
                - sequence: Turn after 900
                  memory: false
                  children:
                    - leaf: Check
                      key: go_home/counter
                      op: ">"
                      value: 900
                    - leaf: SetDirection
                      to: next_turn
                - leaf: SetDirection
                  to: straight
            - selector: Wrap at 1000
              memory: false
              children:
                - leaf: Check
                  key: go_home/counter
                  op: "<"
                  value: 1000
                - leaf: Set
                  key: go_home/counter
                  value: 0
