# Issue 20's test: a permanent pallet across the whole far headland lane on the way from aisle 2 to
# aisle 3 (0.1-1.95 m beyond the bed ends, 1.4 m across): no room either side. The mission must stand
# still and call for help within 60 s; with --operator 60 the operator takes it away and the
# mission finishes every aisle.
name: crate_no_room
beds: {count: 7, width: 0.80, length: 10.0}
margin: 0.90
aisle_width: 0.90
headland: 2.0
obstacles:
  - {name: pallet, box: [10.10, -4.95, 11.95, -3.55]}
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}
duration: 1000
