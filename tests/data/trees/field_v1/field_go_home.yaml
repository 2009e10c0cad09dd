# GoHome that goes home (issue 8). For a field mission's module selector,
# after Idle and before Picking:
#
#   - subtree: field_go_home.yaml
#
# Chosen when basketFull, batteryLow or goHomeRequest is raised while the
# robot is in an aisle (a turn under way is finished first) or standing at
# the field's end, or while a trip home is under way. Phases, in
# /go_home/phase:
#   IDLE     not going home: plan the route home, remember where the robot
#            left its row
#   OUT      drive the route: out of the aisle (forward if facing home's
#            headland, else reversing), along the headland lane, to home;
#            the flag cleared on the way: plan the way back at once
#   AT_HOME  stand still while the flag is raised, then plan the way back
#   BACK     drive back to the pose the robot left, facing the way it was
#            picking; then IDLE, and Picking carries on where it stopped
# No GPS: Localise (behaviours/pose.py, in field_mission.yaml's Sense since
# issue 20) dead-reckons from the motor commands and corrects from the rows.
initial:
  go_home/phase: IDLE
  # Where home is, as an operator would tell it: m along the rows from the
  # start pose, aisles to the right of the start aisle. The defaults are the
  # start itself; `rowpilot sim` passes the field file's home.
  go_home/home_x: 0.0
  go_home/home_aisle: 0
  go_home/leg: 0

tree:
  sequence: GoHome
  memory: false
  children:
    - selector: GoHome?
      memory: false
      children:
        - inverter: On the way
          child:
            leaf: Check
            key: go_home/phase
            value: IDLE
        - sequence: Flag raised in an aisle
          memory: false
          children:
            - leaf: AnyFlag
              flags: [basketFull, batteryLow, goHomeRequest]
            - leaf: InAisle
        - sequence: Flag raised at the field's end
          memory: false
          children:
            - leaf: AnyFlag
              flags: [basketFull, batteryLow, goHomeRequest]
            - leaf: Check
              key: field/state
              value: END
    - leaf: Set
      key: module
      value: GoHome
    - selector: Where after an answer
      memory: false
      children:
        - sequence: On the way home
          memory: false
          children:
            - leaf: Check
              key: go_home/phase
              value: OUT
            - leaf: Answered
              name: "Answered on the way home?"
            - leaf: PlanRoute
              name: Plan route home afresh
              to: home
              mark: false
        - sequence: On the way back
          memory: false
          children:
            - leaf: Check
              key: go_home/phase
              value: BACK
            - leaf: Answered
              name: "Answered on the way back?"
            - leaf: PlanRoute
              name: Plan route back afresh
              to: left
        - leaf: Success
          name: Where it was
    - selector: GoHome phase
      memory: false
      children:
        - subtree: Start
        - subtree: Out
        - subtree: AtHome
        - subtree: Back

subtrees:
  Start:
    sequence: IDLE
    memory: false
    children:
      - leaf: Check
        key: go_home/phase
        value: IDLE
      - leaf: SetGoals
        turning: 0.0
        forward: 0.0
      - selector: Route home?
        memory: false
        children:
          - sequence: Planned
            memory: false
            children:
              - leaf: PlanRoute
                to: home
              - leaf: Set
                key: go_home/phase
                value: OUT
          - sequence: Cannot go home
            memory: false
            children:
              - leaf: TickedFor
                name: Not planned for 30 s?
                seconds: 30.0
              - leaf: CallForHelp
                name: Call
                reason: "cannot go home: the robot does not know where it is"

  Out:
    sequence: OUT
    memory: false
    children:
      - leaf: Check
        key: go_home/phase
        value: OUT
      - selector: Home?
        memory: false
        children:
          - sequence: Flag cleared on the way
            memory: false
            children:
              - inverter: No flag
                child:
                  leaf: AnyFlag
                  flags: [basketFull, batteryLow, goHomeRequest]
              - leaf: PlanRoute
                to: left
              - leaf: Set
                key: go_home/phase
                value: BACK
          - inverter: Not home yet
            child:
              leaf: FollowRoute
          - leaf: Set
            key: go_home/phase
            value: AT_HOME

  AtHome:
    sequence: AT_HOME
    memory: false
    children:
      - leaf: Check
        key: go_home/phase
        value: AT_HOME
      - leaf: SetGoals
        turning: 0.0
        forward: 0.0
      - selector: Still raised?
        memory: false
        children:
          - leaf: AnyFlag
            flags: [basketFull, batteryLow, goHomeRequest]
          - sequence: Go back
            memory: false
            children:
              - leaf: PlanRoute
                to: left
              - leaf: Set
                key: go_home/phase
                value: BACK

  Back:
    sequence: BACK
    memory: false
    children:
      - leaf: Check
        key: go_home/phase
        value: BACK
      - selector: Back yet?
        memory: false
        children:
          - inverter: Not yet
            child:
              leaf: FollowRoute
          - sequence: Carry on picking
            memory: false
            children:
              - leaf: SetGoals
                turning: 0.0
                forward: 0.0
              - leaf: Set
                key: go_home/phase
                value: IDLE
