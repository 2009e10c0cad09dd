# Drawn by: rowpilot field generate /work/main/sim/fields/generators/realistic.yaml --seed 25
# (profile straight plants; the field-file reference describes every key)
name: realistic 25
profile: straight plants
seed: 25
beds: {count: 7, width: 0.6, length: 16.498}
aisle_width: 0.858
headland: 2.986
plants:
  layout: plants
  spacing: 0.218
  radius: 0.096
  missing: 0.038
  random_gaps:
    per_line: 0.458
    length: [0.3, 1.5]
  overhang: {probability: 0.106, depth: 0.094}
obstacles:
- name: crate 0
  box: [17.238, -4.643, 17.889, -4.222]
start: {aisle: 0, x: 0.403, heading: 0}
home: {aisle: 0, x: -1.381}
robot: {tread_speed: 0.51, accel: 0.918, slip: 0.021, skid: 1.113}
lidar: {noise: 0.007, dropout: 0.007, missed: 0.003}
duration: 1452.0
