# The default strawberry field, laid out for the original robot's tuning.
#
# Lengths in metres, angles in degrees, times in seconds. x runs along the
# beds (0 where they begin), y to the left of a robot driving +x; aisle 0 is
# the top aisle, centred on y = 0, and aisle k is centred on
# y = -k * (aisle_width + beds.width). Bed 0 lies above aisle 0.
name: default strawberry field
seed: 0                 # layout randomness (gaps, missing plants); `--seed` drives the sensor noise

beds:
  count: 7              # 7 beds: 6 aisles between them
  width: 0.80           # across a bed, plant line to plant line (two plant rows on a raised bed)
  length: 10.0
# Plant line to plant line across an aisle: its centre line is 450 mm from the
# plant line on each side, the original's side goal (GoalHandler side_goal
# 450; side_front_goal 784 = 450 / sin 35 deg, the same line seen at 35 deg).
aisle_width: 0.90
headland: 2.0           # open ground beyond each end of the beds
margin: 0.90            # open ground beyond the outer beds

plants:
  layout: edges         # each plant line a continuous canopy edge along its bed

obstacles: []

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
