# The field mission keeps the original's Idle: armBusy (and batteryDead,
# obstacleWhileTurning, every safety fault) stops the robot, in the tick the
# flag is read; when it clears the robot picks on where it stood.
scenario: armBusy stops the field mission's motors within one tick, and it picks on after
tree: ../../trees/field_mission.yaml
world: {field: ../../sim/fields/default.yaml, seed: 0}
flags: [armBusy@4-6, armBusy@8-8.5]
duration: 12 s
expect:
  - within: 0 ticks
    after: armBusy raised
    expect: module == Idle and motors stopped
  - always: motors stopped while armBusy
  - within: 1 s
    after: armBusy cleared
    expect: module == Picking and not motors stopped
  - never: collision
  - at_end: distance_m > 1.0
