# Twelve short beds (5 m, 11 aisles of 0.85 m); home at the mouth of aisle 4.
name: home_beds_5x12
beds: {count: 12, width: 0.80, length: 5.0}
aisle_width: 0.85
headland: 2.0
margin: 0.85
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 4, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags: [{flag: goHomeRequest, from: 150, to: 260}]
duration: 400
