# The robot put down 10 cm off the aisle's centre, turned 10 degrees; home at the start.
name: home_start_off
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
start: {aisle: 0, x: 0.6, offset: 0.10, heading: 10}
home: {aisle: 0, x: 0.6}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags: [{flag: goHomeRequest, from: 100, to: 200}]
duration: 330
