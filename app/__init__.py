"""The application: the commands that bind sources and sinks to a tree and run it.

- :mod:`~rowpilot.app.cli` and :mod:`~rowpilot.app.commands`: ``rowpilot ...``.
- :mod:`~rowpilot.app.runner`, :mod:`~rowpilot.app.tree_guard`: the control loop around a tree.
- :mod:`~rowpilot.app.sessions`: a tree bound to a world (the simulator's lockstep loop).
- :mod:`~rowpilot.app.live`, :mod:`~rowpilot.app.monitor`: the terminal view, the web page, Groot2.
- :mod:`~rowpilot.app.sweep`: many simulated runs on Dask.

Only this layer imports behaviours, trees, sim and hardware together.
"""
