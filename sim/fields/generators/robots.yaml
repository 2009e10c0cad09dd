# Robots as they come: realistic.yaml's fields, driven by tanks of other sizes and speeds with the
# LIDAR mounted anywhere on them, turned any way (the robots the mission was not written for).
#   rowpilot field generate sim/fields/generators/robots.yaml --seed 1000 -o robot-1000.yaml
#   rowpilot sweep sweeps/robots.yaml --workers 2
# The simulator gives the mission's robot model the field's footprint, track width and LIDAR mount,
# as an installer would write them in the robot file (docs/field-mission.md, the robot model); the
# treads' true speed, slip, skid and acceleration stay the world's.
# A value is fixed, a range [low, high] (uniform; whole numbers where the key takes one, both ends
# included) or {choose: [...], weights: [...]}. sim/generate.py documents every key.
name: robots
beds:
  count: [4, 10]                # 3 to 9 aisles
  width: [0.6, 1.0]             # raised beds, plant line to plant line
  length: [10, 40]
  # The tightest aisle's radius (m): half the fields straight, the rest bending either way, down to 25 m.
  radius: {choose: [null, [25, 150], [-150, -25]], weights: [2, 1, 1]}
  # Each bed end shifted in by up to this much (m): a third of the fields have even ends.
  ragged: {choose: [0, [0.05, 0.6]], weights: [1, 2]}
aisle_width: [0.8, 1.1]         # plant line to plant line; the robot is 0.50 m wide
headland: [1.5, 3.0]
plants:
  layout: {choose: [edges, plants]}
  spacing: [0.2, 0.35]          # layout plants: plant to plant along a line
  radius: [0.08, 0.15]
  missing: [0.0, 0.05]
  random_gaps: {per_line: [0.0, 0.5], length: [0.3, 1.5]}
  overhang: {probability: [0.0, 0.3], depth: [0.0, 0.12]}
obstacles:
  # A crate left in the headland lane: permanent, somewhere across the field.
  - {where: headland, count: {choose: [0, 1, 2], weights: [2, 2, 1]}, shape: box, size: [[0.4, 0.8], [0.3, 0.5]],
     name: crate}
  # A picker standing in an aisle for a while, then walking away.
  - {where: aisle, count: {choose: [0, 1], weights: [2, 1]}, shape: circle, size: [0.4, [0.35, 0.5]],
     appears: [0, 600], stays: [10, 45], name: person}
  # A crate left in an aisle: nothing gets past it (a call for help); one field in forty.
  - {where: aisle, count: {choose: [0, 1], weights: [39, 1]}, shape: box, size: [[0.4, 0.6], [0.3, 0.4]],
     name: aisle crate}
start: {aisle: any, x: [0.3, 1.0]}  # wherever the operator put it down, facing down the beds
home: {aisle: start, depth: [0.3, 0.6]}  # in the headland behind the start, this fraction of its depth
robot:
  tread_speed: [0.35, 0.65]     # the mission assumes 0.5 m/s at tread percent 1
  width: [0.47, 0.58]           # footprint (the tank: 0.50 x 0.60 m, treads 0.40 m apart)
  length: [0.5, 0.8]
  track_width: [0.34, 0.46]
  accel: {choose: [null, [0.5, 2.0]]}
  slip: [0.0, 0.05]
  skid: [1.0, 1.3]
lidar:
  offset: [[-0.15, 0.25], [-0.05, 0.05]]   # m ahead of and left of the footprint's centre
  yaw: [-180, 180]              # deg: where the sensor's angle 0 points, any way round
  noise: [0.005, 0.025]
  dropout: [0.0, 0.01]
  missed: [0.0, 0.005]
# Run length: 8 s per metre of aisle (the mission cruises at 0.175 m/s), 60 s per aisle (its turn), and
# 300 s more (a call for help and its answer, a wait for a person to walk away).
duration: {per_metre: 8, per_aisle: 60, plus: 300}
