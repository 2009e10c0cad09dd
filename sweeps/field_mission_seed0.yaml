# A stratified part of sweeps/field_mission.yaml: seed 0 of its 11 nav_ variants (the shipped fields'
# seed-0 runs are sweeps/go_home_seed0.yaml's: the same field, tree, seed and duration), 11 runs of
# 700 simulated s:
#   rowpilot sweep sweeps/field_mission_seed0.yaml
name: field_mission_seed0
fields: [../sim/fields/variants/nav_*.yaml]
trees:
  - ../trees/field_mission.yaml
seeds: {from: 0, to: 0}
duration: field
