# The default field on a slope rising 6 deg across the beds (towards +y, bed 0).
name: terrain_across_6
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}   # as default.yaml
flags:                  # as default.yaml: the arm busy for 4 s, a go-home episode from 150 s to 250 s
  - {flag: armBusy, from: 30, to: 34}
  - {flag: basketFull, from: 150, to: 250}
duration: 900           # the MuJoCo world's turns take longer (skid from the contacts): margin past the last aisle
terrain: {slope_across_deg: 6}
