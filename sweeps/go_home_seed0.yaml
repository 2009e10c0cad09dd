# A stratified part of sweeps/go_home.yaml: seed 0 of each of its 14 fields (14 runs of 300-460
# simulated s), for a figure when the five seeds' hour on a shared machine is not to be had:
#   rowpilot sweep sweeps/go_home_seed0.yaml
name: go_home_seed0
fields: [../sim/fields/*.yaml, ../sim/fields/variants/home_*.yaml]
trees:
  - ../trees/field_mission.yaml
seeds: {from: 0, to: 0}
duration: field
