# The field mission over the shipped fields and the nav_ variants (issue 8's targets):
# rowpilot sweep sweeps/field_mission.yaml
# 13 fields x 5 seeds = 65 runs of 700-800 simulated s (each field's own duration; the mission
# ends at 460-600 s and then stands in the headland): 21 minutes on 2 cores beside other jobs.
# benchmarks/field_mission.py runs the same, each run stopped at the field's end.
name: field_mission
fields: [../sim/fields/*.yaml, ../sim/fields/variants/nav_*.yaml]
trees:
  - ../trees/field_mission.yaml
seeds: {from: 0, to: 4}
duration: field        # each field file's own: 800 s for the shipped fields (a go-home episode), 700 s for nav_
