# arduino-semantics.md: GoHome when basketFull, batteryLow or goHomeRequest (and
# no Idle flag); it runs its INROW / TURNTOHOME / OUTOFROW machine, which keeps
# its state while other modules run. "noise" raises goHomeRequest for 150 ticks.
scenario: goHomeRequest runs GoHome from the tick it is raised (the original)
tree: ../../trees/mission.yaml
world:
  capture: ../../tests/data/conformance/noise.capture.jsonl
expect:
  - within: 0 ticks
    after: goHomeRequest raised
    expect: module == GoHome
  - always: module == GoHome while goHomeRequest and not armBusy
  - never: module == GoHome while not goHomeRequest
  - always: /go_home/state in [INROW, TURNTOHOME, OUTOFROW]
