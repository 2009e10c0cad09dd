# Opt-in GoHome for mission_headland.yaml, chosen when the basket is full, the
# battery low or home requested: finish the row (or the turn under way) like
# Picking, then stand still in the headland at the row end and wait. It does
# not drive home.
tree:
  sequence: GoHome
  children:
    - leaf: AnyFlag
      name: GoHome?
      flags: [basketFull, batteryLow, goHomeRequest]
    - leaf: Set
      key: module
      value: GoHome
    - subtree: headland_rows.yaml
