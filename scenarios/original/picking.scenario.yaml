# arduino-semantics.md, Picking: STRAIGHT until out of a row, then TURNING
# towards the next turn until back in a row, which flips the next turn and
# counts a row picked. "mock" sweeps the hallway mock scans, no flag raised.
scenario: with no flag the original picks, turning at each row end and counting rows
tree: ../../trees/mission.yaml
world:
  capture: ../../tests/data/conformance/mock.capture.jsonl
expect:
  - always: module == Picking
  - always: /picking/state in [STRAIGHT, TURNING]
  - within: 1 tick            # the tick that enters TURNING still drove straight
    after: /picking/state == TURNING
    expect: /direction == /next_turn
  - eventually: /picking/state == TURNING
  - at_end: rows_picked > 0
