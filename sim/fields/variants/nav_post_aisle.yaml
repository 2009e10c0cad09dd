# A post in aisle 1 (mid-aisle, on its centre line) from 0 to 150 s, then taken away; a person crossing aisle 0 at 6 m from 20 to 35 s.
name: post_aisle
beds: {count: 7, width: 0.80, length: 10.0}
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
duration: 700
aisle_width: 0.90
headland: 2.0
obstacles:
  - {name: post, circle: [5.0, -1.7], radius: 0.05, from: 0, to: 150}
  - {name: person, circle: [6.0, 0.0], radius: 0.2, from: 20, to: 35}
