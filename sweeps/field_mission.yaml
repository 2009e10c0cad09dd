# Issue 8's measurements: the field mission, with its GoHome, over every shipped field and every
# variant (sim/fields/variants/: nav_ for the navigation, home_ for GoHome, each home_ field with a
# go-home flag raised mid-field and cleared later), five seeds each:
#   rowpilot sweep sweeps/field_mission.yaml
# Each run is `rowpilot sim FIELD --tree trees/field_mission.yaml --seed N --metrics OUT.json`.
name: field mission
fields: [../sim/fields/*.yaml, ../sim/fields/variants/*.yaml]
trees: [../trees/field_mission.yaml]
seeds: {from: 0, to: 4}
duration: field          # each field file's own 'duration' (long enough for its go-home episode)
# flags absent: each field file's own schedule
