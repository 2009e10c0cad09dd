# Drawn by: rowpilot field generate /work/main/sim/fields/generators/realistic.yaml --seed 100
# (profile straight plants; the field-file reference describes every key)
name: realistic 100
profile: straight plants
seed: 100
beds: {count: 9, width: 0.839, length: 18.666, ragged: 0.378}
aisle_width: 1.037
headland: 2.866
plants:
  layout: plants
  spacing: 0.228
  radius: 0.149
  missing: 0.014
  random_gaps:
    per_line: 0.315
    length: [0.3, 1.5]
  overhang: {probability: 0.174, depth: 0.072}
obstacles:
- name: crate 0
  box: [19.028, -4.979, 19.704, -4.597]
start: {aisle: 6, x: 0.675, heading: 0}
home: {aisle: 6, x: -1.716}
robot: {tread_speed: 0.5, accel: 1.241, slip: 0.05, skid: 1.294}
lidar: {noise: 0.011, dropout: 0.003, missed: 0.004}
duration: 1975.0
