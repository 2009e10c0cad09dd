# The default field (sim/fields/default.yaml) with the basket full early, for the compiled build's
# bit-for-bit run (tests/test_compiled.py): aisle 0, a headland turn, GoHome from aisle 1 (out at
# about 88 s), home, and back at 150 s, in half the simulated time the default field needs for it.
name: early_home
seed: 0
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
plants: {layout: edges}
obstacles: []
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags:
  - {flag: armBusy, from: 30, to: 34}
  - {flag: basketFull, from: 60, to: 150}
duration: 300
