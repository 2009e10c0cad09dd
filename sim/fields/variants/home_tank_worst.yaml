# The worst tank of issue 8's list: acceleration 1 m/s^2, slip 10 %, skid 1.5: dead reckoning is 10 % long
# and turns a third short.
name: home_tank_worst
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
robot: {accel: 1.0, slip: 0.10, skid: 1.5}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags: [{flag: basketFull, from: 100, to: 220}]
duration: 350
