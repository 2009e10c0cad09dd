# The flag clears while the robot is still on its way home: it turns back at
# once (GoHome plans the way back from where it is) instead of going home first.
scenario: a flag cleared on the way home sends the robot straight back
tree: ../../trees/field_mission.yaml
world: {field: ../../sim/fields/default.yaml, seed: 0}
flags: [basketFull@3-6]
duration: 25 s
expect:
  - within: 0 ticks
    after: basketFull raised
    expect: /go_home/phase == OUT
  - within: 0 ticks
    after: basketFull cleared
    expect: /go_home/phase == BACK
  - never: /go_home/phase == AT_HOME
  - within: 15 s
    after: basketFull cleared
    expect: /go_home/phase == IDLE and module == Picking and aisle == 0
  - never: collision
  - at_end: go_home_episodes.0.resumed_in_aisle_left
