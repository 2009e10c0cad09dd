# Single plants 0.30 m apart, 10 % missing, random gaps of 1.0-2.5 m: the lines the localiser fits have holes.
name: home_single_plants
seed: 3
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
plants:
  layout: plants
  spacing: 0.30
  radius: 0.12
  missing: 0.10
  random_gaps: {per_line: 0.5, length: [1.0, 2.5]}
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags: [{flag: basketFull, from: 100, to: 200}]
duration: 330
