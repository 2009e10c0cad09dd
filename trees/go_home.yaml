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
  children:
    - {leaf: AnyFlag, name: "GoHome?", flags: [basketFull, batteryLow, goHomeRequest]}
    - {leaf: Set, key: module, value: GoHome}
    - switch: GoHome state
      key: go_home/state
      cases:
        INROW:
          selector: In row or at row end
          children:
            - sequence: Follow row
              children:
                - leaf: InRow
                - unless: {leaf: Check, key: direction, value: 0}
                  name: Came out of a turn?
                  do: {leaf: FlipNextTurn}
                - {leaf: SetDirection, to: straight}
            - sequence: Turn home
              children:
                - {leaf: Compare, key: next_turn, op: "!=", other: initial_turn}
                - {leaf: SetDirection, to: initial_turn}
                - goto: TURNTOHOME
            - {leaf: SetDirection, to: next_turn}
        TURNTOHOME:
          when: {leaf: ReadingInRange, feeler: sideFrontOfDirection, above: 1000, below: 2500}
          name: Headland seen?
          goto: OUTOFROW
        OUTOFROW:
          - {leaf: Increment, name: Count, remap: {counter: go_home/counter}}
          - selector: Heading
            children:
              - sequence: Turn after 900
                children:
                  - {leaf: Check, key: go_home/counter, op: ">", value: 900}
                  - {leaf: SetDirection, to: next_turn}
              - {leaf: SetDirection, to: straight}
          - unless: {leaf: Check, key: go_home/counter, op: "<", value: 1000}
            name: Wrap at 1000
            do: {leaf: Set, key: go_home/counter, value: 0}
