# GoHome's measurements (issue 8): the field mission over the shipped fields and the home_ variants,
# each home_ field with a go-home flag raised mid-field and cleared later, five seeds each:
#   rowpilot sweep sweeps/go_home.yaml
# 14 fields x 5 seeds = 70 runs of 300-460 simulated s. The summary's go-home column is the worst
# stop's distance from home; the per-episode figures are in each run's go_home_episodes.
name: go_home
fields: [../sim/fields/*.yaml, ../sim/fields/variants/home_*.yaml]
trees:
  - ../trees/field_mission.yaml
seeds: {from: 0, to: 4}
duration: field          # each field file's own 'duration' (long enough for its go-home episode)
# flags absent: each field file's own schedule
