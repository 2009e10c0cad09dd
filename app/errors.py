"""The application's one error type for what the user typed."""

from __future__ import annotations


class UsageError(Exception):
    """A bad argument or an unusable file or port: one line, exit status 2."""
