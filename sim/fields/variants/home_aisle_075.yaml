# Narrow aisles (0.75 m) and a short headland; the basket fills in aisle 1 and is emptied 100 s later.
name: home_aisle_075
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.75
headland: 1.5
margin: 0.75
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -0.8}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags: [{flag: basketFull, from: 100, to: 200}]
duration: 330
