# The field mission on the MuJoCo world's terrain variants (docs/mujoco.md, "Standing still on a
# slope"): slopes of 3-6 deg along and across the beds, bumps of 2-4 cm and the worst of them
# together, seeds 3-4 (seed 0 is in sweeps/mujoco.yaml's rows, seeds 1-2 in sweeps/mujoco_terrain.yaml's),
# each field's own duration (a go-home episode from 150 s to 250 s). One MuJoCo run of 900 s takes
# 2-10 minutes of one core.
#   rowpilot sweep sweeps/mujoco_terrain_34.yaml --workers 1
name: mujoco_terrain_34
world: [mujoco]
fields:  # in sweeps/mujoco_terrain.yaml's order
  - ../sim/fields/variants/terrain_along_6.yaml
  - ../sim/fields/variants/terrain_worst.yaml
  - ../sim/fields/variants/terrain_across_6.yaml
  - ../sim/fields/variants/terrain_bumps_4.yaml
  - ../sim/fields/variants/terrain_bumps_2.yaml
  - ../sim/fields/variants/terrain_along_3.yaml
  - ../sim/fields/variants/terrain_across_3.yaml
trees: [../trees/field_mission.yaml]
seeds: {from: 3, to: 4}
duration: field
