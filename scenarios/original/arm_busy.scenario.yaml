# arduino-semantics.md, "Pick the module": Idle when armBusy (or batteryDead, or
# obstacleWhileTurning); Idle sets both goals to 0, and MotorsOut writes them in
# the same tick. The conformance capture "noise" raises armBusy for 80 ticks.
scenario: armBusy stops the motors within one tick (the original, on its conformance capture)
tree: ../../trees/mission.yaml
world:
  capture: ../../tests/data/conformance/noise.capture.jsonl
expect:
  - within: 0 ticks
    after: armBusy raised
    expect: module == Idle and motors stopped
  - always: motors stopped while armBusy
  - always: /goals == [0, 0] while armBusy
  - within: 1 tick
    after: armBusy cleared
    expect: module != Idle
