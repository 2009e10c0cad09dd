# Long beds (30 m): the basket fills 20 m down aisle 0, facing away from home; reversing out is shorter.
name: home_beds_30
beds: {count: 4, width: 0.80, length: 30.0}
aisle_width: 0.90
headland: 2.0
margin: 0.9
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags: [{flag: basketFull, from: 115, to: 330}]
duration: 460
