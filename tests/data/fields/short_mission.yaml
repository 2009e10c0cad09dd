# The default field (sim/fields/default.yaml) with every path of a mission early, for the runs that
# compare two builds or two forms of the tree tick for tick (tests/test_compiled.py,
# tests/trees/test_field_switch_equivalence.py), in 190 s of simulated time where the shipped variants
# took 565 s for the same paths:
# - a crate beyond bed 1's far end, in the first turn's lane: the turn's curve is straightened round it
#   (at about 71 s);
# - the basket full from 60 s: GoHome from aisle 1 (out at about 96 s) to a home in aisle 3;
# - a person in the start headland's lane home until 170 s: stopped by an obstacle (at about 162 s);
# - the basket emptied at 185 s: back (BACK).
name: short_mission
seed: 0
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
plants: {layout: edges}
obstacles:
  - {name: crate, box: [10.30, -1.15, 10.70, -0.55]}
  - {name: person, circle: [-1.0, -2.55], radius: 0.25, from: 0, to: 170}
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 3, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags:
  - {flag: armBusy, from: 30, to: 34}
  - {flag: basketFull, from: 60, to: 185}
duration: 300
