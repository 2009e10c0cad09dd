# A person stands in the start headland, on the way home, until 215 s, then walks away.
name: home_person_lane
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
obstacles:
  - {name: person, circle: [-1.0, -2.55], radius: 0.25, from: 0, to: 215}
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 3, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags: [{flag: basketFull, from: 100, to: 260}]
duration: 380
