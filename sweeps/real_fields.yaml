# Real fields (issue 20): the field mission over 200 fields drawn from the shipped generator spec,
# each with its own seed (the field's layout and the sensor noise), a simulated operator answering
# each call for help after 60 s:
#   nice rowpilot sweep sweeps/real_fields.yaml --workers 1
# The summary has one line per profile (straight or curved rows, continuous edges or single
# plants) and one pooling them. benchmarks/real_fields.py runs it (or a part of it, stratified by
# profile) and checks the targets of docs/real-fields.md.
name: real_fields
fields: [{generate: ../sim/fields/generators/realistic.yaml, count: 200, first: 0}]
trees: [../trees/field_mission.yaml]
seeds: field          # each field's own seed
duration: field       # each field's own: 8 s per metre of aisle, 60 s per aisle and 300 s more
operator: 60
until_done: true     # a run ends once every aisle is done and the robot has stood for 10 s
