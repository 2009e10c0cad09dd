# A mission with MotorsOut last in the root sequence and no fallback: when no
# module runs the root fails before MotorsOut, and only the runner's check stops
# the motors (tests/app/test_tree_guard.py, tests/app/commands/test_run_tree_failed.py).
initial: {direction: 0, next_turn: 1, initial_turn: 1, rows_picked: 0}
tree:
  sequence: Bare
  children:
    - leaf: LidarIn
    - leaf: FlagsIn
    - leaf: GoalHandler
    - selector: Module
      children:
        - subtree: ../../../trees/idle.yaml
        - subtree: straight_only_picking.yaml
    - leaf: MotorsOut
