# The headland turn of the field mission (field_picking.yaml's TURN): out of
# the aisle just ended, along the bed ends, into the next aisle, closed loop
# on what the LIDAR sees. TrackHeadland keeps the robot's pose in a frame
# fixed to the bed ends and a map of the plant lines across (every tick of
# the turn); one case of the switch on /turn/phase per phase, each a few
# small leaves:
#   START      a new turn (the frame is made from the row fit): on, unless
#              field/aisles says the field is done, or the aisles left at
#              the field's end (called for, put in one) are all picked
#   PIVOT_OUT  turn on the spot to face along the headland (creeping on when
#              something beside blocks the pivot and there is room ahead),
#              closed loop on the scan; slid from its place: stand and call
#   CROSS      drive along the headland lane to the next aisle's middle,
#              passing an obstacle where the headland has room; no next
#              aisle where one would be seen, the robot moving along the
#              lane: the field's end (the first time, when the robot did
#              not start in an outer aisle shown by open ground beyond its
#              outer bed, OuterStart: turn back past the aisles done,
#              PIVOT_OUT again; the second time, or a trip back that finds
#              no aisle, the end, field/end saying why), but only when it
#              is sure (EndClear: the
#              bed ends measured, the view clear, no aisle seen beyond
#              by an earlier turn); unsure, it stands and
#              calls for help, and looks afresh once answered
#   PIVOT_IN   turn on the spot to face into the next aisle
#   ENTER      drive into it on its plant lines, until inside; in both, the
#              next aisle re-planned more than half an aisle's width on
#              along the lane (a line seen in its mouth): back to CROSS
#   DONE / END in the next aisle / at the field's end: SUCCESS
# RUNNING while it turns; the leaves read and write /turn/pose, /turn/map
# and /turn/lane (docs/field-mission.md).
initial:
  turn/phase: DONE
  turn/unclear: false   # no next aisle seen, the field's end not sure: the call for help stands
  field/end: ""         # why the mission ended (TurnBack's, or all aisles done): empty while at work

tree:
  sequence: Headland turn
  children:
    - leaf: TrackHeadland
    - switch: Turn phase
      key: turn/phase
      cases:
        START:
          - {leaf: Set, key: turn/unclear, value: false}
          - selector: Another aisle?
            children:
              - sequence: All aisles done
                children:
                  - {leaf: Check, key: field/aisles, op: ">", value: 0}
                  - {leaf: Compare, key: field/aisles_done, op: ">=", other: field/aisles}
                  - {leaf: SetGoals, turning: 0.0, forward: 0.0}
                  - {leaf: Set, key: field/end, value: "all the aisles field/aisles counts done"}
                  - goto: END
              # The field's end was reached once with aisles left (field_picking.yaml's END: called,
              # the robot put in one): once none is left, this row end is the field's end, not a
              # turn into aisles done
              - sequence: The aisles left picked
                children:
                  - {leaf: Check, key: field/end_checked, value: true}
                  - inverter: None left
                    child: {leaf: AislesLeft}
                  - {leaf: SetGoals, turning: 0.0, forward: 0.0}
                  - {leaf: Set, key: field/end, value: "every aisle seen picked, the ones left after the call too"}
                  - goto: END
              - goto: PIVOT_OUT
        PIVOT_OUT:
          selector: Pivot out or call
          children:
            - sequence: Pivot out
              children:
                - {leaf: PivotTo, name: Face along the headland, to: along, creep: 0.5}
                - goto: CROSS
            # slid from its place (a slope): stand and call; answered, it pivots afresh from there
            - sequence: Pivot out slid
              children:
                - {leaf: SetGoals, turning: 0.0, forward: 0.0}
                - {leaf: CallForHelp, reason: "the pivot slid: it could not turn and hold its place in the headland"}
        CROSS:
          selector: Along the headland
          children:
            # the field's end not sure: stand and call; LastAisle is not ticked meanwhile, so once
            # answered (the crate taken away) it looks afresh along the lane
            - sequence: The field's end unclear
              children:
                - {leaf: Check, key: turn/unclear, value: true}
                - {leaf: SetGoals, turning: 0.0, forward: 0.0}
                - {leaf: CallForHelp, reason: "field's end unclear: no next aisle seen, but the bed ends were unsure, the view blocked or more aisles seen before"}
                - {leaf: Set, key: turn/unclear, value: false}
            - sequence: No next aisle
              children:
                - leaf: LastAisle
                - selector: Unsure, back or the end
                  children:
                    - sequence: Unsure
                      children:
                        - inverter: Not sure
                          child: {leaf: EndClear, tolerance: 0.3, measured: 3}
                        - {leaf: SetGoals, turning: 0.0, forward: 0.0}
                        - {leaf: Set, key: turn/unclear, value: true}
                    # the field's end on the side first turned to: the aisles beyond the start
                    # aisle remain (started in a middle aisle, or an outer one not shown outer);
                    # once a mission. TurnBack fails the second time, saying why (field/end)
                    - sequence: Turn back
                      children: [{leaf: TurnBack}, {leaf: SetGoals, turning: 0.0, forward: 0.0}, {goto: PIVOT_OUT}]
                    - sequence: Field done
                      children: [{leaf: SetGoals, turning: 0.0, forward: 0.0}, {goto: END}]
            - sequence: To the next aisle
              children:
                - leaf: PassObstacle
                - leaf: DriveLane
                - selector: Beds the other way?   # the first turn: open ground seen beyond the start aisle's outer bed, no turning back
                  children:
                    - sequence: None
                      children: [{leaf: OuterStart}, {leaf: Set, key: field/turned_back, value: true}]
                    - {leaf: Success, name: Some or later}
                - goto: PIVOT_IN
        PIVOT_IN:
          selector: Pivot in or call
          children:
            - sequence: The next aisle moved     # re-planned a pitch along the lane: drive there first
              children: [{leaf: OffNextAisle}, {goto: CROSS}]
            - sequence: Pivot in
              children:
                - {leaf: PivotTo, name: Face the next aisle, to: into}
                - goto: ENTER
            - sequence: Pivot in slid
              children:
                - {leaf: SetGoals, turning: 0.0, forward: 0.0}
                - {leaf: CallForHelp, reason: "the pivot slid: it could not turn and hold its place in the headland"}
        ENTER:
          selector: Enter or back to the lane
          children:
            - sequence: The next aisle moved
              children: [{leaf: OffNextAisle}, {goto: CROSS}]
            - sequence: Enter
              children: [{leaf: EnterAisle}, {goto: DONE}]
        DONE: {leaf: Success, name: In the next aisle}
        END: {leaf: SetGoals, name: At the field's end, turning: 0.0, forward: 0.0}
