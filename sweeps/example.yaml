# For editors: rowpilot schema --sweep -o sweep.schema.json writes the spec's JSON Schema
# (name it in a first line "# yaml-language-server: $schema=...", as for tree files).
# The shipped missions over the shipped fields: rowpilot sweep sweeps/example.yaml
# 2 fields x 2 trees x 5 seeds = 20 runs of 300 simulated s.
name: example
fields: [../sim/fields/*.yaml]          # default.yaml, plants.yaml
trees:
  - ../trees/mission.yaml               # the faithful port
  - ../trees/mission_headland.yaml      # the opt-in headland turns
seeds: {from: 0, to: 4}                 # rowpilot sim --seed 0 .. 4
duration: 300                           # simulated seconds per run
# Each field's own flag schedule (armBusy 30-34 s, basketFull 150-250 s). To
# compare schedules, list them; each is a run of its own:
# flags: [field, [], [basketFull@60]]
# Tree parameters by node name (or path, as rowpilot show draws it), and
# initial blackboard values; every combination runs:
# overrides:
#   GoalHandler.side_goal: [430, 450, 470]
#   initial: {next_turn: [1, -1]}
