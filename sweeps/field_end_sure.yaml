# The field's end judged sure (issue 20), seeds 0-2 of: 0.75 m aisles (beds about as wide: the
# lattice of lines nearly repeats every half pitch), the worst tank on them (slip, skid, slow
# acceleration), sparse single plants, and the default field (with its basketFull trip home).
# rowpilot sweep sweeps/field_end_sure.yaml --workers 1 --dashboard none
# 12 runs; each ends once the field is done and the robot stands (until_done), else at the field's
# duration. Every run should end "done", every aisle, no contact and no call for help.
name: field_end_sure
fields: [../sim/fields/variants/nav_aisle_075.yaml, ../sim/fields/variants/nav_tank_worst.yaml,
         ../sim/fields/variants/nav_single_plants.yaml, ../sim/fields/default.yaml]
trees: [../trees/field_mission.yaml]
seeds: {from: 0, to: 2}
duration: field
until_done: true
