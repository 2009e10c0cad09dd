# Idle: chosen first when the arm is busy, the battery is dead, an obstacle
# appeared while turning, or a fault stopped the robot (faults are rowpilot's:
# the original had none). Goals 0, 0: the motors rest at 95.
tree:
  sequence: Idle
  children:
    - leaf: AnyFlag
      name: Idle?
      flags: [armBusy, batteryDead, obstacleWhileTurning]
      faults: [/faults/lidar_stale, /faults/tick_late, /faults/link_down]
    - {leaf: Set, key: module, value: Idle}
    - {leaf: SetGoals, turning: 0.0, forward: 0.0}
