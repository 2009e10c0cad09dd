# Issue 20's test: a permanent 0.6 x 0.4 m crate in the far headland lane on the way from aisle 2 to
# aisle 3 (over bed 3's end), 0.25-0.65 m beyond the bed ends: no room inside it (0.25 m), room
# outside it (1.35 m to the field's edge). The mission must pass it on the outside.
name: crate_one_side
beds: {count: 7, width: 0.80, length: 10.0}
margin: 0.90
aisle_width: 0.90
headland: 2.0
obstacles:
  - {name: crate, box: [10.25, -4.55, 10.65, -3.95]}
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}
duration: 900
