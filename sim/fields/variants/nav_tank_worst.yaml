# Every tank effect at once: acceleration 0.5 m/s^2, slip 0.1, skid 1.5; 0.75 m aisles, 1.5 m headlands.
name: tank_worst
beds: {count: 7, width: 0.80, length: 10.0}
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
duration: 700
aisle_width: 0.75
headland: 1.5
robot: {accel: 0.5, slip: 0.1, skid: 1.5}
