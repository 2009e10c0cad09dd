# Issue 8's measurements: the field mission, with its GoHome, over every shipped field and every
# variant, five seeds each (the sweep format of issue 9). Until `rowpilot sweep` lands, the same
# runs are `rowpilot sim FIELD --tree trees/field_mission.yaml --seed N --metrics OUT.json`.
fields:
  - sim/fields/*.yaml
  - sim/fields/variants/*.yaml
trees:
  - trees/field_mission.yaml
seeds: {from: 0, to: 4}
duration: field        # each field file's own 'duration' (long enough for its go-home episode)
flags: field           # each field file's own flag schedule (a basketFull, batteryLow or goHomeRequest mid-field)
