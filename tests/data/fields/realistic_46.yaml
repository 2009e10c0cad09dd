# Drawn by: rowpilot field generate /work/main/sim/fields/generators/realistic.yaml --seed 46
# (profile curved plants; the field-file reference describes every key)
name: realistic 46
profile: curved plants
seed: 46
beds: {count: 7, width: 0.631, length: 18.177, radius: 141.754}
aisle_width: 0.989
headland: 2.663
plants:
  layout: plants
  spacing: 0.312
  radius: 0.142
  missing: 0.025
  random_gaps:
    per_line: 0.397
    length: [0.3, 1.5]
  overhang: {probability: 0.017, depth: 0.088}
obstacles:
- name: crate 0
  box: [-0.802, -2.124, -0.211, -1.724]
  heading: -0.2
start: {aisle: 5, x: 0.841, heading: 0}
home: {aisle: 5, x: -0.852}
robot: {tread_speed: 0.461, accel: null, slip: 0.016, skid: 1.076}
lidar: {noise: 0.018, dropout: 0.0, missed: 0.001}
duration: 1532.0
