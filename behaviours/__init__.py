"""Leaves of rowpilot's behaviour trees.

Leaves read bytes and flags from sources and write commands to sinks through
the small interfaces in :mod:`rowpilot.core.io`; they know nothing of
``rowpilot.hardware`` or ``rowpilot.sim``.
"""
