"""Watching a running tree from outside the process: Groot2's monitor protocol and a web page.

Both read a :class:`~rowpilot.app.monitor.snapshot.Snapshot` that the runner takes
after a tick, so their server threads never walk the tree while it ticks.
"""
