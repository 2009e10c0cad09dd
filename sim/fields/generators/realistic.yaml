# The shipped generator spec: strawberry fields as they are, drawn at random.
#   rowpilot field generate sim/fields/generators/realistic.yaml --seed 7 -o field-7.yaml
# A value is fixed, a range [low, high] (uniform; whole numbers where the key takes one, both ends
# included) or {choose: [...], weights: [...]}. sim/generate.py documents every key.
name: realistic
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
  tread_speed: [0.45, 0.55]
  accel: {choose: [null, [0.5, 2.0]]}
  slip: [0.0, 0.05]
  skid: [1.0, 1.3]
lidar:
  noise: [0.005, 0.02]
  dropout: [0.0, 0.01]
  missed: [0.0, 0.005]
# Run length: 8 s per metre of aisle (the mission cruises at 0.175 m/s), 60 s per aisle (its turn), and
# 300 s more (a call for help and its answer, a wait for a person to walk away).
duration: {per_metre: 8, per_aisle: 60, plus: 300}
