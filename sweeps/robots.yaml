# Robots as they come (issue 20: unseen robots): the field mission on 16 fields of
# sim/fields/generators/robots.yaml (realistic.yaml's fields; footprints 0.47-0.58 x 0.5-0.8 m (never narrower than the treads),
# treads 0.35-0.65 m/s, the LIDAR up to 0.25 m off the centre and turned any way), each with its
# own seed, a simulated operator answering each call after 60 s:
#   rowpilot sweep sweeps/robots.yaml --workers 2
name: robots
fields: [{generate: ../sim/fields/generators/robots.yaml, count: 16, first: 1000}]
trees: [../trees/field_mission.yaml]
seeds: field
duration: field
operator: 60
until_done: true
