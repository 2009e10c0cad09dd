# The default field end to end, as `rowpilot sim` runs it: every aisle, no
# contact, the original's flag schedule (armBusy at 30 s, basketFull from 150
# to 250 s: home, and back into the aisle it left), then batteryLow after the
# field is done: home from the field's end.
scenario: the default field, every aisle, home and back, no contact
tree: ../../trees/field_mission.yaml
world: {field: ../../sim/fields/default.yaml, seed: 0}
flags: [armBusy@30-34, basketFull@150-250, batteryLow@660]
duration: 800 s
expect:
  - always: motors stopped while armBusy
  - never: collision
  - within: 120 s
    after: basketFull raised
    expect: /go_home/phase == AT_HOME
  - within: 60 s
    after: basketFull cleared
    expect: /go_home/phase == IDLE and module == Picking
  - eventually: /field/state == END
    before: 660 s
  - within: 90 s            # from the field's end, the far corner: the longest way home
    after: batteryLow raised
    expect: /go_home/phase == AT_HOME and distance_to_home < 0.1
  - at_end: aisles_completed == aisles
  - at_end: headland_turns_completed == 5   # one turn between each two of the 6 aisles
  - at_end: collisions == 0
  - at_end: go_home_episodes.0.resumed_in_aisle_left
  - at_end: go_home_episodes.0.from_aisle == 2
  - at_end: go_home_episodes.0.stop_error_m <= 0.3     # within 0.3 m of home
  - at_end: go_home_episodes.0.resume_offset_m <= 0.3  # and back where it left the aisle
# what tests/sim/test_field_mission.py asks of every field (this scenario is its run of this field):
  - at_end: rows_picked == aisles      # the tree's own count agrees
  - at_end: left_field == null
  - at_end: cross_track_interior_cm.rms <= 3.0
