# Demo: stop when something is closer than 500 mm ahead, else full forward goal.
tree:
  sequence: Demo
  children:
    - {leaf: Set, key: module, value: Demo}
    - selector: Front clear?
      children:
        - sequence: Blocked
          children:
            - {leaf: ReadingInRange, feeler: front, below: 500}
            - {leaf: SetGoals, turning: 0.0, forward: 0.0}
        - {leaf: SetGoals, turning: 0.0, forward: 1.0}
