"""The live terminal view: one layout (:mod:`~rowpilot.app.live.view`) for ``sim --live`` and ``run --live``."""
