# A crate stands in the far headland where the turn from aisle 2 to aisle 3
# would sweep: the turn must pass it, never touch it (issue 17's variant
# field, not one the mission was tuned on).
scenario: a crate in the headland is passed, never touched
tree: ../../trees/field_mission.yaml
world: {field: ../../sim/fields/variants/nav_crate_headland.yaml, seed: 0}
expect:
  - never: collision
  - at_end: aisles_completed == aisles
  - at_end: min_clearance_cm > 2
# what tests/sim/test_field_mission.py asks of every field (this scenario is its run of this field):
  - at_end: rows_picked == aisles      # the tree's own count agrees
  - at_end: left_field == null
  - at_end: cross_track_interior_cm.rms <= 3.0
