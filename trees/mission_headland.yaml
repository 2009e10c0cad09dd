# Opt-in: the original mission (mission.yaml) with a headland turn at each row
# end. The row following is the original's (GoalHandler, constants
# unchanged); at a row end headland_rows.yaml runs out past the bed end,
# drives a half circle into the neighbouring aisle and picks up the row
# again. Idle is the original's; GoHome finishes the row and waits in the
# headland. Needs a clock (the simulator and `rowpilot run` bind one).
initial:
  direction: 0        # straight
  next_turn: 1        # right
  initial_turn: 1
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
                - subtree: idle.yaml
                - subtree: go_home_headland.yaml
                - subtree: picking_headland.yaml
        - leaf: Set              # no module ran (a state no branch handles): raise
          name: Nothing decided  # the fault, so MotorsOut writes the stop
          key: faults/tree_failed
          value: true
    - leaf: MotorsOut
