# Demo: stop when something is closer than 500 mm ahead, else full forward goal.
tree:
  sequence: Demo
  memory: false
  children:
    - leaf: Set
      key: module
      value: Demo
    - selector: Front clear?
      memory: false
      children:
        - sequence: Blocked
          memory: false
          children:
            - leaf: ReadingInRange
              feeler: front
              below: 500
            - leaf: SetGoals
              turning: 0.0
              forward: 0.0
        - leaf: SetGoals
          turning: 0.0
          forward: 1.0
