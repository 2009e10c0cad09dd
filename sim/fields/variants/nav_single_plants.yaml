# Single plants 0.30 m apart, 10 % missing, 1-2.5 m gaps (about one every two lines).
name: single_plants
beds: {count: 7, width: 0.80, length: 10.0}
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
duration: 700
aisle_width: 0.90
headland: 2.0
seed: 3
plants:
  layout: plants
  spacing: 0.30
  radius: 0.12
  missing: 0.10
  random_gaps: {per_line: 0.5, length: [1.0, 2.5]}
  gaps:
    - {bed: 1, edge: upper, from: 3.0, to: 5.5}   # a 2.5 m gap beside aisle 0
    - {bed: 0, edge: lower, from: 7.0, to: 8.5}
