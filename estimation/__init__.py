"""Geometry and estimation for the leaves: plain functions on arrays, no py_trees.

Leaves in :mod:`rowpilot.behaviours` call these and write what they return to
the blackboard; each module here is tested on its own (``tests/estimation/``).
"""
