# issue 8's GoHome in the field: basketFull raised while the robot picks an
# aisle: home (the field's home, 1 m before the beds) within 15 s, standing there while the flag is raised, and back in the aisle it
# left, facing the way it picked, when the flag clears.
scenario: basketFull in an aisle sends the robot home and back into that aisle
tree: ../../trees/field_mission.yaml
world: {field: ../../sim/fields/default.yaml, seed: 0}
flags: [basketFull@3-25]
duration: 45 s
expect:
  - within: 0 ticks
    after: basketFull raised
    expect: module == GoHome
  - within: 15 s
    after: basketFull raised
    expect: /go_home/phase == AT_HOME and distance_to_home < 0.1
  - within: 1 tick
    after: /go_home/phase == AT_HOME
    expect: motors stopped
  - always: distance_to_home < 0.1 while /go_home/phase == AT_HOME
  - within: 20 s
    after: basketFull cleared
    expect: module == Picking and aisle == 0
  - never: collision
  - at_end: go_home_episodes.0.resumed_in_aisle_left == true
  - at_end: go_home_episodes.0.resume_offset_m < 0.05
