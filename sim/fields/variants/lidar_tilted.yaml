# The default field with a LIDAR mounted 0.4 m up and pitched 4 deg down: sideways it scans at 0.40 m,
# at the 0.30-0.40 m canopies' tops (it sees only the tallest pieces); ahead it dips into them (0.30 m
# up 1.4 m ahead) and would meet the ground 5.7 m ahead, beyond its 3 m range.
name: lidar_tilted
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002, height: 0.40, tilt_deg: 4}   # as default.yaml
flags:                  # as default.yaml: the arm busy for 4 s, a go-home episode from 150 s to 250 s
  - {flag: armBusy, from: 30, to: 34}
  - {flag: basketFull, from: 150, to: 250}
duration: 900           # the MuJoCo world's turns take longer (skid from the contacts): margin past the last aisle
