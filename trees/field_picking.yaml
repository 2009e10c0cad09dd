# Picking in the field mission: follow the aisle to its end, turn into the
# next aisle through the headland, and stop after the last. One case of the
# switch on /field/state per state, after a call for help answered judged
# afresh from where the robot stands (put back in an aisle: FOLLOW):
#   FOLLOW  steer on the fitted plant lines until both lines end behind the
#           robot and nothing ahead says the row goes on (a gap is not an end)
#   TURN    the closed-loop headland turn (field_turn.yaml, phases in
#           /turn/phase); inside the next aisle: flip the turn, FOLLOW;
#           no next aisle, and sure of it: END; a turn not done in 600 s:
#           stand and call for help
#   END     the field's end: stand in the headland, done (every aisle
#           accounted for: the end found on both sides, or field/aisles);
#           aisles seen beside and never picked: stand and call, once
initial:
  field/state: FOLLOW
  turn/phase: DONE
  field/end_checked: false

tree:
  sequence: Picking
  children:
    - {leaf: Set, key: module, value: Picking}
    # A call for help answered in a turn (Answered: once the scan is wholly of the robot's place now):
    # the operator may have moved the robot, so the phase under way is judged afresh from the scan. In a
    # turn and between two plant lines (BetweenLines: put back in an aisle): the turn is over, it follows this
    # aisle, counted once (the turn's count taken back when it is the aisle the turn left: it counts
    # it again at its end) and turning at its end to the side of the field the turn went, past the aisles
    # between this one and the one the turn was going to (a turn back's done aisles). Elsewhere
    # (in the headland, the crate taken away) the turn goes on from the pose it has.
    # Following an aisle (or at the field's end) there is nothing to re-judge, but the answer is taken
    # only once the scan is of the robot's place now, standing until then: on a fit from before the
    # move RowEnded counted a row end 0.17 s after the robot was put back (real field 186).
    - selector: Where after an answer
      children:
        - sequence: Not in a turn
          children:
            - inverter: Not turning
              child: {leaf: Check, key: field/state, value: TURN}
            - failure_is_success: Answer taken
              child: {leaf: Answered, name: "Answered (nothing to re-judge)?"}
        - inverter: No answer to judge
          child: {leaf: Answered}
        - sequence: Put back in an aisle
          children:
            - {leaf: Check, key: field/state, value: TURN}
            - leaf: BetweenLines
            - {leaf: SetGoals, turning: 0.0, forward: 0.0}
            - selector: Counted once
              children:
                - inverter: Another aisle
                  child: {leaf: InAisleLeft}
                - sequence: Take the count back
                  children:
                    - {leaf: Increment, name: Uncount the aisle, by: -1, remap: {counter: field/aisles_done}}
                    - {leaf: Increment, name: Uncount the row picked, by: -1, remap: {counter: rows_picked}}
            - leaf: KeepSweep
            - leaf: KeepSkip
            - {leaf: Set, key: turn/phase, value: DONE}
            - {leaf: Set, key: turn/unclear, value: false}
            - {leaf: Set, key: field/state, value: FOLLOW}
        - {leaf: Success, name: Where it was}
    - switch: Field state
      key: field/state
      cases:
        FOLLOW:
          - leaf: FollowRow
          # Stopped by an obstacle on the run-out (a crate in the headland before the aisle's mouth),
          # the row has ended once its lines end behind the robot's middle, the pivot's centre: whether
          # the pivot has room there is ObstacleStop's to judge on the footprint turning (PivotTo
          # creeps on where it is held and there is room ahead).
          - when: {leaf: RowEnded, min_out: 0.0}
            do:
              - {leaf: Increment, name: Count the aisle, remap: {counter: field/aisles_done}}
              - {leaf: Increment, name: Count the row picked, remap: {counter: rows_picked}}
              - {leaf: Set, key: turn/phase, value: START}
            goto: TURN
        TURN:
          # A turn that does not end (an entry tried again and again, a lane it cannot find) is not
          # waited out for ever: 600 s is more than a turn back across 30 aisles takes. It stands and
          # calls; answered, the place is judged afresh as for any call in a turn (put back in an aisle:
          # it picks on from there, to the side the sweep went; else the turn goes on, 600 s more: the
          # answer is judged standing, so the count starts again). Not while the turn's own call stands
          # (turn/unclear) or another module runs (the count starts again).
          - when:
              sequence: Turn stalled
              children:
                - {leaf: Check, key: turn/unclear, value: false}
                - {leaf: TickedFor, name: "Turning for 600 s?", seconds: 600.0}
            do:
              - {leaf: SetGoals, turning: 0.0, forward: 0.0}
              - {leaf: CallForHelp, name: Call, reason: "headland turn not done in 600 s"}
          - subtree: field_turn.yaml     # RUNNING while a phase runs; SUCCESS as one ends
          - when: {leaf: Check, key: turn/phase, value: DONE}   # inside the next aisle
            do: {leaf: FlipNextTurn}
            goto: FOLLOW
          - when: {leaf: Check, key: turn/phase, value: END}    # no next aisle: the field's end
            goto: END
        END:
          # Every aisle accounted for, or it says so: an aisle whose two plant lines were seen from the
          # others (SeenAcross, from inside the aisles) and never picked means the turn's judgement of
          # the field's end was wrong (ragged or curved bed ends hide the next aisle from the headland).
          # Once a mission it stands and calls; answered (the robot put in an aisle), it picks on.
          - when:
              sequence: Aisles left
              children:
                - {leaf: Check, key: field/end_checked, value: false}
                - {leaf: AislesLeft}
            do:
              - {leaf: SetGoals, turning: 0.0, forward: 0.0}
              - leaf: AskToPutIn     # the nearest aisle left: the localiser takes the robot to be in it once answered
              - {leaf: CallForHelp, name: Call, reason: "the field's end unclear: aisles seen beside were never picked"}
              - {leaf: Set, key: field/end_checked, value: true}
            goto: FOLLOW
          - {leaf: SetGoals, turning: 0.0, forward: 0.0}
