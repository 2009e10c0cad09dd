# GoHome that goes home (issue 8). For a field mission's module selector,
# after Idle and before Picking:
#
#   - subtree: field_go_home.yaml
#
# Chosen when a flag of /go_home/flags is raised while the robot is in an
# aisle (a turn under way is finished first) or standing at the field's
# end, or while a trip home is under way. One case of the switch on
# /go_home/phase per phase:
#   IDLE     not going home: plan the route home, remember where the robot
#            left its row
#   OUT      drive the route: out of the aisle (forward if facing home's
#            headland, else reversing), along the headland lane, to home;
#            the flag cleared on the way: plan the way back at once
#   AT_HOME  stand still while the flag is raised, then plan the way back
#   BACK     drive back to the pose the robot left, facing the way it was
#            picking; then IDLE, and Picking carries on where it stopped
# A call for help answered on the way out or back (an obstacle, the robot
# perhaps moved by the operator): the route is planned afresh from where the
# robot stands, once the scan is of that place (Answered).
# No GPS: Localise (behaviours/pose.py, in field_mission.yaml's Sense)
# dead-reckons from the motor commands and corrects from the rows the LIDAR
# sees, every tick. A route home that cannot be planned (no bed end seen
# yet) is tried again every tick while picking goes on, and after 30 s is a
# call for help: never a flag ignored.
initial:
  go_home/phase: IDLE
  go_home/flags: [basketFull, batteryLow, goHomeRequest]   # the flags that send the robot home
  # Where home is, as an operator would tell it: m along the rows from the start
  # pose, aisles to the right of the start aisle. The defaults are the start
  # itself; `rowpilot sim` passes the field file's home.
  go_home/home_x: 0.0
  go_home/home_aisle: 0
  go_home/leg: 0

tree:
  sequence: GoHome
  children:
    - selector: GoHome?
      children:
        - inverter: On the way
          child: {leaf: Check, key: go_home/phase, value: IDLE}
        - sequence: Flag raised
          children:
            - {leaf: AnyFlag, name: "Home flag?", flags_key: go_home/flags}
            - selector: In an aisle or at the field's end?
              children: [{leaf: InAisle}, {leaf: Check, key: field/state, value: END}]
    - {leaf: Set, key: module, value: GoHome}
    - switch: GoHome phase
      key: go_home/phase
      cases:
        IDLE:
          - {leaf: SetGoals, turning: 0.0, forward: 0.0}
          - selector: Route home?
            children:
              - sequence: Planned
                children: [{leaf: PlanRoute, to: home}, {goto: OUT}]
              # a flag it cannot act on (no bed end seen: it does not know where it is) is
              # never ignored: picking goes on (it may see a bed end) for 30 s, then it stands
              # and calls; answered, or the flag cleared, it plans again
              - sequence: Cannot go home
                children:
                  - {leaf: TickedFor, name: "Not planned for 30 s?", seconds: 30.0}
                  - {leaf: CallForHelp, name: Call, reason: "cannot go home: the robot does not know where it is"}
        OUT:
          # A call for help answered on the way (stopped by an obstacle, the robot perhaps moved): once
          # the scan is of its place now, the route home afresh from there; the aisle it left stays the
          # place to come back to. (In the case, not before the switch: only the phase under way shows.)
          - selector: Where after an answer on the way home
            children:
              - sequence: Answered on the way home
                children:
                  - {leaf: Answered, name: "Answered on the way home?"}
                  - {leaf: PlanRoute, name: Plan route home afresh, to: home, mark: false}
              - {leaf: Success, name: Where it was}
          - selector: Home?
            children:
              - sequence: Flag cleared on the way
                children:
                  - inverter: No flag
                    child: {leaf: AnyFlag, name: "Home flag?", flags_key: go_home/flags}
                  - {leaf: PlanRoute, to: left}
                  - goto: BACK
              - sequence: To home
                children: [{leaf: FollowRoute}, {goto: AT_HOME}]
        AT_HOME:
          - {leaf: SetGoals, turning: 0.0, forward: 0.0}
          - unless: {leaf: AnyFlag, name: "Still raised?", flags_key: go_home/flags}
            do: {leaf: PlanRoute, to: left}
            goto: BACK
        BACK:
          # answered on the way back: the route back to the aisle it left, afresh from where it stands
          - selector: Where after an answer on the way back
            children:
              - sequence: Answered on the way back
                children:
                  - {leaf: Answered, name: "Answered on the way back?"}
                  - {leaf: PlanRoute, name: Plan route back afresh, to: left}
              - {leaf: Success, name: Where it was}
          - leaf: FollowRoute            # back to where it left its aisle
          - {leaf: SetGoals, turning: 0.0, forward: 0.0}
          - goto: IDLE
