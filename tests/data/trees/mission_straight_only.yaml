# trees/mission.yaml, arrangement and all, with straight_only_picking.yaml for Picking
# (tests/app/test_tree_guard.py checks that it stays the shipped text but for the subtree paths).
# The original strawberry-picking robot, tick for tick (arduino-semantics.md).
# One tick: read the LIDAR, read the flags, compute goals from the readings and
# the direction the last tick left, let the highest-priority module run (it may
# change the direction for the next tick, or overwrite the goals), drive.
initial:
  direction: 0        # straight
  next_turn: 1        # right
  initial_turn: 1     # right: the first row end turns right
  rows_picked: 0

tree:
  sequence: Mission
  children:
    - selector: Decide or stop   # MotorsOut, below, ticks whatever the modules did
      children:
        - sequence: Decide
          children:
            - leaf: LidarIn
            - leaf: FlagsIn
            - leaf: GoalHandler
            - selector: Module
              children:
                - subtree: ../../../trees/idle.yaml
                - subtree: ../../../trees/go_home.yaml
                - subtree: straight_only_picking.yaml
        - leaf: Set              # no module ran (a state no branch handles): raise
          name: Nothing decided  # the fault, so MotorsOut writes the stop
          key: faults/tree_failed
          value: true
    - leaf: MotorsOut
