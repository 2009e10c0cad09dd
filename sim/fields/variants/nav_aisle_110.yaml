# The default field with 1.10 m aisles.
name: aisle_110
beds: {count: 7, width: 0.80, length: 10.0}
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
duration: 700
aisle_width: 1.10
headland: 2.0
