# Issue 20: the default field with the robot put down in a middle aisle (aisle 2): the mission must
# cover both sides.
name: start_middle
beds: {count: 7, width: 0.80, length: 10.0}
margin: 0.90
aisle_width: 0.90
headland: 2.0
start: {aisle: 2, x: 0.5, heading: 0}
home: {aisle: 2, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}
duration: 1000
