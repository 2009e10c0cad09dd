# Three beds (two aisles of 1.0 m), 8 m long; home at the mouth of aisle 1; the battery runs low.
name: home_beds_3
beds: {count: 3, width: 0.70, length: 8.0}
aisle_width: 1.00
headland: 2.0
margin: 1.0
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 1, x: -1.2}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags: [{flag: batteryLow, from: 70, to: 170}]
duration: 300
