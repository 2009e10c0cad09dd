# The Demo mission: drive straight at full goal while the front is clear
# (front reading 500 mm or more), stop otherwise.
initial:
  direction: 0
  next_turn: 1
  initial_turn: 1
  rows_picked: 0
  picking/state: STRAIGHT
  go_home/state: INROW
  go_home/counter: 0

tree:
  sequence: Demo mission
  children:
    - selector: Decide or stop   # MotorsOut, below, ticks whatever the modules did
      children:
        - sequence: Decide
          children:
            - leaf: LidarIn
            - leaf: FlagsIn
            - leaf: GoalHandler
            - subtree: demo_module.yaml
        - leaf: Set              # no module ran (a state no branch handles): raise
          name: Nothing decided  # the fault, so MotorsOut writes the stop
          key: faults/tree_failed
          value: true
    - leaf: MotorsOut
