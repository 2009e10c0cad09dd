# The field's end (issues 19 and 20), seeds 0-4 of: the default field (with its own basketFull
# trip home) and nav_single_plants (sparse single plants, where a robot standing in the headland
# once took the next aisle for missing).
# rowpilot sweep sweeps/field_end.yaml --workers 1 --dashboard none
# 10 runs; each ends once the field is done and the robot stands (until_done), else at the field's
# duration (a run that stops short of the field's end without a word runs it out).
name: field_end
fields: [../sim/fields/default.yaml, ../sim/fields/variants/nav_single_plants.yaml]
trees: [../trees/field_mission.yaml]
seeds: {from: 0, to: 4}
duration: field
until_done: true
