"""The core every layer may import: blackboard keys, values, the source and sink interfaces, wire formats,
captures, and the YAML and vocabulary helpers every input format shares.

Nothing here imports another rowpilot package (``rowpilot.compiled``, the build's guard, aside):
it is the bottom of the stack (the layers contract in ``.importlinter`` keeps it so).
"""
