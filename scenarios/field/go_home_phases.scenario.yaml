# GoHome's phases in order, in under a second of wall time: a stand-in for
# the headland turn (its subtree, by name) declares the field finished at the
# first tick, as a turn that finds no next aisle does, so Picking stands at
# END instead of driving on; basketFull then sends the robot home from aisle
# 0 (1.5 m behind it), it waits there while the flag is raised, and comes
# back to where it left.
scenario: GoHome goes IDLE, OUT, AT_HOME, BACK, IDLE (the headland turn stood in for)
tree: ../../trees/field_mission.yaml
world: {field: ../../sim/fields/default.yaml, seed: 0}
initial:
  field/state: TURN        # as if an aisle had just ended: Picking runs the headland turn at once
  turn/phase: START
stand_ins:
  - node: Headland turn
    returns: SUCCESS       # over at once ...
    writes: {turn/phase: END}   # ... at the field's end, as the turn says when no next aisle is seen
flags: [basketFull@1-13]
duration: 24 s
expect:
  - at: 0.5 s
    expect: /field/state == END and /go_home/phase == IDLE
  - within: 0 ticks
    after: basketFull raised
    expect: module == GoHome and /go_home/phase == OUT
  - within: 12 s
    after: basketFull raised
    expect: /go_home/phase == AT_HOME
  - within: 1 tick          # the tick that arrives still drove the last leg
    after: /go_home/phase == AT_HOME
    expect: motors stopped
  - always: distance_to_home < 0.1 while /go_home/phase == AT_HOME
  - within: 1 tick
    after: basketFull cleared
    expect: /go_home/phase == BACK
  - within: 11 s
    after: basketFull cleared
    expect: /go_home/phase == IDLE and module == Picking
  - never: /go_home/phase == OUT while t > 13
  - never: collision
  - at_end: go_home_episodes.*.resumed_in_aisle_left and len(go_home_episodes) == 1
