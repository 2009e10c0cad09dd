# Harvest crates in the start headland beside the lane home, and a post at the far side of it.
name: home_crate_headland
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
obstacles:
  - {name: crate, box: [-1.95, -3.55, -1.55, -3.15]}
  - {name: crate 2, box: [-1.95, -1.35, -1.6, -0.95]}
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 3, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags: [{flag: basketFull, from: 100, to: 230}]
duration: 360
