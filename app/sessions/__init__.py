"""A tree bound to a world and ticked in lockstep (``rowpilot sim``, sweeps, tests)."""
