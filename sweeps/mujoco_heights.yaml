# The field mission in the MuJoCo world on the fields whose heights matter (docs/mujoco.md, "Seeds 3-4,
# and the height variants, after the world's change"): the shipped `plants` field, canopies lower than,
# around and higher than the LIDAR, and a tilted LIDAR, seed 0 (sweeps/mujoco.yaml's seeds 1-4 of them
# are not run), each field's own duration (a go-home episode from 150 s to 250 s).
#   rowpilot sweep sweeps/mujoco_heights.yaml --workers 1
name: mujoco_heights
world: [mujoco]
fields:
  - ../sim/fields/plants.yaml
  - ../sim/fields/variants/canopy_*.yaml
  - ../sim/fields/variants/lidar_tilted.yaml
trees: [../trees/field_mission.yaml]
seeds: {from: 0, to: 0}
duration: field
