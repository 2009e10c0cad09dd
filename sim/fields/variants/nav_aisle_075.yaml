# The default field with 0.75 m aisles (0.125 m to spare each side of the 0.50 m tank).
name: aisle_075
beds: {count: 7, width: 0.80, length: 10.0}
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
duration: 700
aisle_width: 0.75
headland: 2.0
