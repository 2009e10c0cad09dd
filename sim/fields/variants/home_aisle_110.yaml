# Wide aisles (1.10 m), a deep headland, home at the mouth of aisle 2: the way home runs along the headland.
name: home_aisle_110
beds: {count: 6, width: 0.80, length: 10.0}
aisle_width: 1.10
headland: 2.5
margin: 1.0
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 2, x: -1.3}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags: [{flag: basketFull, from: 100, to: 220}]
duration: 360
