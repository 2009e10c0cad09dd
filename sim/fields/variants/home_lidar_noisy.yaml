# A poor LIDAR: 30 mm range noise, 3 % dropouts, 1 % missed angles.
name: home_lidar_noisy
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.03, dropout: 0.03, missed: 0.01}
flags: [{flag: basketFull, from: 100, to: 200}]
duration: 330
