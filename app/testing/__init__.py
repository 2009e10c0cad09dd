"""Testing a mission, not just a leaf: scenario files, their runner, stand-ins and tree coverage.

``rowpilot test`` (app/commands/test.py) and the pytest plugin (pytest_plugin.py) run scenario files
(scenario.py) whose expectations (expect.py) are checked after every tick (run.py), with nodes
replaced by stand-ins (standins.py) and the tree's coverage counted (coverage.py).
"""
