# A field of individual plants: the default field's beds and aisles, but each
# plant line is a row of plant canopies (circles) with missing plants and
# random gaps, and a post stands in the far headland. Everything not stated
# here is as in default.yaml.
name: plant-by-plant field
seed: 1                 # layout randomness (gaps, missing plants); `--seed` drives the sensor noise

beds:
  count: 7
  width: 0.80
  length: 10.0
aisle_width: 0.90       # plant line (the canopy edge facing the aisle) to plant line
headland: 2.0
margin: 0.90

plants:
  layout: plants
  spacing: 0.25         # plant centre to plant centre along a line
  radius: 0.12          # canopy radius; the canopy edge lies on the plant line
  missing: 0.03         # each plant is missing with this probability
  random_gaps: {per_line: 0.3, length: [0.4, 0.9]}   # on average 0.3 gaps a line, 0.4-0.9 m long
  gaps:
    - {bed: 1, edge: upper, from: 4.0, to: 4.8}      # one gap stated by hand, beside aisle 0

obstacles:
  - {name: post, circle: [11.0, -3.5], radius: 0.05}

# The robot is placed in the first aisle, facing down it, as an operator would
# start the original: its in-row test needs plants on both sides.
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}

robot:
  # The seed's MAX_FORWARD_SPEED: a tread percent of 1 is 0.5 m/s. With the
  # original's SPEED_MULTI 0.35 the robot cruises at 0.35 * 0.5 = 0.175 m/s.
  tread_speed: 0.5
  # The seed gives no dimensions (HALF_TANK_WIDTH 0.5 is stated as an
  # over-statement); a tank that fits the 0.9 m aisle with 0.2 m to spare on
  # each side: treads 0.40 m apart, a 0.60 x 0.50 m footprint.
  track_width: 0.40
  length: 0.60
  width: 0.50
  command:
    neutral: 95         # the original's motor formula: command = 95 - 70 * tread percent
    span: 70
    deadband: [90, 95]  # servo 90 (1472 us) is the controller's stop, 95 (1524 us) the formula's zero
  accel: null           # m/s^2 per tread; null: speeds change at once
  slip: 0.0             # fraction of tread speed lost to slip
  skid: 1.0             # effective / real track width in turns; 1 = ideal skid steering

lidar:
  baud: 115200          # 960 packets/s, one angle each: 2.67 turns/s
  range: 3.0
  min_range: 0.10
  offset: [0.0, 0.0]    # at the robot's reference point, the centre of its footprint
  rotation: ccw
  start_angle: 0
  noise: 0.01           # 10 mm standard deviation of range noise
  dropout: 0.005        # 0.5% of samples report no return
  missed: 0.002         # 0.2% of angles send no packet

# The scenario: the picking arm is busy for four seconds (Idle), then the
# basket is full from 150 s to 250 s (GoHome: the basket is emptied at home).
flags:
  - {flag: armBusy, from: 30, to: 34}
  - {flag: basketFull, from: 150, to: 250}

# Long enough for the field mission (trees/field_mission.yaml) to drive all six aisles with the
# go-home episode (about 610 s); the original mission.yaml collides at the end of aisle 0.
duration: 800
