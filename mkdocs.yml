# The documentation site: `mkdocs serve` (the docs extra) to read it while editing;
# tests/run.py builds it with `mkdocs build --strict`, so a broken link fails the tests.
site_name: rowpilot
site_description: A behaviour-tree autopilot for small row-crop robots, declared in YAML and built on py_trees
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
exclude_docs: |
  hooks.py
  tables.py
# The leaves and keys reference pages are generated from the code at build time (docs/hooks.py).
hooks:
  - docs/hooks.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  # --8<-- "trees/mission.yaml" shows a shipped file as it is (never a hand-made copy); a missing file fails the build.
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - Edit a mission: tutorials/edit-a-mission.md
      - Write and test a custom leaf: tutorials/custom-leaf.md
      - Run on hardware: tutorials/hardware.md
      - Run a sweep: tutorials/sweep.md
      - Watch from a phone or Groot2: tutorials/watch.md
      - Test a mission: testing-missions.md
      - "Real fields: curved rows, any start, calls for help": real-fields.md
      - "The field watch: never drive on blind, never stand silently": field-watch.md
  - The field mission as a tree: field-mission.md
  - Reference:
      - Commands: reference/commands.md
      - The tree language: reference/tree-language.md
      - "The tree language: issue 19's additions": tree-language-additions.md
      - Leaves: reference/leaves.md
      - Blackboard keys: reference/keys.md
      - Field files: reference/field-files.md
      - "Field files: real-field keys": field-keys-additions.md
      - Sweep specs: reference/sweeps.md
      - Captures and traces: reference/captures.md
      - Wire protocols: reference/wire-protocols.md
      - The MuJoCo world: mujoco.md
  # Other pages join
  # the nav as they land on main.
  - Design notes:
      - The original program: design/original.md
      - The opt-in headland mission: design/headland-mission.md
      - The field mission: design/field-mission.md
      - GoHome: design/go-home.md
      - Safety: safety.md
  - Maintainer's guide:
      - Overview: maintainers/index.md
      - Layout: maintainers/layout.md
      - The test suite: maintainers/testing.md
      - The tick engine: maintainers/engine.md
      - The compiled build: maintainers/compiled-build.md
      - Performance: maintainers/performance.md
      - Releasing: maintainers/releasing.md
