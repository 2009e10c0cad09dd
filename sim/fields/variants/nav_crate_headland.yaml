# A 0.6 x 0.4 m harvest crate in the far headland, on the way from aisle 2 to aisle 3 (over bed 3's end).
name: crate_headland
beds: {count: 7, width: 0.80, length: 10.0}
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
duration: 700
aisle_width: 0.90
headland: 2.0
obstacles:
  - {name: crate, box: [10.30, -4.55, 10.70, -3.95]}
