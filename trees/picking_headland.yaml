# Opt-in Picking for mission_headland.yaml: the original's row following with
# a headland turn at each row end (headland_rows.yaml), serpentine as before.
tree:
  sequence: Picking
  children:
    - leaf: Set
      key: module
      value: Picking
    - subtree: headland_rows.yaml
