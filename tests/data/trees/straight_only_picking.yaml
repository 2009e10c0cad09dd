# Picking with no TURNING branch: at a row end it sets a state (TURNING) that no
# branch handles, so no module runs (tests/app/test_tree_guard.py, tests/app/commands/test_run_tree_failed.py).
initial:
  picking/state: STRAIGHT
tree:
  sequence: Picking
  children:
    - leaf: Set
      key: module
      value: Picking
    - selector: Picking state
      children:
        - sequence: STRAIGHT
          children:
            - leaf: Check
              key: picking/state
              value: STRAIGHT
            - leaf: SetDirection
              to: straight
            - selector: Row end?
              children:
                - leaf: InRow
                - leaf: Set
                  key: picking/state
                  value: TURNING
