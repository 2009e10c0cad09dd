# The field mission in both worlds (docs/mujoco.md): the shipped fields and the MuJoCo variants
# (slopes of 3-6 deg along and across the beds, bumps of 2-4 cm, canopies lower than, around and
# higher than the LIDAR, a tilted LIDAR), seeds 0-4, each field's own duration (a go-home episode
# from 150 s to 250 s). The 2D world ignores what it cannot model (terrain, heights, tilt): its rows
# of the variants are the default field's, the control group.
#   rowpilot sweep sweeps/mujoco.yaml --workers 2
name: mujoco
world: [2d, mujoco]
fields:
  - ../sim/fields/*.yaml
  - ../sim/fields/variants/terrain_*.yaml
  - ../sim/fields/variants/canopy_*.yaml
  - ../sim/fields/variants/lidar_tilted.yaml
trees: [../trees/field_mission.yaml]
seeds: {from: 0, to: 4}
duration: field
