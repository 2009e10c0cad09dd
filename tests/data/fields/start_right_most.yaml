# Issue 20's test: the default field with the robot put down in the right-most aisle (aisle 5).
# The mission must turn first towards the beds (left) and pick every aisle.
name: start_right_most
beds: {count: 7, width: 0.80, length: 10.0}
margin: 0.90
aisle_width: 0.90
headland: 2.0
start: {aisle: 5, x: 0.5, heading: 0}
home: {aisle: 5, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}
duration: 800
