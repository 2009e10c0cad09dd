# The field mission on the MuJoCo world's terrain variants (docs/mujoco.md, "Standing still on a
# slope"): slopes of 3-6 deg along and across the beds, bumps of 2-4 cm and the worst of them
# together, seeds 0-4 (the README's MuJoCo terrain row), each field's own duration (a go-home
# episode from 150 s to 250 s). One MuJoCo run of 900 s takes 1-10 minutes of one core.
#   rowpilot sweep sweeps/mujoco_terrain.yaml --workers 1
name: mujoco_terrain
world: [mujoco]
fields:  # the two that made a contact at seed 0 first
  - ../sim/fields/variants/terrain_along_6.yaml
  - ../sim/fields/variants/terrain_worst.yaml
  - ../sim/fields/variants/terrain_across_6.yaml
  - ../sim/fields/variants/terrain_bumps_4.yaml
  - ../sim/fields/variants/terrain_bumps_2.yaml
  - ../sim/fields/variants/terrain_along_3.yaml
  - ../sim/fields/variants/terrain_across_3.yaml
trees: [../trees/field_mission.yaml]
seeds: {from: 0, to: 4}
duration: field
