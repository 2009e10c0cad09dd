# A tank the commands describe less well: treads accelerate at 0.5 m/s^2, slip 5 %, skid 1.2.
name: home_tank_soft
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 1, x: -1.0}
robot: {accel: 0.5, slip: 0.05, skid: 1.2}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags: [{flag: basketFull, from: 100, to: 210}]
duration: 340
